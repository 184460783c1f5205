//! LUT accuracy against the direct model and its cache; `chimes fit` end to end on fits/selene.
mod cli_common;
mod fit_common;
use chimes::fit::scenario::{Scenario, ScenarioOptions};
use chimes::fit::{Method, SolverConfig, run_fit};
use cli_common::{assert_error, chimes, chimes_ok};
use fit_common::*;

#[test]
fn lut_is_accurate_cached_and_gives_the_direct_optimum() {
    let dir = tempfile::tempdir().unwrap();
    let path = cw_aot_scenario(dir.path(), [0.13, 0.17]);
    let text = std::fs::read_to_string(&path).unwrap()
        + "lut = true\nlut_nodes = 13\nlut_test_points = 30\n";
    std::fs::write(&path, text).unwrap();
    let cache = dir.path().join("cache");
    let opts = ScenarioOptions {
        cache_dir: Some(cache.clone()),
        no_lut: false,
    };
    let sc = Scenario::load(&path, &opts).unwrap();
    let info = sc.lut.clone().unwrap();
    assert!(!info.from_cache);
    let err = info.error.unwrap();
    assert!(err.max_relative < 1e-3, "{err:?}");
    // Independent check at the truth: LUT vs direct model.
    let lut_r = sc.problem.panel_radiance(&[0.13, 0.17]).unwrap();
    let dir_r = sc
        .direct
        .as_ref()
        .unwrap()
        .panel_radiance(&[0.13, 0.17])
        .unwrap();
    for (a, b) in lut_r.iter().flatten().zip(dir_r.iter().flatten()) {
        assert!((a - b).abs() <= 1e-3 * b.abs() + 1e-9, "{a} vs {b}");
    }
    let r = run_fit(
        &sc.problem,
        &SolverConfig::with_method(Method::NelderMead),
        false,
    )
    .unwrap();
    assert!(
        (r.parameters[0] - 0.13).abs() < 2e-3 && (r.parameters[1] - 0.17).abs() < 5e-3,
        "{:?}",
        r.parameters
    );
    // Second load: from the cache, same key, same interpolated values.
    let sc2 = Scenario::load(&path, &opts).unwrap();
    let info2 = sc2.lut.clone().unwrap();
    assert!(info2.from_cache && info2.key == info.key);
    assert_eq!(
        sc2.problem.panel_radiance(&[0.1, 0.2]).unwrap(),
        sc.problem.panel_radiance(&[0.1, 0.2]).unwrap()
    );
    // A changed input (aerosol model) changes the key.
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("model = \"continental\"", "model = \"maritime\"");
    std::fs::write(&path, text).unwrap();
    let sc3 = Scenario::load(&path, &opts).unwrap();
    assert_ne!(sc3.lut.unwrap().key, info.key);
}

#[test]
fn chimes_fit_selene_end_to_end() {
    let root = env!("CARGO_MANIFEST_DIR");
    let out = tempfile::tempdir().unwrap();
    let o = chimes_ok(&[
        "fit",
        &format!("{root}/fits/selene/fit.toml"),
        "--quiet",
        "--out",
        out.path().to_str().unwrap(),
    ]);
    assert!(
        o.stdout.is_empty(),
        "--quiet printed: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    for f in [
        "fit.json",
        "spectra.csv",
        "fit.png",
        "fit_white.png",
        "fit_black.png",
        "trace.csv",
        "convergence.png",
    ] {
        assert!(out.path().join(f).exists(), "{f}");
    }
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("fit.json")).unwrap())
            .unwrap();
    let cw = j["parameters"]["cloud.liquid_water_g_m3"].as_f64().unwrap();
    let r = j["parameters"]["cloud.thickness_km"].as_f64().unwrap();
    // The synthetic panels were made at Cw = 0.22, R = 0.024 (SNR 200): the product is what the data fix.
    assert!(
        (cw * r - 0.22 * 0.024).abs() / (0.22 * 0.024) < 0.03,
        "Cw·R = {}",
        cw * r
    );
    assert!(j["identifiability"]["degenerate"].as_bool().unwrap());
    assert!(j["nrmse_fit"]["white"].as_f64().unwrap() > 0.9);
    // The (δ, R) scenario fixes δ = 3 Cw R / (2 ρw r) = 0.9508 of the same panels (eq. 25).
    let tau_out = out.path().join("tau");
    chimes_ok(&[
        "fit",
        &format!("{root}/fits/selene/fit_tau.toml"),
        "--quiet",
        "--out",
        tau_out.to_str().unwrap(),
    ]);
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tau_out.join("fit.json")).unwrap()).unwrap();
    let delta = j["parameters"]["cloud.optical_depth"].as_f64().unwrap();
    let want = 3.0 * 0.22 * 24.0 / (2.0 * 8.33);
    assert!(
        (delta - want).abs() < 5e-3 * want,
        "δ = {delta}, truth {want}"
    );
    assert!(!j["identifiability"]["degenerate"].as_bool().unwrap());
    // A bad scenario path is a one-line error (exit code 2) naming the file.
    let o = chimes(&["fit", "nope.toml", "--out", out.path().to_str().unwrap()]);
    assert_error(&o, &["nope.toml"]);
}
