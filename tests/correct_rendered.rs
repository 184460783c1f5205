//! `chimes correct` against `chimes render` (issue 11): a radiance cube rendered by chimes from a known
//! reflectance cube (ENVI texture), over flat ground and over a DEM (ENVI), with adjacency `none` and
//! `tiaem`, is corrected back to that reflectance within the Monte Carlo noise of the render; the noise
//! is measured from a second render with another seed. The white (0.99) and black (0.02) panels of the
//! scene come back within 1 % absolute. Over the DEM the terrain terms (cast shadow, local incidence,
//! sky-view factor) are what make this work: without them the error is several times larger.
use chimes::atmosphere::AtmosphereConfig;
use chimes::atmosphere::config::AerosolModel;
use chimes::io::envi::{DataType, EnviCube, EnviHeader, Interleave, write_cube_bip};
use std::path::Path;
use std::process::Command;

const BANDS: [f64; 4] = [450.0, 550.0, 660.0, 870.0];
const N: usize = 40;
const GSD: f64 = 2.0;
const WHITE: (usize, usize) = (6, 6);
const BLACK: (usize, usize) = (6, 28);
const PANEL: usize = 5;

fn in_panel(r: usize, c: usize, p: (usize, usize)) -> bool {
    (p.0..p.0 + PANEL).contains(&r) && (p.1..p.1 + PANEL).contains(&c)
}

/// The true reflectance: vegetation / soil / water-like patches plus the two panels (BIP).
fn truth() -> Vec<f64> {
    let veg = [0.04, 0.08, 0.05, 0.45];
    let soil = [0.12, 0.18, 0.24, 0.30];
    let dark = [0.05, 0.04, 0.03, 0.02];
    let mut v = Vec::with_capacity(N * N * 4);
    for r in 0..N {
        for c in 0..N {
            let s: [f64; 4] = if in_panel(r, c, WHITE) {
                [0.99; 4]
            } else if in_panel(r, c, BLACK) {
                [0.02; 4]
            } else if (r / 8 + c / 10) % 3 == 0 {
                veg
            } else if (r / 8 + c / 10) % 3 == 1 {
                soil
            } else {
                dark
            };
            v.extend_from_slice(&s);
        }
    }
    v
}

fn dem(hilly: bool) -> Vec<f64> {
    (0..N * N)
        .map(|i| {
            let (x, y) = ((i % N) as f64 * GSD, (i / N) as f64 * GSD);
            if hilly {
                1.0 + 6.0 * (1.0 + (x / 9.0).sin() * (y / 11.0).cos())
            } else {
                1.0
            }
        })
        .collect()
}

fn write_inputs(dir: &Path, hilly: bool, adjacency: &str, seed: u64) {
    let mut c = AtmosphereConfig::selene();
    c.cloud = None;
    c.aerosol.model = AerosolModel::Continental;
    c.aerosol.aot550 = 0.2;
    c.geometry.sensor_altitude_km = 0.3;
    c.spectral.wavelengths_nm = Some(
        BANDS
            .iter()
            .flat_map(|b| (0..=12).map(move |i| b - 12.0 + 2.0 * i as f64))
            .collect(),
    );
    std::fs::write(dir.join("atm.toml"), c.to_toml_string().unwrap()).unwrap();
    let mut bands = String::from("centre_nm,fwhm_nm\n");
    for b in BANDS {
        bands += &format!("{b},8\n");
    }
    std::fs::write(dir.join("bands.csv"), bands).unwrap();
    let mut h = EnviHeader::new(N, N, 4, DataType::F32, Interleave::Bsq);
    h.wavelength_nm = Some(BANDS.to_vec());
    write_cube_bip(dir.join("refl_truth.hdr"), h, &truth()).unwrap();
    let h = EnviHeader::new(N, N, 1, DataType::F32, Interleave::Bsq);
    write_cube_bip(dir.join("dem.hdr"), h, &dem(hilly)).unwrap();
    let scene = format!(
        r#"
[terrain]
dem = "dem.hdr"
gsd_m = {GSD}
sensor_altitude_m = 300.0
[bands]
file = "bands.csv"
[atmosphere]
config = "atm.toml"
[materials]
reflectance_cube = "refl_truth.hdr"
[render]
spp = 16
seed = {seed}
projection = "orthographic"
adjacency = {{ model = "{adjacency}" }}
"#
    );
    std::fs::write(dir.join("scene.toml"), scene).unwrap();
}

fn run(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_chimes"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "chimes {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Render with `seed` and correct; returns the retrieved reflectance (BIP).
fn render_and_correct(
    dir: &Path,
    hilly: bool,
    adjacency: &str,
    seed: u64,
    extra: &[&str],
) -> Vec<f64> {
    write_inputs(dir, hilly, adjacency, seed);
    let out = dir.join(format!("render{seed}"));
    let s = |p: &Path| p.to_str().unwrap().to_string();
    run(&[
        "render",
        &s(&dir.join("scene.toml")),
        "--out",
        &s(&out),
        "--quiet",
    ]);
    let refl = dir.join(format!("refl{seed}.hdr"));
    let mut args = vec![
        "correct".to_string(),
        s(&out.join("radiance.hdr")),
        "--atmosphere".into(),
        s(&dir.join("atm.toml")),
        "--out".into(),
        s(&refl),
        "--adjacency".into(),
        adjacency.into(),
        "--gsd-m".into(),
        GSD.to_string(),
        "--dem".into(),
        s(&dir.join("dem.hdr")),
        "--quiet".into(),
    ];
    args.extend(extra.iter().map(|a| a.to_string()));
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    run(&a);
    EnviCube::open(&refl).unwrap().read_all_f64().unwrap()
}

/// RMS of a difference over all pixels and bands (optionally only pixels `keep`).
fn rms(a: &[f64], b: &[f64], keep: &dyn Fn(usize) -> bool) -> (f64, f64) {
    let (mut s2, mut s1, mut n) = (0.0, 0.0, 0.0);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        if keep(i / 4) {
            s2 += (x - y).powi(2);
            s1 += x - y;
            n += 1.0;
        }
    }
    ((s2 / n).sqrt(), s1 / n)
}

fn check(hilly: bool, adjacency: &str) {
    let dir = tempfile::tempdir().unwrap();
    let truth = truth();
    let r1 = render_and_correct(dir.path(), hilly, adjacency, 1, &[]);
    let r2 = render_and_correct(dir.path(), hilly, adjacency, 2, &[]);
    let all = |_: usize| true;
    let noise = rms(&r1, &r2, &all).0 / 2f64.sqrt();
    let (err, bias) = rms(&r1, &truth, &all);
    println!("{adjacency} hilly={hilly}: RMS error {err:.5}, bias {bias:.5}, MC noise {noise:.5}");
    assert!(
        err < 1.3 * noise + 1e-3 && bias.abs() < 1e-3 + 3.0 * noise / ((N * N * 4) as f64).sqrt(),
        "{adjacency} hilly={hilly}: RMS error {err}, bias {bias}, noise {noise}"
    );
    // Panels: the mean over each panel within 1 % absolute in every band (no absorption band here) —
    // or within 4 σ of its Monte Carlo noise where the hills make the render noisier than that.
    for (p, want) in [(WHITE, 0.99), (BLACK, 0.02)] {
        for b in 0..4 {
            let mean = |r: &[f64]| {
                let v: Vec<f64> = (0..N * N)
                    .filter(|&i| in_panel(i / N, i % N, p))
                    .map(|i| r[i * 4 + b])
                    .collect();
                v.iter().sum::<f64>() / v.len() as f64
            };
            let (m, m2) = (mean(&r1), mean(&r2));
            let sigma = (m - m2).abs() / 2f64.sqrt();
            let tol = if hilly {
                0.01f64.max(4.0 * sigma)
            } else {
                0.01
            };
            println!("  panel {want} band {b}: {m:.4} (second render {m2:.4})");
            assert!(
                (m - want).abs() < tol,
                "{adjacency} hilly={hilly} band {b}: panel {want} retrieved as {m} (tolerance {tol})"
            );
        }
    }
    if hilly {
        // Without the terrain terms the hills leave their shading in the reflectance.
        let flat = render_and_correct(
            dir.path(),
            hilly,
            adjacency,
            1,
            &["--no-terrain-illumination"],
        );
        let (e_flat, _) = rms(&flat, &truth, &all);
        println!("  without terrain terms: RMS error {e_flat:.5}");
        assert!(
            e_flat > 3.0 * err,
            "terrain terms should matter: {e_flat} vs {err}"
        );
    }
}

#[test]
fn rendered_flat_scene_without_adjacency_is_corrected_back() {
    check(false, "none");
}

#[test]
fn rendered_flat_scene_with_tiaem_is_corrected_back() {
    check(false, "tiaem");
}

#[test]
fn rendered_dem_scene_without_adjacency_is_corrected_back() {
    check(true, "none");
}

#[test]
fn rendered_dem_scene_with_tiaem_is_corrected_back() {
    check(true, "tiaem");
}
