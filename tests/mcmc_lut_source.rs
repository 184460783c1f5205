//! `chimes mcmc` with `[forward] model = "lut"` (issue #10: fit, mcmc and render use a chimes LUT
//! interchangeably with the direct model): the posterior sampled on a table built from the analytic stand-in
//! and read back from disk has the medians of the posterior sampled on the stand-in itself (same seed,
//! walkers and steps; differences well inside the posterior width), and both contain the synthetic truth.
mod cli_common;
mod fit_common;
use chimes::fit::standin::StandInAtmosphere;
use chimes::lut::{Lut, LutProvenance, format};
use cli_common::chimes_ok;
use fit_common::*;

fn summary(dir: &std::path::Path) -> Vec<(String, f64, f64)> {
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    v["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["name"].as_str().unwrap().to_string(),
                p["median"].as_f64().unwrap(),
                p["sd"].as_f64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn mcmc_on_a_reimported_lut_samples_the_direct_posterior() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    let truth = [0.14, 0.12];
    let direct = cw_aot_scenario(dir, truth);
    let file: chimes::fit::scenario::ScenarioFile = chimes::io::config::load_toml(&direct).unwrap();
    let src = StandInAtmosphere::from_config(&file.atmosphere_config()).unwrap();
    let lut = Lut::build(
        vec![
            axis("cloud.liquid_water_g_m3", 0.01, 0.25, 49),
            axis("aerosol.aot550", 0.0, 0.5, 26),
        ],
        &src,
        LutProvenance {
            backend: "standin".into(),
            ..LutProvenance::default()
        },
    )
    .unwrap();
    format::save(&lut, &dir.join("atm_lut")).unwrap();
    let mcmc = "\n[mcmc]\nwalkers = 8\nsteps = 400\nseed = 5\n";
    let text = std::fs::read_to_string(&direct).unwrap();
    assert!(text.contains("model = \"standin\""));
    std::fs::write(&direct, text.clone() + mcmc).unwrap();
    let via_lut = dir.join("fit_lut.toml");
    std::fs::write(
        &via_lut,
        text.replace(
            "model = \"standin\"",
            "model = \"lut\"\ntable = \"atm_lut\"",
        ) + mcmc,
    )
    .unwrap();
    let run = |scenario: &std::path::Path, out: &str| {
        let o = dir.join(out);
        chimes_ok(&[
            "mcmc",
            scenario.to_str().unwrap(),
            "--out",
            o.to_str().unwrap(),
            "--quiet",
        ]);
        summary(&o)
    };
    let (a, b) = (run(&direct, "direct"), run(&via_lut, "lut"));
    assert_eq!(a.len(), 2);
    for (i, ((na, ma, sa), (nb, mb, sb))) in a.iter().zip(&b).enumerate() {
        assert_eq!(na, nb);
        eprintln!(
            "{na}: direct {ma:.5} ± {sa:.5}, LUT {mb:.5} ± {sb:.5}, truth {}",
            truth[i]
        );
        assert!(
            (ma - mb).abs() < 0.25 * sa,
            "{na}: medians {ma} vs {mb} (sd {sa})"
        );
        assert!((sa / sb - 1.0).abs() < 0.25, "{na}: widths {sa} vs {sb}");
        assert!(
            (mb - truth[i]).abs() < 4.0 * sb + 1e-3,
            "{na}: {mb} vs truth {}",
            truth[i]
        );
    }
}
