//! `[forward] model = "lut"`: an atmosphere exported to chimes' own LUT format (`chimes::lut`, NPY + JSON)
//! and read back is the same source for the fit: the spectrum at a node is returned exactly, and the fit
//! on the reimported table finds the optimum of the fit on the direct model (within the table's
//! interpolation error). Run on the analytic stand-in (cheap).
mod fit_common;
use chimes::fit::scenario::{Scenario, ScenarioFile, ScenarioOptions};
use chimes::fit::standin::StandInAtmosphere;
use chimes::fit::{Method, SolverConfig, run_fit};
use chimes::lut::{Lut, LutProvenance, LutSource, format};
use chimes::sources::AtmosphereSource;
use fit_common::*;

#[test]
fn fit_on_an_exported_and_reimported_atmosphere_finds_the_same_optimum() {
    let dir = tempfile::tempdir().unwrap();
    let truth = [0.14, 0.12];
    let path = cw_aot_scenario(dir.path(), truth);
    // Export: the scenario's atmosphere tabulated over the free parameters, written and read back.
    let file: ScenarioFile = chimes::io::config::load_toml(&path).unwrap();
    let direct_source = StandInAtmosphere::from_config(&file.atmosphere_config()).unwrap();
    let axes = vec![
        axis("cloud.liquid_water_g_m3", 0.01, 0.25, 49),
        axis("aerosol.aot550", 0.0, 0.5, 26),
    ];
    let lut = Lut::build(
        axes,
        &direct_source,
        LutProvenance {
            backend: "standin".into(),
            ..LutProvenance::default()
        },
    )
    .unwrap();
    format::save(&lut, &dir.path().join("atm_lut")).unwrap();
    let back = LutSource::open(&dir.path().join("atm_lut")).unwrap();
    let node = [
        (
            "cloud.liquid_water_g_m3".to_string(),
            0.01 + 0.24 * 7.0 / 48.0,
        ),
        ("aerosol.aot550".to_string(), 0.2),
    ];
    let (a, b) = (
        direct_source.spectrum(&node).unwrap(),
        back.spectrum(&node).unwrap(),
    );
    assert_eq!(a.wavelength_nm, b.wavelength_nm);
    for (x, y) in a
        .path_radiance_w_m2_sr_um
        .iter()
        .zip(&b.path_radiance_w_m2_sr_um)
    {
        assert!((x - y).abs() <= 1e-12 * x.abs().max(1e-9), "{x} vs {y}");
    }
    for (x, y) in a.t_dif_down.iter().zip(&b.t_dif_down) {
        assert!((x - y).abs() <= 1e-12, "{x} vs {y}");
    }

    // The same scenario on the reimported table.
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "model = \"standin\"",
        "model = \"lut\"\ntable = \"atm_lut\"",
    );
    let lut_path = dir.path().join("fit_lut.toml");
    std::fs::write(&lut_path, text).unwrap();
    let cfg = SolverConfig {
        method: Method::NelderMead,
        ..SolverConfig::default()
    };
    let opts = ScenarioOptions::default();
    let on_direct = Scenario::load(&path, &opts).unwrap();
    let on_lut = Scenario::load(&lut_path, &opts).unwrap();
    assert!(on_lut.problem.model().describe().contains("atm_lut"));
    let rd = run_fit(&on_direct.problem, &cfg, false).unwrap();
    let rl = run_fit(&on_lut.problem, &cfg, false).unwrap();
    for k in 0..2 {
        let (d, l) = (rd.parameters[k], rl.parameters[k]);
        assert!(
            (d - truth[k]).abs() < 1e-4,
            "direct {d} vs truth {}",
            truth[k]
        );
        assert!((l - d).abs() < 5e-3 * d, "LUT optimum {l} vs direct {d}");
    }
    // A table without the free parameter is refused with the axis name.
    let text = std::fs::read_to_string(&lut_path)
        .unwrap()
        .replace("aerosol.aot550", "cloud.thickness_km");
    std::fs::write(&lut_path, text).unwrap();
    let e = Scenario::load(&lut_path, &opts).err().unwrap().to_string();
    assert!(e.contains("cloud.thickness_km"), "{e}");
}
