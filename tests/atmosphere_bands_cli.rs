//! `chimes atmosphere` with `[spectral] bands` (eq. 26): the band output equals the fine-grid output convolved
//! with the band responses by an independent Gaussian quadrature in this test, and a band table CSV given by a
//! path relative to the configuration is found. Also the table reader (`read_atmosphere_table`) reads back what
//! the CLI wrote.
mod cli_common;
use chimes::atmosphere::quantities::read_atmosphere_table;
use cli_common::chimes_ok;
use std::collections::HashMap;

const BASE: &str = r#"[geometry]
solar_zenith_deg = 37.5
solar_azimuth_deg = 199.88
sensor_altitude_km = 0.944

[aerosol]
model = "continental"
aot550 = 0.2

[solver]
streams = 8
scattering_step_nm = 50
"#;

fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn band_output_is_the_convolved_fine_output() {
    let dir = std::env::temp_dir().join(format!("chimes_atm_bands_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fine_cfg = dir.join("fine.toml");
    std::fs::write(
        &fine_cfg,
        format!("{BASE}\n[spectral]\nstart_nm = 500\nend_nm = 900\nstep_nm = 1\n"),
    )
    .unwrap();
    std::fs::write(
        dir.join("bands.csv"),
        "centre_nm,fwhm_nm\n550,10\n760,12\n860,20\n",
    )
    .unwrap();
    let band_cfg = dir.join("bands.toml");
    std::fs::write(
        &band_cfg,
        format!(
            "{BASE}\n[spectral]\nstart_nm = 500\nend_nm = 900\nstep_nm = 1\nbands = {{ table = \"bands.csv\" }}\n"
        ),
    )
    .unwrap();
    let (fine_out, band_out) = (dir.join("fine.csv"), dir.join("bands_out.csv"));
    for (c, o) in [(&fine_cfg, &fine_out), (&band_cfg, &band_out)] {
        chimes_ok(&[
            "atmosphere",
            c.to_str().unwrap(),
            "--out",
            o.to_str().unwrap(),
            "--lambertian",
            "0.5",
        ]);
    }
    let (h, fine) = read_csv(&fine_out);
    let (hb, band) = read_csv(&band_out);
    assert_eq!(h, hb);
    assert_eq!(band.len(), 3);
    let col: HashMap<&str, usize> = h.iter().enumerate().map(|(i, n)| (n.as_str(), i)).collect();
    for (b, (centre, fwhm)) in [(550.0, 10.0), (760.0, 12.0), (860.0, 20.0)]
        .iter()
        .enumerate()
    {
        let sigma = fwhm / (8.0f64 * 2.0f64.ln()).sqrt();
        let w: Vec<f64> = fine
            .iter()
            .map(|r| (-0.5 * ((r[0] - centre) / sigma).powi(2)).exp())
            .collect();
        let ws: f64 = w.iter().sum();
        assert!((band[b][0] - centre).abs() < 1e-9);
        for name in [
            "path_radiance_w_m2_sr_um",
            "t_gas_down",
            "radiance_rho_0.5_w_m2_sr_um",
        ] {
            let c = col[name];
            let expect: f64 = fine.iter().zip(&w).map(|(r, w)| r[c] * w).sum::<f64>() / ws;
            let got = band[b][c];
            assert!(
                (got / expect - 1.0).abs() < 2e-3,
                "{name} band {centre}: {got} vs {expect}"
            );
        }
    }
    // the O2 A band (760 nm) lowers the band gas transmittance well below the 550 nm band's
    assert!(band[1][col["t_gas_down"]] < band[0][col["t_gas_down"]] - 0.05);
    let back = read_atmosphere_table(&fine_out, 37.5f64.to_radians().cos(), 1.0).unwrap();
    assert_eq!(back.len(), fine.len());
    assert!(
        (back.path_radiance_w_m2_sr_um[50] / fine[50][col["path_radiance_w_m2_sr_um"]] - 1.0).abs()
            < 1e-8
    );
    std::fs::remove_dir_all(&dir).ok();
}
