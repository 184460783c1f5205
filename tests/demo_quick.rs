//! `chimes demo --quick` end to end: every step runs, the report is written; the fitted Cw·R (the
//! well-constrained combination of eq. 25) is at the hidden truth when the truth is rendered with the fit's
//! own adjacency model (BOAEM control) and within the documented model error for the volumetric truth; the
//! (δ, R) chain explores the weakly constrained R direction instead of staying in its start ball.
use std::process::Command;

#[test]
fn quick_demo_runs_end_to_end_and_recovers_cloud_optical_depth() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let st = Command::new(env!("CARGO_BIN_EXE_chimes"))
        .args(["demo", "--quick", "--quiet", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(st.success());
    for f in [
        "report.md",
        "report.html",
        "fit/fit.json",
        "mcmc/summary.json",
        "mcmc_tau/summary.json",
        "fit_control/fit.json",
        "truth/radiance.hdr",
        "compare_tiaem_dem/summary.json",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let read = |f: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join(f)).unwrap()).unwrap()
    };
    let product = |f: &str| {
        let p = &read(f)["parameters"];
        p["cloud.liquid_water_g_m3"].as_f64().unwrap() * p["cloud.thickness_km"].as_f64().unwrap()
    };
    let truth = 0.12 * 0.015; // demo::TRUE_CW_G_M3 · TRUE_R_KM
    // BOAEM-rendered truth: the fit's own forward model (eq. 13), 4 spp + SNR 300 noise only.
    let control = product("fit_control/fit.json");
    assert!(
        (control / truth - 1.0).abs() < 0.03,
        "control Cw·R fitted {control}, truth {truth}"
    );
    // Volumetric truth: the eq. 13 fit model does not reproduce it (model error, reported).
    let fitted = product("fit/fit.json");
    assert!(
        (fitted / truth - 1.0).abs() < 0.25,
        "Cw·R fitted {fitted}, truth {truth}"
    );
    let s = read("mcmc_tau/summary.json");
    let par = |i: usize, k: &str| s["parameters"][i][k].as_f64().unwrap();
    assert_eq!(s["parameters"][0]["name"], "cloud.optical_depth");
    let delta_truth = 3.0 * 0.12 * 15.0 / (2.0 * 8.33);
    assert!((par(0, "median") / delta_truth - 1.0).abs() < 0.25);
    // R is barely constrained: its 16–84 % interval must span a good part of [0.005, 0.040] km.
    let r_width = par(1, "q84") - par(1, "q16");
    assert!(
        r_width > 0.2 * 0.035,
        "R posterior 16–84 % width {r_width} km"
    );
    let acc = s["acceptance_mean"].as_f64().unwrap();
    assert!(acc > 0.2 && acc < 0.9, "acceptance {acc}");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("(δ, R)") && report.contains("control"));
    let cmp: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("compare_tiaem_dem/summary.json")).unwrap(),
    )
    .unwrap();
    assert!(cmp["l1_norm"]["mean"].as_f64().unwrap().is_finite());
}
