//! Panels measured as ENVI-cube ROIs: the ROI mean is the measurement, its standard deviation the σ,
//! no-data pixels are skipped, and the fit recovers the truth.
mod fit_common;
use chimes::fit::scenario::{Scenario, ScenarioOptions};
use chimes::fit::{Method, SolverConfig, run_fit};
use chimes::io::envi::{DataType, EnviHeader, Interleave, write_cube_bip};
use chimes::io::spectra_csv::SpectraTable;
use fit_common::*;

#[test]
fn envi_roi_panels_fit() {
    let dir = tempfile::tempdir().unwrap();
    let path = cw_aot_scenario(dir.path(), [0.14, 0.12]);
    let white = SpectraTable::read(dir.path().join("white.csv")).unwrap();
    let black = SpectraTable::read(dir.path().join("black.csv")).unwrap();
    let (lw, lb) = (
        white.column("radiance_w_m2_sr_um").unwrap(),
        black.column("radiance_w_m2_sr_um").unwrap(),
    );
    let nb = lw.len();
    // 4 × 8 cube: white panel in columns 0–3, black in 4–7; ±1 % pixel-to-pixel variation that averages
    // out exactly over each 4 × 4 ROI (two +, two − per row); pixel (0, 0) is a no-data pixel.
    let (rows, cols) = (4, 8);
    let ignore = -9999.0;
    let mut data = vec![0.0; rows * cols * nb];
    for r in 0..rows {
        for c in 0..cols {
            let base = if c < 4 { &lw } else { &lb };
            let s = if (c % 4) < 2 { 1.01 } else { 0.99 };
            for b in 0..nb {
                data[(r * cols + c) * nb + b] = if r == 0 && c == 0 {
                    ignore
                } else {
                    base[b] * s
                };
            }
        }
    }
    // Keep the ROI means exact with the no-data pixel: drop its mirror (0, 2) too by making it no-data.
    for b in 0..nb {
        data[2 * nb + b] = ignore;
    }
    let mut h = EnviHeader::new(cols, rows, nb, DataType::F64, Interleave::Bip);
    h.wavelength_nm = Some(white.wavelength_nm.clone());
    h.data_ignore_value = Some(ignore);
    write_cube_bip(dir.path().join("cube.hdr"), h, &data).unwrap();
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace(
            "measured = \"white.csv\"",
            "cube = \"cube.hdr\"\nroi = [0, 4, 0, 4]",
        )
        .replace(
            "measured = \"black.csv\"",
            "cube = \"cube.hdr\"\nroi = [0, 4, 4, 8]",
        );
    std::fs::write(&path, text).unwrap();
    let sc = Scenario::load(&path, &ScenarioOptions::default()).unwrap();
    let pw = &sc.problem.panels()[0];
    for b in [0, nb / 2, nb - 1] {
        assert!(
            (pw.radiance_w_m2_sr_um[b] - lw[b]).abs() < 1e-9 * lw[b],
            "mean {b}"
        );
        // 14 pixels, 7 at 1.01 L and 7 at 0.99 L: sample std = 0.01 L sqrt(14/13).
        let want = 0.01 * lw[b] * (14.0f64 / 13.0).sqrt();
        assert!(
            (pw.sigma_w_m2_sr_um[b] - want).abs() < 1e-9 * want,
            "σ {b}: {} vs {want}",
            pw.sigma_w_m2_sr_um[b]
        );
    }
    let r = run_fit(
        &sc.problem,
        &SolverConfig::with_method(Method::GaussNewton),
        false,
    )
    .unwrap();
    assert!(
        (r.parameters[0] - 0.14).abs() < 1e-4 && (r.parameters[1] - 0.12).abs() < 1e-4,
        "{:?}",
        r.parameters
    );
    // An ROI outside the cube is a clear error.
    let bad = std::fs::read_to_string(&path)
        .unwrap()
        .replace("roi = [0, 4, 4, 8]", "roi = [0, 4, 4, 9]");
    std::fs::write(&path, bad).unwrap();
    let e = Scenario::load(&path, &ScenarioOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("cube") && e.contains("outside"), "{e}");
}
