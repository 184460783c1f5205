//! The fit LUT's physics-led axes and measured node counts (paper eq. 25): with Cw and R free, a table
//! over (ln δ, R within the box) meets the midpoint tolerance with far fewer direct-model evaluations than
//! a plain Cw × R grid, and the finished table's error at random points, measured against the direct
//! model, is within the tolerance. Uses the embedded atmosphere on a coarse grid (5 nm, 4 streams) to
//! stay fast; the physics (δ dependence over decades, weak R dependence) is the same.
mod fit_common;
use chimes::fit::scenario::{Scenario, ScenarioOptions};
use fit_common::*;

fn lut_scenario(dir: &std::path::Path, axes: &str, tolerance: f64) -> Scenario {
    let f = free("cloud.liquid_water_g_m3", 0.01, 0.25, 0.1)
        + &free("cloud.thickness_km", 0.001, 0.040, 0.010);
    let path = scenario(dir, &f, "", "", "");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("step_nm = 2.0", "step_nm = 5.0")
        .replace(
            "[forward]\nmodel = \"standin\"",
            "[solver]\nstreams = 4\nscattering_step_nm = 100.0\n\n[forward]\nmodel = \"embedded\"",
        );
    assert!(text.contains("model = \"embedded\""));
    std::fs::write(&path, text).unwrap();
    chimes::fit::scenario::synthesize(
        &path,
        &[
            ("cloud.liquid_water_g_m3".into(), 0.22),
            ("cloud.thickness_km".into(), 0.024),
        ],
        None,
        1,
    )
    .unwrap();
    let text = std::fs::read_to_string(&path).unwrap()
        + &format!(
            "lut = true\nlut_axes = \"{axes}\"\nlut_tolerance = {tolerance}\nlut_test_points = 12\n"
        );
    std::fs::write(&path, text).unwrap();
    Scenario::load(&path, &ScenarioOptions::default()).unwrap()
}

#[test]
fn physical_axes_meet_the_tolerance_with_fewer_evaluations() {
    let tol = 1e-4;
    let d1 = tempfile::tempdir().unwrap();
    let phys = lut_scenario(d1.path(), "physical", tol).lut.unwrap();
    let d2 = tempfile::tempdir().unwrap();
    let lin = lut_scenario(d2.path(), "linear", tol).lut.unwrap();
    println!("physical {phys:?}\nlinear {lin:?}");
    assert!(phys.axes[0].contains("δ"), "{:?}", phys.axes);
    for info in [&phys, &lin] {
        // the predicted error met the criterion, and the finished table is within it at random points
        assert!(info.predicted_error.iter().all(|&e| e <= tol), "{info:?}");
        let e = info.error.as_ref().unwrap();
        assert!(e.max_relative <= tol, "{e:?}");
    }
    assert!(
        3 * phys.evaluations < 2 * lin.evaluations,
        "physical {} vs linear {} evaluations",
        phys.evaluations,
        lin.evaluations
    );
}

#[test]
fn a_tighter_tolerance_refines_and_a_loose_one_does_not() {
    let d1 = tempfile::tempdir().unwrap();
    let loose = lut_scenario(d1.path(), "physical", 1e-2).lut.unwrap();
    let d2 = tempfile::tempdir().unwrap();
    let tight = lut_scenario(d2.path(), "physical", 5e-5).lut.unwrap();
    assert!(tight.nodes[0] > loose.nodes[0], "{loose:?} vs {tight:?}");
    assert!(
        tight.predicted_error.iter().all(|&e| e <= 5e-5),
        "{tight:?}"
    );
    assert!(
        loose.predicted_error.iter().all(|&e| e <= 1e-2),
        "{loose:?}"
    );
    let e = tight.error.as_ref().unwrap();
    assert!(e.max_relative <= 5e-5, "{e:?}");
}
