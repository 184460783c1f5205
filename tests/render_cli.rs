//! `chimes render` end to end: a flat homogeneous scene from files (atmosphere quantity table, material
//! library, material map, band table) must give, in every band of the ENVI cube, the band-level eq. 11
//! of `BandAtmosphere::radiance_homogeneous` within the Monte Carlo error; the cube header carries the
//! wavelengths, FWHM and units; the quicklook and the render log are written; bad inputs are refused with a
//! message naming the file.
use chimes::atmosphere::AtmosphereSpectrum;
use chimes::band_atmosphere::BandAtmosphere;
use chimes::bands::BandSet;
use chimes::io::envi::EnviCube;
use std::f64::consts::PI;
use std::path::Path;
mod cli_common;
use cli_common::chimes;

const SZA: f64 = 37.5;

/// A smooth, self-consistent atmosphere on 400–1000 nm (5 nm), written as the quantity table.
fn atmosphere() -> AtmosphereSpectrum {
    let wl: Vec<f64> = (0..=120).map(|i| 400.0 + 5.0 * i as f64).collect();
    let mu_s = SZA.to_radians().cos();
    let x = |w: f64| (w - 400.0) / 600.0;
    let tau_r: Vec<f64> = wl
        .iter()
        .map(|&w| 0.0088 * (w / 1000.0f64).powf(-4.05))
        .collect();
    let tau_a: Vec<f64> = wl
        .iter()
        .map(|&w| 0.2 * (w / 550.0f64).powf(-1.3))
        .collect();
    let t_gas: Vec<f64> = wl
        .iter()
        .map(|&w| 1.0 - 0.3 * (-((w - 760.0) / 6.0f64).powi(2)).exp())
        .collect();
    let e0: Vec<f64> = wl.iter().map(|&w| 1900.0 - 900.0 * x(w)).collect();
    let n = wl.len();
    let mut a = AtmosphereSpectrum {
        wavelength_nm: wl.clone(),
        mu_sun: mu_s,
        mu_view: 1.0,
        ..Default::default()
    };
    for i in 0..n {
        let tau = tau_r[i] + tau_a[i];
        let tdd = (-tau / mu_s).exp();
        let tdf = 0.6 * (1.0 - tdd);
        let tdu = (-0.3 * tau).exp();
        let tfu = 0.4 * (1.0 - tdu);
        let s = 0.15 * tau / (1.0 + tau);
        let lp = e0[i] * mu_s / PI * 0.25 * tau * 0.3;
        a.e_toa_w_m2_um.push(e0[i]);
        a.t_dir_down.push(tdd);
        a.t_dif_down.push(tdf);
        a.t_dir_up.push(tdu);
        a.t_dif_up.push(tfu);
        a.spherical_albedo.push(s);
        a.path_radiance_w_m2_sr_um.push(lp);
        a.e_dir_ground_w_m2_um.push(e0[i] * mu_s * tdd * t_gas[i]);
        a.e_dif_ground_w_m2_um.push(e0[i] * mu_s * tdf * t_gas[i]);
        a.t_gas_down.push(t_gas[i]);
        a.t_gas_up.push(t_gas[i].powf(0.3));
        a.tau_rayleigh.push(tau_r[i]);
        a.tau_aerosol.push(tau_a[i]);
        a.tau_cloud.push(0.0);
        let ru0 = PI * lp / (mu_s * e0[i]);
        let d = (tdd + tdf) * tfu / (1.0 - s);
        a.rho_u0.push(ru0);
        a.rho_u1.push(ru0 + d);
        a.delta_rho_u.push(d);
    }
    a.validate().unwrap();
    a
}

fn write_inputs(dir: &Path, adjacency: &str, extra: &str) -> AtmosphereSpectrum {
    let atm = atmosphere();
    let cols = atm.columns();
    let mut csv = cols.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(",") + "\n";
    for i in 0..atm.len() {
        csv += &cols
            .iter()
            .map(|(_, v)| format!("{}", v[i]))
            .collect::<Vec<_>>()
            .join(",");
        csv += "\n";
    }
    std::fs::write(dir.join("atm.csv"), csv).unwrap();
    let mut lib = String::from("wavelength_nm,grass,sand\n");
    for i in 0..=60 {
        let w = 400.0 + 10.0 * i as f64;
        let grass = if w < 700.0 {
            0.05 + 0.05 * ((w - 400.0) / 300.0)
        } else {
            0.45
        };
        lib += &format!("{w},{grass},{}\n", 0.2 + 0.3 * (w - 400.0) / 600.0);
    }
    std::fs::write(dir.join("lib.csv"), lib).unwrap();
    let mut bands = String::from("centre_nm,fwhm_nm\n");
    for c in [460.0, 550.0, 640.0, 760.0, 860.0, 950.0] {
        bands += &format!("{c},12\n");
    }
    std::fs::write(dir.join("bands.csv"), bands).unwrap();
    let map: String = (0..16).map(|_| vec!["1"; 16].join(",") + "\n").collect();
    std::fs::write(dir.join("map.csv"), map).unwrap();
    let scene = format!(
        r#"
[terrain]
gsd_m = 1.0
size = [16, 16]
height_m = 50.0
sensor_altitude_m = 1000.0
[bands]
file = "bands.csv"
[atmosphere]
table = "atm.csv"
sun_zenith_deg = {SZA}
sun_azimuth_deg = 200.0
[materials]
library = "lib.csv"
map = "map.csv"
[[materials.class]]
id = 0
spectrum = "grass"
[[materials.class]]
id = 1
spectrum = "sand"
[render]
spp = 4
projection = "orthographic"
adjacency = {{ model = "{adjacency}" }}
[output]
aux = true
{extra}
"#
    );
    std::fs::write(dir.join("scene.toml"), scene).unwrap();
    atm
}

#[test]
fn flat_homogeneous_render_matches_band_level_eq11() {
    let dir = tempfile::tempdir().unwrap();
    let atm = write_inputs(dir.path(), "none", "");
    let out = dir.path().join("out");
    let o = chimes(&[
        "render",
        dir.path().join("scene.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let cube = EnviCube::open(out.join("radiance.hdr")).unwrap();
    assert_eq!((cube.rows(), cube.cols(), cube.bands()), (16, 16, 6));
    let wl = cube.header.wavelength_nm.clone().unwrap();
    assert!((wl[3] - 760.0).abs() < 1e-9);
    assert!(cube.header.fwhm_nm.is_some());
    let hdr = std::fs::read_to_string(out.join("radiance.hdr"))
        .unwrap()
        .to_lowercase();
    assert!(hdr.contains("w m-2 sr-1 um-1"), "{hdr}");
    // Expected: band-level eq. 11 for the convolved sand reflectance.
    let bands = BandSet::from_csv(dir.path().join("bands.csv")).unwrap();
    let m = bands.matrix(&atm.wavelength_nm).unwrap();
    let band_atm = BandAtmosphere::from_spectrum(&atm, &m, &bands.centres_nm()).unwrap();
    let lib = chimes::io::spectra_csv::SpectraTable::read(dir.path().join("lib.csv")).unwrap();
    let rho = bands.convolve(&lib.spectrum("sand").unwrap()).unwrap();
    for b in 0..6 {
        let want = band_atm.radiance_homogeneous(b, rho[b]);
        let img = cube.band_image(b).unwrap();
        let n = img.len() as f64;
        let mean = img.iter().sum::<f64>() / n;
        let sd = (img.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        assert!(
            (mean - want).abs() < 4.0 * sd / n.sqrt() + 2e-4 * want,
            "band {b}: {mean} vs eq. 11 {want}"
        );
    }
    assert!(out.join("radiance_rgb.png").exists());
    let aux = EnviCube::open(out.join("radiance_aux.hdr")).unwrap();
    assert_eq!(aux.bands(), chimes_renderer::AUX_LAYERS.len());
    let svf = aux.band_image(0).unwrap();
    assert!(
        svf.iter().all(|&v| (v - 1.0).abs() < 1e-6),
        "flat ground sees the whole sky"
    );
    let log: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("render_log.json")).unwrap())
            .unwrap();
    assert_eq!(log["samples"].as_u64(), Some(16 * 16 * 4));
    assert!(log["rays"]["total"].as_u64().unwrap() > 16 * 16 * 4);
}

#[test]
fn noise_is_added_and_bad_inputs_are_named() {
    let dir = tempfile::tempdir().unwrap();
    write_inputs(dir.path(), "boaem", "[noise]\nkind = \"snr\"\nsnr = 50\n");
    let out = dir.path().join("out");
    let scene = dir.path().join("scene.toml");
    let o = chimes(&[
        "render",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--spp",
        "2",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let cube = EnviCube::open(out.join("radiance.hdr")).unwrap();
    let img = cube.band_image(1).unwrap();
    let n = img.len() as f64;
    let mean = img.iter().sum::<f64>() / n;
    let sd = (img.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    assert!(
        (sd / mean - 1.0 / 50.0).abs() < 0.006,
        "SNR 50 noise expected, relative σ {}",
        sd / mean
    );
    // A material map with an unknown class.
    std::fs::write(dir.path().join("map.csv"), "0,1\n7,1\n").unwrap();
    let o = chimes(&[
        "render",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("map.csv") && err.contains("row 1, column 0"),
        "{err}"
    );
}

#[test]
fn classify_a_reflectance_cube_then_render_with_its_materials() {
    use chimes::io::envi::{DataType, EnviHeader, Interleave, write_cube_bip};
    let dir = tempfile::tempdir().unwrap();
    write_inputs(dir.path(), "none", "");
    // A 16 × 16 reflectance cube on 61 bands: west half grass-like, east half sand-like, small texture.
    let wl: Vec<f64> = (0..61).map(|i| 400.0 + 10.0 * i as f64).collect();
    let (nx, ny) = (16, 16);
    let mut data = Vec::new();
    for r in 0..ny {
        for c in 0..nx {
            for (b, &w) in wl.iter().enumerate() {
                let base = if c < 8 {
                    if w < 700.0 { 0.06 } else { 0.45 }
                } else {
                    0.2 + 0.3 * (w - 400.0) / 600.0
                };
                data.push(base + 0.004 * (((r * 31 + c * 17 + b) % 7) as f64 / 7.0 - 0.5));
            }
        }
    }
    let mut h = EnviHeader::new(nx, ny, wl.len(), DataType::F32, Interleave::Bip);
    h.wavelength_nm = Some(wl.clone());
    let cube = dir.path().join("refl.hdr");
    write_cube_bip(&cube, h, &data).unwrap();
    let cls = dir.path().join("cls");
    let o = chimes(&[
        "classify",
        cube.to_str().unwrap(),
        "--classes",
        "2",
        "--out",
        cls.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let map = std::fs::read_to_string(cls.join("classes.csv")).unwrap();
    let first: Vec<&str> = map.lines().next().unwrap().split(',').collect();
    assert_eq!(first.len(), 16);
    assert!(
        first[..8].iter().all(|v| *v == first[0])
            && first[8..].iter().all(|v| *v == first[8])
            && first[0] != first[8]
    );
    // Scene using the classification's library and map.
    let scene = std::fs::read_to_string(dir.path().join("scene.toml")).unwrap();
    let start = scene.find("[materials]").unwrap();
    let end = scene.find("[render]").unwrap();
    let materials = std::fs::read_to_string(cls.join("materials.toml"))
        .unwrap()
        .replace("\"library.csv\"", "\"cls/library.csv\"")
        .replace("\"classes.csv\"", "\"cls/classes.csv\"");
    std::fs::write(
        dir.path().join("scene2.toml"),
        format!("{}{}\n{}", &scene[..start], materials, &scene[end..]),
    )
    .unwrap();
    let out = dir.path().join("out2");
    let o = chimes(&[
        "render",
        dir.path().join("scene2.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = EnviCube::open(out.join("radiance.hdr")).unwrap();
    // Band 1 (550 nm): sand (≈0.28) is brighter than grass (≈0.06).
    assert!(img.get(4, 12, 1) > 2.0 * img.get(4, 3, 1));
}
