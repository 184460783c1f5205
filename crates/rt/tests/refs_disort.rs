//! Accuracy against every case of the DISORT reference files (cdisort 2.1.3 via nanodisort, and the
//! published answers of disotest.c), copied from `../shared/refs/disort/` into `tests/data/`.
use chimes_rt::json::ProblemJson;
use chimes_rt::{OutputMode, Solver};
use serde_json::Value;

const FILES: &[&str] = &[
    "disotest_01_isotropic.json",
    "disotest_02_rayleigh.json",
    "disotest_03_hg075.json",
    "disotest_04_hazeL.json",
    "disotest_05_cloudC1.json",
    "disotest_08_twolayer_isotropic.json",
    "ext_lambertian_ground.json",
    "ext_beam_plus_isotropic.json",
    "project_two_layer_aerosol.json",
    "project_thin_cloud.json",
];

fn arr(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Worst errors of one file: flux error relative to max(|ref|, 1e-2·incident), radiance relative error
/// (radiance floor 1e-4·incident/π), and the radiance error in the forward-peak region.
#[derive(Default, Debug)]
struct Worst {
    flux: f64,
    flux_case: String,
    rad: f64,
    rad_case: String,
    peak: f64,
}

/// cdisort's radiance of `ext_beam_plus_isotropic:bi_haze_l_tau1_ssa1:nstr32` at `umu = -umu0` is
/// ill-conditioned: its odd Fourier modes change by 2 % when umu moves by 1e-5 (nanodisort: 0.35396 at
/// umu = -0.5, 0.34612 at -0.50001, 0.35474 at -0.499999, phi = 180), while chimes-rt is smooth there
/// (0.342235 at all three; checked by `hard_cases::user_angle_equal_to_umu0_is_continuous`). Those
/// entries are skipped; everything else in the file is compared.
fn ill_conditioned_reference(id: &str, umu: f64, umu0: f64) -> bool {
    id == "ext_beam_plus_isotropic:bi_haze_l_tau1_ssa1:nstr32" && (umu + umu0).abs() < 1e-12
}

fn check_file(name: &str, solver: &mut Solver) -> Worst {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let d: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let mut w = Worst::default();
    for case in d["cases"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap().to_string();
        let pj: ProblemJson = serde_json::from_value(case["inputs"].clone()).unwrap();
        let mut p = pj.to_problem().unwrap();
        solver.set_intensity_correction(pj.intensity_correction().unwrap());
        p.mode = OutputMode::Full;
        let s = solver.solve(&p).unwrap_or_else(|e| panic!("{id}: {e}"));
        let o = &case["outputs"];
        let incident = p.umu0 * p.fbeam + std::f64::consts::PI * p.fisot;
        for (key, ours) in [
            ("rfldir", &s.rfldir),
            ("rfldn", &s.rfldn),
            ("flup", &s.flup),
            ("uavg", &s.uavg),
        ] {
            let r = arr(&o[key]);
            let scale = if key == "uavg" {
                incident / (4.0 * std::f64::consts::PI)
            } else {
                incident
            };
            for (a, b) in ours.iter().zip(&r) {
                // 1e-4 relative or 1e-6 of the incident flux
                let e = (a - b).abs() / (1e-4 * b.abs()).max(1e-6 * scale) * 1e-4;
                if e > w.flux {
                    w.flux = e;
                    w.flux_case = format!("{id} {key} ours={a:.7e} ref={b:.7e}");
                }
            }
        }
        let uu = o["uu"].as_array().unwrap();
        let forward_peaked =
            name.contains("hazeL") || name.contains("cloudC1") || id.contains("haze");
        for (iu, row) in uu.iter().enumerate() {
            for (lu, col) in row.as_array().unwrap().iter().enumerate() {
                for (j, v) in arr(col).iter().enumerate() {
                    let a = s.uu[iu][lu][j];
                    if ill_conditioned_reference(&id, p.umu[iu], p.umu0) {
                        continue;
                    }
                    let floor = 1e-4 * incident / std::f64::consts::PI;
                    let e = (a - v).abs() / v.abs().max(floor);
                    // forward peak: downward within 10 degrees of the beam direction
                    let umu = p.umu[iu];
                    let ct = -p.umu0 * umu
                        + ((1.0 - p.umu0 * p.umu0) * (1.0 - umu * umu))
                            .max(0.0)
                            .sqrt()
                            * (p.phi_deg[j] - p.phi0_deg).to_radians().cos();
                    let in_peak = forward_peaked && ct > 10f64.to_radians().cos();
                    if in_peak {
                        w.peak = w.peak.max(e);
                    } else if e > w.rad {
                        w.rad = e;
                        w.rad_case = format!("{id} iu={iu} lu={lu} j={j} ours={a:.6e} ref={v:.6e}");
                    }
                }
            }
        }
    }
    w
}

#[test]
fn every_reference_case() {
    let mut solver = Solver::new();
    let mut failures = Vec::new();
    println!(
        "{:<38} {:>10} {:>10} {:>10}",
        "file", "flux rel", "rad rel", "peak rel"
    );
    for f in FILES {
        let w = check_file(f, &mut solver);
        println!(
            "{f:<38} {:>10.2e} {:>10.2e} {:>10.2e}",
            w.flux, w.rad, w.peak
        );
        println!(
            "    worst flux: {}\n    worst rad:  {}",
            w.flux_case, w.rad_case
        );
        if w.flux > 1e-4 || w.rad > 5e-3 || w.peak > 1e-2 {
            failures.push(f.to_string());
        }
    }
    assert!(failures.is_empty(), "outside tolerance: {failures:?}");
}

/// The published answers stored in disotest.c (DISORT Fortran and the literature: Van de Hulst 1980,
/// Sweigart 1970, Garcia & Siewert 1985, Ozisik & Shouman 1980), 6 significant digits: independent of
/// cdisort. Fluxes and intensities within 2e-5 relative (Cloud C.1 intensities 2e-4, as cdisort itself).
#[test]
fn published_disotest_answers() {
    let mut solver = Solver::new();
    let mut worst: f64 = 0.0;
    let mut n = 0;
    for f in FILES.iter().filter(|f| f.starts_with("disotest")) {
        let path = format!("{}/tests/data/{f}", env!("CARGO_MANIFEST_DIR"));
        let d: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        for case in d["cases"].as_array().unwrap() {
            let Some(pr) = case.get("published_reference") else {
                continue;
            };
            let id = case["id"].as_str().unwrap();
            let pj: ProblemJson = serde_json::from_value(case["inputs"].clone()).unwrap();
            let mut p = pj.to_problem().unwrap();
            solver.set_intensity_correction(pj.intensity_correction().unwrap());
            p.mode = OutputMode::Full;
            let s = solver.solve(&p).unwrap();
            let idx: Vec<usize> = pr["utau_index_in_outputs"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_u64().unwrap() as usize)
                .collect();
            let incident = p.umu0 * p.fbeam + std::f64::consts::PI * p.fisot;
            let rel = |a: f64, b: f64, floor: f64| (a - b).abs() / b.abs().max(floor);
            for (key, ours) in [
                ("rfldir", &s.rfldir),
                ("rfldn", &s.rfldn),
                ("flup", &s.flup),
            ] {
                for (k, b) in arr(&pr[key]).iter().enumerate() {
                    let e = rel(ours[idx[k]], *b, 1e-5 * incident);
                    assert!(
                        e < 2e-5,
                        "{id} {key}[{k}]: {} vs published {b}",
                        ours[idx[k]]
                    );
                    worst = worst.max(e);
                    n += 1;
                }
            }
            let tol = if id.contains("cloudC1") { 2e-4 } else { 2e-5 };
            for (iu, row) in pr["uu"].as_array().unwrap().iter().enumerate() {
                for (k, col) in row.as_array().unwrap().iter().enumerate() {
                    for (j, b) in arr(col).iter().enumerate() {
                        let a = s.uu[iu][idx[k]][j];
                        let e = rel(a, *b, 1e-5 * incident / std::f64::consts::PI);
                        assert!(e < tol, "{id} uu[{iu}][{k}][{j}]: {a} vs published {b}");
                        worst = worst.max(e);
                        n += 1;
                    }
                }
            }
        }
    }
    println!("{n} published values, worst relative difference {worst:.2e}");
    assert!(n > 100);
}
