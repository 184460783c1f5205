//! `chimes mcmc` and `chimes sweep` end to end on the Selene scenario (fits/selene, LUT over the embedded
//! atmosphere model) with `[mcmc]`/`[prior]`/`[sweep]` sections added: outputs exist and parse, a too-short
//! chain is reported with how long to run, and a run continued with `--resume` writes the same chain as
//! one uninterrupted run.
use std::path::{Path, PathBuf};
mod cli_common;
use cli_common::{chimes, chimes_ok};

const EXTRA: &str = r#"
[mcmc]
walkers = 8
steps = 150
seed = 3
checkpoint_every = 50

[prior."cloud.thickness_km"]
kind = "log-uniform"

[sweep]
points = 7
grid_points = 6
"#;

/// A copy of fits/selene with the extra sections, in `dir`.
fn scenario(dir: &Path) -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("fits/selene");
    for f in ["measured_white.csv", "measured_black.csv"] {
        std::fs::copy(src.join(f), dir.join(f)).unwrap();
    }
    // These tests check the machinery, not the accuracy: a coarse LUT over the embedded model (5 × 5
    // nodes instead of 17 × 17), built once per test and shared by its runs through one cache.
    let text = std::fs::read_to_string(src.join("fit.toml"))
        .unwrap()
        .replace(
            "lut_tolerance = 2e-4",
            "lut_nodes = 5\nlut_test_points = 4\ncache_dir = \"cache\"",
        )
        + EXTRA;
    let p = dir.join("scenario.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn mcmc_outputs_and_resume() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path());
    let sc = sc.to_str().unwrap();
    let full = dir.path().join("full");
    let out = chimes_ok(&[
        "mcmc",
        sc,
        "--out",
        full.to_str().unwrap(),
        "--no-fit",
        "--quiet",
        "--steps",
        "150",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("Run at least"), "{stderr}");
    // --quiet: warnings on stderr only, no summary table
    assert!(
        out.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    for f in [
        "chain.npy",
        "log_prob.npy",
        "chain.csv",
        "summary.json",
        "corner.png",
        "trace.png",
        "checkpoint.bin",
    ] {
        assert!(full.join(f).exists(), "{f}");
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(full.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["n_walkers"], 8);
    assert_eq!(summary["n_steps"], 150);
    assert_eq!(summary["prior"]["priors"][1]["kind"], "log-uniform");
    assert!(summary["parameters"][0]["tau"].is_null());

    let part = dir.path().join("part");
    let p = part.to_str().unwrap();
    chimes_ok(&[
        "mcmc", sc, "--out", p, "--no-fit", "--quiet", "--steps", "100",
    ]);
    chimes_ok(&[
        "mcmc", sc, "--out", p, "--no-fit", "--quiet", "--steps", "150", "--resume",
    ]);
    assert_eq!(
        std::fs::read(full.join("chain.npy")).unwrap(),
        std::fs::read(part.join("chain.npy")).unwrap()
    );
    // a different seed is not resumed silently
    let err = chimes(&[
        "mcmc", sc, "--out", p, "--no-fit", "--quiet", "--resume", "--seed", "4",
    ]);
    assert!(!err.status.success());
    assert!(String::from_utf8_lossy(&err.stderr).contains("different"));
}

#[test]
fn sweep_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path());
    let out = dir.path().join("sweep");
    let o = chimes_ok(&[
        "sweep",
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-fit",
        "--quiet",
    ]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("one-at-a-time"));
    let grid = "grid_cloud_liquid_water_g_m3__cloud_thickness_km";
    for f in [
        "sweep_cloud_liquid_water_g_m3.csv",
        "sweep_cloud_thickness_km.png",
        &format!("{grid}.csv"),
        &format!("{grid}.png"),
        "sensitivity.csv",
        "elasticity_white.png",
        "elasticity_black.png",
        "oat.csv",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let csv = std::fs::read_to_string(out.join(format!("{grid}.csv"))).unwrap();
    assert_eq!(csv.lines().count(), 1 + 36);
}

#[test]
fn fit_accepts_the_same_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path());
    let out = dir.path().join("fit");
    chimes_ok(&[
        "fit",
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(out.join("fit.json").exists());
}
