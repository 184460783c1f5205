//! `chimes correct`'s inversion against an independent forward model: 6SV1.1 apparent radiances of the
//! white (ρ = 0.99) and black (ρ = 0.02) homogeneous Lambertian ground (tests/data/sixs_main_tables.csv,
//! MLS, continental aerosol AOT550 0.2, Selene geometry, sensor at 0.944 km), corrected with the embedded
//! atmosphere for the same case, must give back the 6S ground reflectance in window bands. Each band is the
//! interval a 6S value at its wavelength stands for (the 10 cm⁻¹ band of 6S's 2.5-nm grid point,
//! `sixs_band_interval_nm`), a boxcar over the atmosphere evaluated on that interval (like with like); 6S's own
//! solar spectrum replaces TSIS in the
//! atmosphere (as in `atmosphere_vs_6s`), so the test measures the correction and the atmosphere model,
//! not the two codes' solar tables.
use chimes::atmosphere::AtmosphereModel;
use chimes::atmosphere::config::{AerosolModel, AtmosphereConfig};
use chimes::atmosphere::csv_table::Table;
use chimes::atmosphere::gas::sixs_band_interval_nm;
use chimes::atmosphere::profiles::ProfileKind;
use chimes::band_atmosphere::BandAtmosphere;
use chimes::bands::{BandResponse, BandSet};
use chimes::correct::{BackgroundModel, CorrectionOptions, CorrectionSummary, correct_band};

const SIXS: &str = include_str!("data/sixs_main_tables.csv");
/// Window wavelengths (nm) away from gas absorption, on 6S's 10 nm grid.
const WINDOWS: [f64; 12] = [
    450.0, 500.0, 550.0, 600.0, 650.0, 700.0, 780.0, 870.0, 1040.0, 1240.0, 1650.0, 2200.0,
];

fn config() -> AtmosphereConfig {
    let mut c = AtmosphereConfig::selene();
    c.cloud = None;
    c.geometry.ground_altitude_km = 0.0;
    c.geometry.day_of_year = Some(224);
    c.atmosphere.profile = ProfileKind::MidlatitudeSummer;
    c.atmosphere.water_vapour_g_cm2 = Some(2.93);
    c.atmosphere.ozone_cm_atm = Some(0.319);
    c.atmosphere.co2_ppm = 330.0;
    c.aerosol.model = AerosolModel::Continental;
    c.aerosol.aot550 = 0.2;
    c.aerosol.scale_height_km = 2.0;
    c.spectral.start_nm = 430.0;
    c.spectral.end_nm = 2220.0;
    c.spectral.step_nm = 1.0;
    c
}

#[test]
fn sixs_panel_radiances_are_corrected_to_the_6s_ground_reflectance() {
    let t = Table::parse("sixs_main_tables.csv", SIXS).unwrap();
    let col = |n: &str| t.col(n).unwrap();
    let (cid, cwl, ce0) = (col("case_id"), col("wavelength_nm"), col("E0_toa_W_m2_um"));
    let (cw, cb) = (
        col("L_app_rho0p99_W_m2_sr_um"),
        col("L_app_rho0p02_W_m2_sr_um"),
    );
    let case_rows: Vec<&Vec<f64>> = SIXS
        .lines()
        .skip(1)
        .zip(&t.rows)
        .filter(|(l, _)| l.split(',').nth(cid) == Some("MLS_aot0.2"))
        .map(|(_, r)| r)
        .collect();
    assert_eq!(case_rows.len(), 211);
    let at = |w: f64| {
        *case_rows
            .iter()
            .find(|r| (r[cwl] - w).abs() < 1e-6)
            .unwrap()
    };
    let cfg = config();
    // the atmosphere at both ends of each window's 6S interval, each value the mean over that interval
    let iv: Vec<(f64, f64)> = WINDOWS.iter().map(|&w| sixs_band_interval_nm(w)).collect();
    let ends: Vec<f64> = iv.iter().flat_map(|&(a, b)| [a, b]).collect();
    let ends_iv: Vec<(f64, f64)> = iv.iter().flat_map(|&x| [x, x]).collect();
    let mut spec = AtmosphereModel::on_intervals(&cfg, &ends, &ends_iv)
        .unwrap()
        .compute(&cfg)
        .unwrap();
    // 6S's solar spectrum (10 nm grid) interpolated onto ours: every energy term scales with E0.
    let e0_6s = |w: f64| {
        let k = case_rows
            .partition_point(|r| r[cwl] <= w)
            .clamp(1, case_rows.len() - 1);
        let (a, b) = (case_rows[k - 1], case_rows[k]);
        let f = (w - a[cwl]) / (b[cwl] - a[cwl]);
        a[ce0] + f * (b[ce0] - a[ce0])
    };
    for i in 0..spec.len() {
        let k = e0_6s(spec.wavelength_nm[i]) / spec.e_toa_w_m2_um[i];
        spec.e_toa_w_m2_um[i] *= k;
        spec.path_radiance_w_m2_sr_um[i] *= k;
        spec.e_dir_ground_w_m2_um[i] *= k;
        spec.e_dif_ground_w_m2_um[i] *= k;
    }
    // boxcar bands over the intervals
    let bands = BandSet::new(
        "6S intervals",
        iv.iter()
            .map(|&(a, b)| {
                BandResponse::tabulated(vec![a, 0.5 * (a + b), b], vec![1.0; 3]).unwrap()
            })
            .collect(),
    )
    .unwrap();
    let m = bands.matrix(&spec.wavelength_nm).unwrap();
    let atm = BandAtmosphere::from_spectrum(&spec, &m, &bands.centres_nm()).unwrap();
    let opts = CorrectionOptions {
        background: BackgroundModel::None,
        ..Default::default()
    };
    let (mut worst_w, mut worst_b) = (0.0f64, 0.0f64);
    for (b, &w) in WINDOWS.iter().enumerate() {
        let r = at(w);
        let mut s = CorrectionSummary::default();
        let rho = correct_band(
            b,
            &[r[cw], r[cb]],
            1,
            2,
            &atm,
            None,
            &[false; 2],
            &opts,
            &mut s,
        )
        .unwrap();
        println!(
            "{w} nm: white {:.4} (6S 0.99), black {:.4} (6S 0.02)",
            rho[0], rho[1]
        );
        worst_w = worst_w.max((rho[0] / 0.99 - 1.0).abs());
        worst_b = worst_b.max((rho[1] - 0.02).abs());
    }
    println!(
        "worst: white {:.2} % relative, black {:.4} absolute",
        100.0 * worst_w,
        worst_b
    );
    assert!(
        worst_w < 0.015,
        "white panel off by {:.2} %",
        100.0 * worst_w
    );
    assert!(worst_b < 0.0015, "black panel off by {worst_b} absolute");
}
