//! `background = "scene mean"` (eq. 13 with the scene's mean reflectance): a scene that is a homogeneous
//! grey ground of ρ = 0.3 (its pixels are the eq. 11 radiance of that ground) must give the same panel
//! radiance as the explicit `background = 0.3`, from an ENVI cube or a CSV, and a fit with it must recover
//! the truth. Run on the analytic stand-in atmosphere (cheap).
mod fit_common;
use chimes::fit::scenario::{Scenario, ScenarioOptions, synthesize};
use chimes::fit::{Method, SolverConfig, run_fit};
use chimes::io::envi::{DataType, EnviHeader, Interleave, write_cube_bip};
use chimes::io::spectra_csv::SpectraTable;
use fit_common::*;
use std::path::Path;

const TRUTH: [f64; 2] = [0.14, 0.12];

fn truth() -> Vec<(String, f64)> {
    vec![
        ("cloud.liquid_water_g_m3".into(), TRUTH[0]),
        ("aerosol.aot550".into(), TRUTH[1]),
    ]
}

fn frees() -> String {
    free("cloud.liquid_water_g_m3", 0.01, 0.25, 0.1) + &free("aerosol.aot550", 0.0, 0.5, 0.3)
}

/// Band radiance of every panel of the scenario at `p`.
fn model_radiance(path: &Path, p: &[f64]) -> Vec<f64> {
    let sc = Scenario::load(path, &ScenarioOptions::default()).unwrap();
    let m = sc.problem.model();
    let mut out = vec![0.0; m.n_panels() * m.n_bands()];
    let mut scratch = vec![0.0; m.scratch_len()];
    m.band_radiance_into(p, &mut scratch, &mut out).unwrap();
    out
}

fn set_background(path: &Path, background: &str) {
    let text = std::fs::read_to_string(path).unwrap().replace(
        "measured = \"black.csv\"",
        &format!("measured = \"black.csv\"\n{background}"),
    );
    std::fs::write(
        path,
        text.replace(
            "measured = \"white.csv\"",
            &format!("measured = \"white.csv\"\n{background}"),
        ),
    )
    .unwrap();
}

#[test]
fn scene_mean_background_equals_the_explicit_background_of_a_homogeneous_scene() {
    // The scene: the eq. 11 radiance of a homogeneous ρ = 0.3 ground at the truth (the "white" panel of
    // a scenario whose white panel is 0.3).
    let grey_dir = tempfile::tempdir().unwrap();
    let grey = scenario(grey_dir.path(), &frees(), "", "", "");
    let t = std::fs::read_to_string(&grey)
        .unwrap()
        .replace("reflectance = 0.99", "reflectance = 0.3");
    std::fs::write(&grey, t).unwrap();
    synthesize(&grey, &truth(), None, 1).unwrap();
    let scene = SpectraTable::read(grey_dir.path().join("white.csv")).unwrap();
    let l_grey = scene.column("radiance_w_m2_sr_um").unwrap();
    let nb = l_grey.len();

    // Reference: panels in an explicit background 0.3 (eq. 13); their radiance is the measurement.
    let dir = tempfile::tempdir().unwrap();
    let explicit = scenario(dir.path(), &frees(), "", "", "");
    set_background(&explicit, "background = 0.3");
    synthesize(&explicit, &truth(), None, 1).unwrap();
    let want = model_radiance(&explicit, &TRUTH);
    let (lw, lb) = (&want[..nb], &want[nb..]);
    // Eq. 13 differs from eq. 11 for the black panel in a grey background: the comparison is not trivial.
    let homogeneous_dir = tempfile::tempdir().unwrap();
    let homogeneous = scenario(homogeneous_dir.path(), &frees(), "", "", "");
    synthesize(&homogeneous, &truth(), None, 1).unwrap();
    let h11 = model_radiance(&homogeneous, &TRUTH);
    let max_rel = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs() / y.abs().max(1e-9))
            .fold(0.0f64, f64::max)
    };
    assert!(max_rel(&h11, &want) > 0.05, "{}", max_rel(&h11, &want));

    // A 3 × 4 cube: white panel at (0, 0), black at (0, 1), a no-data pixel at (0, 2), and 9 pixels chosen
    // so that the mean of all 11 valid pixels is exactly the grey radiance.
    let (rows, cols, ignore) = (3, 4, -9999.0);
    let mut data = vec![0.0; rows * cols * nb];
    for b in 0..nb {
        let rest = (11.0 * l_grey[b] - lw[b] - lb[b]) / 9.0;
        assert!(rest > 0.0);
        for k in 0..rows * cols {
            data[k * nb + b] = match k {
                0 => lw[b],
                1 => lb[b],
                2 => ignore,
                _ => rest,
            };
        }
    }
    let mut h = EnviHeader::new(cols, rows, nb, DataType::F64, Interleave::Bip);
    h.wavelength_nm = Some(scene.wavelength_nm.clone());
    h.data_ignore_value = Some(ignore);
    write_cube_bip(dir.path().join("scene.hdr"), h, &data).unwrap();
    std::fs::copy(
        grey_dir.path().join("white.csv"),
        dir.path().join("grey.csv"),
    )
    .unwrap();

    let text = std::fs::read_to_string(&explicit).unwrap();
    let from_cube = text
        .replace(
            "measured = \"white.csv\"",
            "cube = \"scene.hdr\"\nroi = [0, 1, 0, 1]",
        )
        .replace(
            "measured = \"black.csv\"",
            "cube = \"scene.hdr\"\nroi = [0, 1, 1, 2]",
        )
        .replace("background = 0.3", "background = \"scene mean\"");
    let from_csv = text.replace(
        "background = 0.3",
        "background = \"scene mean\"\nscene_mean_radiance = \"grey.csv\"",
    );
    for (name, text) in [("cube", from_cube), ("csv", from_csv)] {
        let p = dir.path().join(format!("{name}.toml"));
        std::fs::write(&p, text).unwrap();
        let got = model_radiance(&p, &TRUTH);
        let e = max_rel(&got, &want);
        assert!(e < 2e-3, "{name}: scene-mean vs explicit background: {e}");
        // A fit with the scene-mean background recovers the truth of the explicit-background panels.
        let sc = Scenario::load(&p, &ScenarioOptions::default()).unwrap();
        let r = run_fit(
            &sc.problem,
            &SolverConfig {
                method: Method::NelderMead,
                ..SolverConfig::default()
            },
            false,
        )
        .unwrap();
        for (got, want) in r.parameters.iter().zip(TRUTH) {
            assert!((got - want).abs() < 3e-3 * want, "{name}: {got} vs {want}");
        }
    }

    // Without a cube or a scene-mean spectrum the keyword is a clear error.
    let p = dir.path().join("bad.toml");
    std::fs::write(
        &p,
        text.replace("background = 0.3", "background = \"scene mean\""),
    )
    .unwrap();
    let e = Scenario::load(&p, &ScenarioOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("scene_mean_radiance") && e.contains("white"),
        "{e}"
    );
}
