//! `chimes render` with every atmosphere source behind the one trait (issue #10): the embedded config
//! evaluated at `at`, a chimes LUT built from it evaluated at a fit's `fit.json` parameters, and the
//! libRadtran outputs exported from it give the same render inputs (Eg, Lp, τ per band; the sky dome);
//! a libRadtran sky-radiance run gives the dome; bad `[atmosphere]` sections are refused with the field named.
use chimes::atmosphere::AtmosphereConfig;
use chimes::atmosphere::config::AerosolModel;
use chimes::lut::{Axis, Lut, LutProvenance, format};
use chimes::scene::setup::{PreparedScene, prepare};
use chimes::sources::libradtran_sky::{self, SkyRunOptions};
use chimes::sources::{AtmosphereSource, EmbeddedSource, Terms, libradtran};
use std::path::Path;

const BANDS: [f64; 3] = [450.0, 550.0, 870.0];
const AOT_CONFIG: f64 = 0.4;
const AOT_AT: f64 = 0.2;

fn config() -> AtmosphereConfig {
    let mut c = AtmosphereConfig::selene();
    c.cloud = None;
    c.aerosol.model = AerosolModel::Continental;
    c.aerosol.aot550 = AOT_CONFIG;
    let wl: Vec<f64> = BANDS
        .iter()
        .flat_map(|b| (0..=6).map(move |i| b - 12.0 + 4.0 * i as f64))
        .collect();
    c.spectral.wavelengths_nm = Some(wl);
    c
}

fn at() -> Vec<(String, f64)> {
    vec![("aerosol.aot550".to_string(), AOT_AT)]
}

/// Bands, library, the atmosphere config, a LUT over the AOT built from it and a fit.json at AOT_AT.
fn write_common(dir: &Path) -> AtmosphereConfig {
    let c = config();
    std::fs::write(dir.join("atm.toml"), c.to_toml_string().unwrap()).unwrap();
    let mut bands = String::from("centre_nm,fwhm_nm\n");
    for b in BANDS {
        bands += &format!("{b},8\n");
    }
    std::fs::write(dir.join("bands.csv"), bands).unwrap();
    let mut lib = String::from("wavelength_nm,grey\n");
    for w in (400..=950).step_by(10) {
        lib += &format!("{w},0.3\n");
    }
    std::fs::write(dir.join("lib.csv"), lib).unwrap();
    let src = EmbeddedSource::new(c.clone()).unwrap();
    let lut = Lut::build(
        vec![Axis {
            name: "aerosol.aot550".into(),
            unit: "1".into(),
            values: vec![0.1, 0.2, 0.3],
        }],
        &src,
        LutProvenance {
            backend: "embedded".into(),
            base_config: Some(c.to_toml_string().unwrap()),
            ..LutProvenance::default()
        },
    )
    .unwrap();
    format::save(&lut, &dir.join("atm.lut")).unwrap();
    std::fs::write(
        dir.join("fit.json"),
        format!("{{\"parameters\": {{\"aerosol.aot550\": {AOT_AT}}}, \"nrmse\": [0.01]}}"),
    )
    .unwrap();
    c
}

fn scene(dir: &Path, name: &str, atmosphere: &str, sky_model: &str) -> std::path::PathBuf {
    let text = format!(
        r#"
[terrain]
gsd_m = 1.0
size = [8, 8]
height_m = 1.0
sensor_altitude_m = 944.0
[bands]
file = "bands.csv"
[atmosphere]
{atmosphere}
[materials]
library = "lib.csv"
[[materials.class]]
id = 0
spectrum = "grey"
[render]
spp = 2
projection = "orthographic"
normalise_sky = false
[sky]
model = "{sky_model}"
zenith_cells = 9
azimuth_cells = 24
"#
    );
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-12)
}

/// Largest relative difference of the per-band render terms.
fn terms_diff(a: &PreparedScene, b: &PreparedScene) -> f64 {
    let (x, y) = (&a.render_atmosphere.path, &b.render_atmosphere.path);
    let mut d: f64 = 0.0;
    for k in 0..x.bands() {
        d = d
            .max(rel(x.e_global_black[k], y.e_global_black[k]))
            .max(rel(x.path_radiance[k], y.path_radiance[k]))
            .max(rel(
                x.t_up_direct[k] + x.t_up_diffuse[k],
                y.t_up_direct[k] + y.t_up_diffuse[k],
            ))
            .max(rel(x.spherical_albedo[k], y.spherical_albedo[k]));
    }
    for (p, q) in a
        .render_atmosphere
        .sun_normal_w_m2_um
        .iter()
        .zip(&b.render_atmosphere.sun_normal_w_m2_um)
    {
        d = d.max(rel(*p, *q));
    }
    d
}

/// Largest relative difference between two sky domes, cell by cell and band by band, over the cells
/// whose centre is more than `aureole_deg` from the sun.
fn sky_diff(a: &PreparedScene, b: &PreparedScene, aureole_deg: f64) -> f64 {
    let (ga, gb) = (a.scene.sky.grid(), b.scene.sky.grid());
    assert_eq!(ga, gb);
    let (edges, na) = ga;
    let cells = (edges.len() - 1) * na;
    let mut d: f64 = 0.0;
    for c in 0..cells {
        let z = 0.5 * (edges[c / na] + edges[c / na + 1]);
        let dir =
            chimes_renderer::sky::direction_from_angles(z, (c % na) as f64 * 360.0 / na as f64);
        if dir.dot(a.scene.sun.direction).acos().to_degrees() < aureole_deg {
            continue;
        }
        for (p, q) in a.scene.sky.radiance(c).iter().zip(b.scene.sky.radiance(c)) {
            d = d.max(rel(*p, *q));
        }
    }
    d
}

#[test]
fn config_lut_and_libradtran_sources_give_the_same_render_inputs() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    let c = write_common(dir);
    let s_cfg = scene(
        dir,
        "cfg.toml",
        &format!("config = \"atm.toml\"\nat = {{ \"aerosol.aot550\" = {AOT_AT} }}"),
        "atmosphere",
    );
    let s_lut = scene(
        dir,
        "lut.toml",
        "lut = \"atm.lut\"\nparameters = \"fit.json\"",
        "atmosphere",
    );
    let s_raw = scene(dir, "raw.toml", "config = \"atm.toml\"", "atmosphere");
    let (p_cfg, p_lut, p_raw) = (
        prepare(&s_cfg).unwrap(),
        prepare(&s_lut).unwrap(),
        prepare(&s_raw).unwrap(),
    );
    // The LUT node at AOT_AT is the embedded model at AOT_AT: same bands, same dome.
    assert!(
        terms_diff(&p_cfg, &p_lut) < 1e-9,
        "{}",
        terms_diff(&p_cfg, &p_lut)
    );
    assert!(sky_diff(&p_cfg, &p_lut, 0.0) < 1e-9);
    assert!(p_lut.scene.sky.has_dop());
    assert_eq!(p_lut.atmosphere_parameters, at());
    // `at` is applied: the config's own AOT gives other terms.
    assert!(terms_diff(&p_cfg, &p_raw) > 1e-2);
    // The sun comes from the sources (azimuth from the LUT's base config).
    let (sza, saa) = c.solar_angles_deg().unwrap();
    for p in [&p_cfg, &p_lut] {
        let z = p.scene.sun.direction.z.acos().to_degrees();
        let az = p
            .scene
            .sun
            .direction
            .x
            .atan2(p.scene.sun.direction.y)
            .to_degrees();
        assert!((z - sza).abs() < 1e-6 && (az.rem_euclid(360.0) - saa).abs() < 1e-6);
    }
    // libRadtran outputs written from the same spectrum, imported through the scene.
    let spec = EmbeddedSource::new(c.clone())
        .unwrap()
        .spectrum(&at())
        .unwrap();
    let t = Terms::from_spectrum(&spec);
    std::fs::write(dir.join("a0.out"), libradtran::write(&t, 0.0, 0.944)).unwrap();
    std::fs::write(dir.join("a1.out"), libradtran::write(&t, 1.0, 0.944)).unwrap();
    let imp = format!(
        "import = {{ format = \"libradtran\", files = [\"a0.out\", \"a1.out\"], solar_zenith_deg = {sza} }}\nsun_azimuth_deg = {saa}"
    );
    let p_imp = prepare(&scene(dir, "imp.toml", &imp, "auto")).unwrap();
    // (The exported files carry Eg_dif = μs E0 Tdif Tg_down; the embedded model's diffuse path has its
    // own gas transmittance: ≈ 1e-4 at these bands.)
    assert!(
        terms_diff(&p_cfg, &p_imp) < 5e-4,
        "{}",
        terms_diff(&p_cfg, &p_imp)
    );
    // No sky radiance in those outputs: `auto` falls back to the isotropic sky, `atmosphere` says why.
    assert_eq!(p_imp.scene.sky.grid().1, 1);
    let e = prepare(&scene(dir, "imp2.toml", &imp, "atmosphere"))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("sky_file"), "{e}");
    // And the whole CLI renders from the LUT and logs its source.
    let out = dir.join("out");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_chimes"))
        .args([
            "render",
            s_lut.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let log = std::fs::read_to_string(out.join("render_log.json")).unwrap();
    assert!(
        log.contains("lut:") && log.contains("aerosol.aot550"),
        "{log}"
    );
    assert!(out.join("sky_dome.hdr").exists());
}

#[test]
fn libradtran_sky_run_of_the_embedded_model_gives_its_dome() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    let c = write_common(dir);
    let (sza, saa) = c.solar_angles_deg().unwrap();
    let src = EmbeddedSource::new(c.clone()).unwrap();
    let spec = src.spectrum(&at()).unwrap();
    // The model's sky on a uvspec-like grid: 18 zeniths, phi0 … phi0+180 every 15° (half circle).
    let zen: Vec<f64> = (0..18).map(|i| 2.5 + 5.0 * i as f64).collect();
    let az: Vec<f64> = (0..=12).map(|k| saa + 15.0 * k as f64).collect();
    let sky = src.sky_radiance_on_grid(&at(), &zen, &az).unwrap().unwrap();
    let opts = SkyRunOptions {
        phi0_deg: 30.0,
        sun_azimuth_deg: saa,
        unit_factor: 1.0,
    };
    let text = libradtran_sky::write_sky(
        &sky,
        &spec.e_dir_ground_w_m2_um,
        &spec.e_dif_ground_w_m2_um,
        &opts,
    );
    std::fs::write(dir.join("sky.out"), &text).unwrap();
    let run = libradtran_sky::import_sky(&dir.join("sky.out"), &opts, 0.1).unwrap();
    // Physics: the dome's cosine integral is the model's own diffuse irradiance (independent flux solution).
    let m = libradtran_sky::energy_mismatch(&run);
    assert!(m < 0.03, "cosine integral vs E_dif: {m}");
    // Mirrored to the full circle: 24 azimuths.
    assert_eq!(run.sky.azimuth_deg.len(), 24);
    // A scene with the imported atmosphere + this sky file has the model's dome (shape) within the
    // resampling error, and the brightest cell of the aureole towards the sun.
    let t = Terms::from_spectrum(&spec);
    std::fs::write(dir.join("a0.out"), libradtran::write(&t, 0.0, 0.944)).unwrap();
    std::fs::write(dir.join("a1.out"), libradtran::write(&t, 1.0, 0.944)).unwrap();
    let imp = format!(
        "import = {{ format = \"libradtran\", files = [\"a0.out\", \"a1.out\"], solar_zenith_deg = {sza} }}\nsun_azimuth_deg = {saa}\nsky_file = \"sky.out\"\nsky_phi0_deg = 30.0"
    );
    let p_imp = prepare(&scene(dir, "imp.toml", &imp, "atmosphere")).unwrap();
    let s_cfg = scene(
        dir,
        "cfg.toml",
        &format!("config = \"atm.toml\"\nat = {{ \"aerosol.aot550\" = {AOT_AT} }}"),
        "atmosphere",
    );
    let p_cfg = prepare(&s_cfg).unwrap();
    // Outside the aureole (within 15° of the sun the 5° × 15° run under-resolves the forward peak).
    let dsky = sky_diff(&p_cfg, &p_imp, 15.0);
    eprintln!("imported vs model dome outside 15° of the sun: max rel. difference {dsky:.4}");
    assert!(dsky < 0.05, "imported vs model dome: {dsky}");
    assert!(!p_imp.scene.sky.has_dop());
    let (edges, na) = p_imp.scene.sky.grid();
    let nz = edges.len() - 1;
    let brightest = (0..nz * na)
        .max_by(|&a, &b| p_imp.scene.sky.radiance(a)[1].total_cmp(&p_imp.scene.sky.radiance(b)[1]))
        .unwrap();
    let a_deg = (brightest % na) as f64 * 360.0 / na as f64;
    let da = ((a_deg - saa + 180.0).rem_euclid(360.0) - 180.0).abs();
    assert!(
        da <= 360.0 / na as f64,
        "brightest sky at azimuth {a_deg}, sun at {saa}"
    );
    // A wrong phi0 leaves half the circle unsampled: the energy check refuses it.
    let wrong = imp.replace("sky_phi0_deg = 30.0", "sky_phi0_deg = 120.0");
    let e = prepare(&scene(dir, "wrong.toml", &wrong, "atmosphere"))
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("sky.out") && e.contains("cosine integral"),
        "{e}"
    );
}

#[test]
fn bad_atmosphere_sections_name_the_field() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    write_common(dir);
    let err = |name: &str, atm: &str| -> String {
        match prepare(&scene(dir, name, atm, "auto")) {
            Ok(_) => panic!("{atm} accepted"),
            Err(e) => e.to_string(),
        }
    };
    let e = err("two.toml", "config = \"atm.toml\"\nlut = \"atm.lut\"");
    assert!(
        e.contains("exactly one") && e.contains("config, lut"),
        "{e}"
    );
    let e = err("none.toml", "sun_zenith_deg = 30.0");
    assert!(e.contains("exactly one"), "{e}");
    let e = err(
        "param.toml",
        "lut = \"atm.lut\"\nat = { \"aerosol.aot550\" = 0.2, \"cloud.liquid_water_g_m3\" = 0.1 }",
    );
    assert!(
        e.contains("cloud.liquid_water_g_m3") && e.contains("aerosol.aot550"),
        "{e}"
    );
    std::fs::write(dir.join("bad_fit.json"), "{\"nrmse\": 1}").unwrap();
    let e = err(
        "fit.toml",
        "config = \"atm.toml\"\nparameters = \"bad_fit.json\"",
    );
    assert!(
        e.contains("bad_fit.json") && e.contains("parameters"),
        "{e}"
    );
    let e = err("noat.toml", "lut = \"atm.lut\"");
    assert!(e.contains("aerosol.aot550") && e.contains("at"), "{e}");
    let e = err(
        "sza.toml",
        "lut = \"atm.lut\"\nat = { \"aerosol.aot550\" = 0.2 }\nsun_zenith_deg = 50.0",
    );
    assert!(
        e.contains("sun_zenith_deg") && e.contains("disagrees"),
        "{e}"
    );
    let e = err(
        "imp.toml",
        "import = { format = \"libradtran\", files = [\"a0.out\"], solar_zenith_deg = 30.0 }",
    );
    assert!(e.contains("import.files"), "{e}");
    let e = err(
        "miss.toml",
        "import = { format = \"modtran\", files = [\"nope.tp7\"] }\nsun_azimuth_deg = 0.0",
    );
    assert!(e.contains("nope.tp7"), "{e}");
    std::fs::write(
        dir.join("sky.out"),
        "550.0 1.0 0.5 0 0 0 0\n 0.0 90.0\n0.5 0.1 0.1 0.1\n",
    )
    .unwrap();
    let e = err("sky.toml", "config = \"atm.toml\"\nsky_file = \"sky.out\"");
    assert!(e.contains("sky.out") && e.contains("umu < 0"), "{e}");
}

#[test]
fn modtran_json_sky_cases_of_the_embedded_model_give_its_dome() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    let c = write_common(dir);
    let (sza, saa) = c.solar_angles_deg().unwrap();
    let src = EmbeddedSource::new(c.clone()).unwrap();
    // One MODTRAN case per line of sight looking up: 18 zeniths × |PARM1| 0…180 every 15°.
    let zen: Vec<f64> = (0..18).map(|i| 2.5 + 5.0 * i as f64).collect();
    let az: Vec<f64> = (0..=12).map(|k| saa + 15.0 * k as f64).collect();
    let sky = src.sky_radiance_on_grid(&at(), &zen, &az).unwrap().unwrap();
    std::fs::write(
        dir.join("sky.json"),
        chimes::sources::modtran::sky::write_sky(&sky, sza, saa),
    )
    .unwrap();
    let read = chimes::sources::modtran::sky::read_sky(&dir.join("sky.json"), saa, None).unwrap();
    assert_eq!((read.zenith_deg.len(), read.azimuth_deg.len()), (18, 24));
    // µW cm-2 sr-1 nm-1 in the file: the values come back in W m-2 sr-1 um-1.
    let k = read
        .azimuth_deg
        .iter()
        .position(|a| (a - saa.rem_euclid(360.0)).abs() < 1e-6)
        .unwrap();
    assert!(
        rel(
            read.radiance_w_m2_sr_um[read.index(3, 4, k)],
            sky.radiance_w_m2_sr_um[sky.index(3, 4, 0)]
        ) < 1e-9
    );
    let s_cfg = scene(
        dir,
        "cfg.toml",
        &format!("config = \"atm.toml\"\nat = {{ \"aerosol.aot550\" = {AOT_AT} }}"),
        "atmosphere",
    );
    let s_mod = scene(
        dir,
        "mod.toml",
        &format!(
            "config = \"atm.toml\"\nat = {{ \"aerosol.aot550\" = {AOT_AT} }}\nsky_file = \"sky.json\"\nsky_format = \"modtran_json\""
        ),
        "atmosphere",
    );
    let (p_cfg, p_mod) = (prepare(&s_cfg).unwrap(), prepare(&s_mod).unwrap());
    let dsky = sky_diff(&p_cfg, &p_mod, 15.0);
    eprintln!(
        "MODTRAN-format dome vs model dome outside 15° of the sun: {dsky:.4}; {:?}",
        p_mod.atmosphere_notes
    );
    assert!(dsky < 0.05, "{dsky}");
    // A missing line of sight is named.
    let text = std::fs::read_to_string(dir.join("sky.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["MODTRAN"].as_array_mut().unwrap().remove(5);
    std::fs::write(dir.join("sky.json"), v.to_string()).unwrap();
    let e = prepare(&s_mod).err().unwrap().to_string();
    assert!(e.contains("sky.json") && e.contains("missing"), "{e}");
}
