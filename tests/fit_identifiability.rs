//! The degenerate (Cw, R) pair is detected and reported with its Cw·R curve; the (optical depth, R)
//! reparameterisation is well conditioned and recovers δ of eq. 25.
mod fit_common;
use chimes::atmosphere::config::optical_depth_eq25;
use chimes::fit::identifiability::analyse;
use chimes::fit::scenario::{Scenario, ScenarioOptions, synthesize};
use chimes::fit::{Method, SolverConfig, run_fit};
use chimes::noise::{NoiseModel, PerBand};
use fit_common::*;

#[test]
fn cw_r_degeneracy_detected_and_reparameterisation_is_well_conditioned() {
    let dir = tempfile::tempdir().unwrap();
    let noise = NoiseModel::Snr {
        snr: PerBand::All(200.0),
    };
    // (Cw, R): the paper's free pair.
    let free_cw = free("cloud.liquid_water_g_m3", 0.01, 0.25, 0.1)
        + &free("cloud.thickness_km", 0.001, 0.04, 0.01);
    let path = scenario(dir.path(), &free_cw, "", "", "method = \"nelder-mead\"");
    let truth = [
        ("cloud.liquid_water_g_m3".to_string(), 0.22),
        ("cloud.thickness_km".to_string(), 0.024),
    ];
    synthesize(&path, &truth, Some(&noise), 3).unwrap();
    let sc = Scenario::load(&path, &ScenarioOptions::default()).unwrap();
    let r = run_fit(
        &sc.problem,
        &SolverConfig::with_method(Method::NelderMead),
        false,
    )
    .unwrap();
    let id = analyse(&sc.problem, &r.parameters).unwrap();
    assert!(id.degenerate, "{id:?}");
    assert!(
        id.correlation[0][1] < -0.95,
        "correlation {}",
        id.correlation[0][1]
    );
    assert!(id.condition_number > 1e3, "cond {}", id.condition_number);
    assert!(
        id.warnings
            .iter()
            .any(|w| w.contains("Cw·R") && w.contains("cloud.optical_depth")),
        "{:?}",
        id.warnings
    );
    // The reported curve keeps the product and stays in the valley: along R × 0.5…2 the objective
    // changes far less than moving Cw alone by the same factor.
    let curve = id.equivalent_curve.as_ref().unwrap();
    let prod = r.parameters[0] * r.parameters[1];
    assert!((curve.product_g_m3_km - prod).abs() < 1e-12);
    let true_prod = 0.22 * 0.024;
    assert!(
        (prod - true_prod).abs() / true_prod < 0.02,
        "Cw·R {prod} vs {true_prod}"
    );
    let spread = curve
        .points
        .iter()
        .map(|p| p.objective)
        .fold(0.0f64, f64::max)
        - r.objective;
    let off_valley = sc
        .problem
        .objective(&[r.parameters[0] * 0.8, r.parameters[1]])
        .unwrap()
        - r.objective;
    assert!(curve.points.len() >= 5);
    assert!(
        spread < 0.1 * off_valley,
        "valley spread {spread} vs off-valley {off_valley}"
    );

    // (δ, R): the reparameterised problem on the same measured files.
    let dir2 = tempfile::tempdir().unwrap();
    for f in ["white.csv", "black.csv"] {
        std::fs::copy(dir.path().join(f), dir2.path().join(f)).unwrap();
    }
    let free_tau = free("cloud.optical_depth", 0.05, 2.0, 0.5)
        + &free("cloud.thickness_km", 0.001, 0.04, 0.01);
    let path2 = scenario(dir2.path(), &free_tau, "", "", "method = \"nelder-mead\"");
    let sc2 = Scenario::load(&path2, &ScenarioOptions::default()).unwrap();
    let r2 = run_fit(
        &sc2.problem,
        &SolverConfig::with_method(Method::NelderMead),
        false,
    )
    .unwrap();
    let id2 = analyse(&sc2.problem, &r2.parameters).unwrap();
    let tau_true = optical_depth_eq25(0.22, 0.024, 8.33);
    assert!(!id2.degenerate, "{id2:?}");
    assert!(id2.correlation[0][1].abs() < 0.9, "{:?}", id2.correlation);
    assert!(
        id2.condition_number < 100.0,
        "cond {}",
        id2.condition_number
    );
    let se = id2.std_error[0];
    assert!(
        (r2.parameters[0] - tau_true).abs() < 4.0 * se + 1e-4,
        "δ {} ± {se} vs {tau_true}",
        r2.parameters[0]
    );
}

#[test]
fn equivalent_curve_uses_the_scenarios_fixed_effective_radius() {
    // Eq. 25: δ = 3 Cw R / (2 ρ_w r). With r fixed at 12 µm in the scenario (not the paper's 8.33 µm),
    // the Cw·R curve's optical depth must use 12 µm — on the direct model and behind a LUT alike.
    for lut in [false, true] {
        let dir = tempfile::tempdir().unwrap();
        let free_cw = free("cloud.liquid_water_g_m3", 0.01, 0.25, 0.1)
            + &free("cloud.thickness_km", 0.001, 0.04, 0.01);
        let path = scenario(dir.path(), &free_cw, "", "", "method = \"nelder-mead\"");
        let mut text = std::fs::read_to_string(&path)
            .unwrap()
            .replace("effective_radius_um = 8.33", "effective_radius_um = 12.0");
        if lut {
            text += "lut = true\nlut_nodes = 7\n";
        }
        std::fs::write(&path, text).unwrap();
        let truth = [
            ("cloud.liquid_water_g_m3".to_string(), 0.2),
            ("cloud.thickness_km".to_string(), 0.02),
        ];
        synthesize(&path, &truth, None, 3).unwrap();
        let sc = Scenario::load(&path, &ScenarioOptions::default()).unwrap();
        let at = [0.2, 0.02];
        let id = analyse(&sc.problem, &at).unwrap();
        let curve = id.equivalent_curve.as_ref().unwrap();
        let want = optical_depth_eq25(0.2 * 0.02, 1.0, 12.0);
        assert!(
            (curve.optical_depth - want).abs() < 1e-12 * want,
            "lut {lut}: δ {} vs eq. 25 with r = 12 µm {want} (8.33 µm would give {})",
            curve.optical_depth,
            optical_depth_eq25(0.2 * 0.02, 1.0, 8.33)
        );
    }
}
