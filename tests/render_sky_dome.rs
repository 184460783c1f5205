//! `chimes render` with the sky dome of the atmosphere model (paper section 5.1): the dome is anisotropic
//! (brightest around the sun with aerosol, Rayleigh DOP highest ~90° from the sun), is written beside the
//! cube with its degree of polarisation, and a flat homogeneous Lambertian scene under it still equals the
//! band-level eq. 11 of the same atmosphere within the Monte Carlo error (the dome's cosine integral is the
//! diffuse irradiance).
mod cli_common;
use chimes::atmosphere::AtmosphereConfig;
use chimes::atmosphere::config::AerosolModel;
use chimes::bands::BandSet;
use chimes::io::envi::EnviCube;
use chimes_renderer::sky::direction_from_angles;
use std::path::Path;

const BANDS: [f64; 4] = [450.0, 550.0, 660.0, 870.0];
const RHO: f64 = 0.3;

fn write_inputs(dir: &Path) -> AtmosphereConfig {
    let mut c = AtmosphereConfig::selene();
    c.cloud = None;
    c.aerosol.model = AerosolModel::Continental;
    c.aerosol.aot550 = 0.3;
    let wl: Vec<f64> = BANDS
        .iter()
        .flat_map(|b| (0..=12).map(move |i| b - 12.0 + 2.0 * i as f64))
        .collect();
    c.spectral.wavelengths_nm = Some(wl);
    std::fs::write(dir.join("atm.toml"), c.to_toml_string().unwrap()).unwrap();
    let mut bands = String::from("centre_nm,fwhm_nm\n");
    for b in BANDS {
        bands += &format!("{b},8\n");
    }
    std::fs::write(dir.join("bands.csv"), bands).unwrap();
    let mut lib = String::from("wavelength_nm,grey\n");
    for w in (400..=950).step_by(10) {
        lib += &format!("{w},{RHO}\n");
    }
    std::fs::write(dir.join("lib.csv"), lib).unwrap();
    let scene = r#"
[terrain]
gsd_m = 1.0
size = [16, 16]
height_m = 1.0
sensor_altitude_m = 944.0
[bands]
file = "bands.csv"
[atmosphere]
config = "atm.toml"
[materials]
library = "lib.csv"
[[materials.class]]
id = 0
spectrum = "grey"
[render]
spp = 8
projection = "orthographic"
[sky]
model = "atmosphere"
zenith_cells = 9
azimuth_cells = 24
[output]
aux = true
"#;
    std::fs::write(dir.join("scene.toml"), scene).unwrap();
    c
}

#[test]
fn model_sky_dome_is_anisotropic_polarised_and_keeps_eq11() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = write_inputs(dir.path());
    let out = dir.path().join("out");
    cli_common::chimes_ok(&[
        "render",
        dir.path().join("scene.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);

    // The dome as written: 9 zenith lines × 24 azimuth samples × 4 bands.
    let dome = EnviCube::open(out.join("sky_dome.hdr")).unwrap();
    let dop = EnviCube::open(out.join("sky_dop.hdr")).unwrap();
    assert_eq!((dome.rows(), dome.cols(), dome.bands()), (9, 24, 4));
    let (sza, saa) = cfg.solar_angles_deg().unwrap();
    let sun = direction_from_angles(sza, saa);
    let dir_of = |r: usize, c: usize| direction_from_angles(5.0 + 10.0 * r as f64, 15.0 * c as f64);
    let blue = dome.band_image(0).unwrap();
    let blue_dop = dop.band_image(0).unwrap();
    let (mut imax, mut dmax) = (0, 0);
    for i in 0..blue.len() {
        if blue[i] > blue[imax] {
            imax = i;
        }
        if blue_dop[i] > blue_dop[dmax] {
            dmax = i;
        }
    }
    let lo = blue.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        blue[imax] / lo > 2.0,
        "dome nearly isotropic: {} / {lo}",
        blue[imax]
    );
    let to_sun = |i: usize| {
        dir_of(i / 24, i % 24)
            .dot(sun)
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees()
    };
    assert!(
        to_sun(imax) < 20.0,
        "brightest cell {}° from the sun",
        to_sun(imax)
    );
    assert!(
        (to_sun(dmax) - 90.0).abs() < 20.0 && blue_dop[dmax] > 0.3,
        "DOP peak {} at {}° from the sun",
        blue_dop[dmax],
        to_sun(dmax)
    );
    assert!(blue_dop.iter().all(|d| (0.0..=1.0).contains(d)));

    // Flat Lambertian ground under that dome: band-level eq. 11.
    let atm = chimes::atmosphere::compute(&cfg).unwrap();
    let bands = BandSet::from_csv(dir.path().join("bands.csv")).unwrap();
    let m = bands.matrix(&atm.wavelength_nm).unwrap();
    let band_atm =
        chimes::band_atmosphere::BandAtmosphere::from_spectrum(&atm, &m, &bands.centres_nm())
            .unwrap();
    let cube = EnviCube::open(out.join("radiance.hdr")).unwrap();
    for b in 0..4 {
        let want = band_atm.radiance_homogeneous(b, RHO);
        let img = cube.band_image(b).unwrap();
        let n = img.len() as f64;
        let mean = img.iter().sum::<f64>() / n;
        let sd = (img.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        assert!(
            (mean - want).abs() < 4.0 * sd / n.sqrt() + 2e-4 * want,
            "band {b}: {mean} ± {} vs eq. 11 {want}",
            sd / n.sqrt()
        );
    }
    // The aux DOP layer: sky light reaching flat ground is partly polarised, less than the dome's peak.
    let aux = EnviCube::open(out.join("radiance_aux.hdr")).unwrap();
    let k = chimes_renderer::AUX_LAYERS
        .iter()
        .position(|n| *n == "sky_dop")
        .unwrap();
    let layer = aux.band_image(k).unwrap();
    let mean_dop = layer.iter().sum::<f64>() / layer.len() as f64;
    assert!(
        mean_dop > 0.02 && mean_dop < blue_dop[dmax],
        "sky_dop layer mean {mean_dop}"
    );
}
