//! Which side of 6SV1.1's AOT → 0 jump is right? An independent reference: the aircraft-level Rayleigh path
//! reflectance of the Selene geometry (SZA 37.5°, nadir, sensor at 0.944 km, black ground at sea level) from
//! cdisort 2.1.3 (tests/data/disort_plane_rayleigh_selene.csv, tests/data/scripts/disort_plane_rayleigh.py,
//! with 6S's own Rayleigh optical depths), against
//! * 6S without aerosol (iaer = 0, "AOT 0" rows) and 6S with continental AOT550 = 0.001 minus its own aerosol
//!   reflectance (tests/data/sixs_plane_aot0_jump.csv), and
//! * chimes without aerosol and without absorbers (H2O, O3, CO2 set to 0; rows where chimes' remaining gas
//!   transmittance is below 0.999 are skipped).
//!
//! chimes uses its own Rayleigh optical depth (Bodhaine et al. 1999), 6S and DISORT 6S's; the test prints
//! the optical-depth difference beside the reflectance difference. Run with --nocapture for the table.
use chimes::atmosphere::AtmosphereModel;
use chimes::atmosphere::config::{AerosolModel, AtmosphereConfig};
use chimes::atmosphere::csv_table::Table;
use chimes::atmosphere::profiles::ProfileKind;

const DISORT: &str = include_str!("data/disort_plane_rayleigh_selene.csv");
const JUMP: &str = include_str!("data/sixs_plane_aot0_jump.csv");

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

#[test]
fn aircraft_rayleigh_path_reflectance_vs_disort() {
    let d = Table::parse("disort_plane_rayleigh_selene.csv", DISORT).unwrap();
    let j = Table::parse("sixs_plane_aot0_jump.csv", JUMP).unwrap();
    println!(
        "\naircraft path reflectance, no aerosol, vs cdisort (relative, median / max; 6S where rho >= 0.001, 400-~750 nm; chimes 400-1300 nm)"
    );
    println!(
        "{:<9} {:>17} {:>17} {:>17} {:>17}",
        "atm", "6S AOT 0", "6S AOT .001-aer", "chimes", "chimes tau_R"
    );
    let mut all_chimes = Vec::new();
    for (atm, kind) in [
        ("MLS", ProfileKind::MidlatitudeSummer),
        ("SAS", ProfileKind::SubarcticSummer),
        ("US62wv1", ProfileKind::UsStandard1976),
    ] {
        let wl = d.column("wavelength_nm", Some(atm)).unwrap();
        let rho_d = d.column("rho_path_disort", Some(atm)).unwrap();
        let rho_d16 = d.column("rho_path_disort_nstr16", Some(atm)).unwrap();
        let tau_d = d.column("tau_rayleigh_total", Some(atm)).unwrap();
        let r0 = j.column("rho_total_no_aerosol", Some(atm)).unwrap();
        let r1 = j.column("rho_total_aot0p001", Some(atm)).unwrap();
        let a1 = j.column("rho_aerosol_aot0p001", Some(atm)).unwrap();
        assert_eq!(wl, j.column("wavelength_nm", Some(atm)).unwrap());
        // DISORT converged in streams: 16 vs 32 within 0.2 %
        for (a, b) in rho_d.iter().zip(&rho_d16) {
            assert!(
                (a / b - 1.0).abs() < 2e-3,
                "DISORT stream convergence {a} {b}"
            );
        }
        let mut cfg = AtmosphereConfig::selene();
        cfg.cloud = None;
        cfg.geometry.ground_altitude_km = 0.0;
        cfg.geometry.day_of_year = Some(224);
        cfg.atmosphere.profile = kind;
        cfg.atmosphere.water_vapour_g_cm2 = Some(0.0);
        cfg.atmosphere.ozone_cm_atm = Some(0.0);
        cfg.atmosphere.co2_ppm = 0.0;
        cfg.aerosol.model = AerosolModel::None;
        cfg.aerosol.aot550 = 0.0;
        cfg.spectral.start_nm = wl[0];
        cfg.spectral.end_nm = wl[wl.len() - 1];
        cfg.spectral.step_nm = 10.0;
        let spec = AtmosphereModel::new(&cfg).unwrap().compute(&cfg).unwrap();
        assert_eq!(spec.len(), wl.len());
        let (mut e0, mut e1, mut ec, mut et) = (vec![], vec![], vec![], vec![]);
        for i in 0..wl.len() {
            // 6S prints 5 decimals: compare where that rounding is below 0.5 %
            if r0[i] >= 0.001 {
                e0.push(r0[i] / rho_d[i] - 1.0);
                e1.push((r1[i] - a1[i]) / rho_d[i] - 1.0);
            }
            if spec.t_gas_down[i] > 0.999 && spec.t_gas_up[i] > 0.999 {
                ec.push(spec.rho_u0[i] / rho_d[i] - 1.0);
                et.push(spec.tau_rayleigh[i] / tau_d[i] - 1.0);
            }
        }
        let row = |v: &mut Vec<f64>| format!("{:+.4} / {:.4}", median(&mut v.clone()), max_abs(v));
        println!(
            "{:<9} {:>17} {:>17} {:>17} {:>17}",
            atm,
            row(&mut e0),
            row(&mut e1),
            row(&mut ec),
            row(&mut et)
        );
        // 6S without aerosol agrees with DISORT (scalar vs 6S's vector RT and 6S's 5-decimal print)
        assert!(
            median(&mut e0).abs() < 0.02 && max_abs(&e0) < 0.035,
            "6S AOT 0: {e0:?}"
        );
        // 6S with AOT 0.001 is 5-9 % above both: the jump is 6S's aerosol (aircraft) branch
        assert!(median(&mut e1) > 0.04, "6S AOT 0.001: {e1:?}");
        assert!(ec.len() > 60, "too few gas-free rows: {}", ec.len());
        all_chimes.extend(ec);
    }
    // chimes (own Rayleigh optical depth, own solver) within 3 % of DISORT on every gas-free row
    let m = max_abs(&all_chimes);
    println!("chimes vs DISORT, all gas-free rows: max |e| {m:.4}");
    assert!(m < 0.03, "chimes vs DISORT max {m}");
}
