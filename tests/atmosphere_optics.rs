//! Optical-property modules against independent references: cloud droplet Mie against miepython's table,
//! 6S aerosol model Mie against 6S's own spectral extinction and ssa, Rayleigh against Bodhaine et al. (1999),
//! the gas band model against 6S's vertical transmittances, and what a 6S gas value stands for (its band support).
use chimes::atmosphere::aerosol::mie_mixture;
use chimes::atmosphere::cloud::droplet_optics;
use chimes::atmosphere::config::AerosolModel;
use chimes::atmosphere::csv_table::Table;
use chimes::atmosphere::gas::{GasBins, GasColumns, sixs_band_interval_nm};
use chimes::atmosphere::profiles::{ProfileKind, profile};
use chimes::atmosphere::rayleigh;
use chimes::atmosphere::{AtmosphereConfig, AtmosphereModel};

/// What a monochromatic 6S value stands for (`sixs_band_interval_nm`), checked on 6S's own output: 6S's white-panel
/// runs every 0.5 nm in 66 in-band windows (tests/data/sixs_inband_10nm_mls_aot0p2.csv). Runs that snap to one
/// 2.5-nm grid point give identical E0, radiance and gas transmittance (the whole run is at the grid point),
/// runs on one 10 cm⁻¹ interval identical gas transmittance, and the gas transmittance changes between
/// consecutive samples only where the interval does. Plus ABSTRA's indexing at 1710 nm (5840–5850 cm⁻¹).
#[test]
fn sixs_values_stand_for_the_10_cm1_interval_of_the_2p5_nm_grid_point() {
    let t = Table::parse(
        "inband",
        include_str!("data/sixs_inband_10nm_mls_aot0p2.csv"),
    )
    .unwrap();
    let (cw, ce, cl, ct) = (
        t.col("wavelength_nm").unwrap(),
        t.col("e0_w_m2_um").unwrap(),
        t.col("l_app_rho0p99_w_m2_sr_um").unwrap(),
        t.col("tg_two_way").unwrap(),
    );
    let grid = |l: f64| 2.5 * (l / 2.5 + 0.5).floor();
    let mut rows: Vec<&Vec<f64>> = t.rows.iter().collect();
    rows.sort_by(|a, b| a[cw].total_cmp(&b[cw]));
    rows.dedup_by(|a, b| a[cw] == b[cw]);
    let (mut same_grid, mut same_interval, mut changes) = (0, 0, 0);
    for p in rows.windows(2) {
        let (a, b) = (p[0], p[1]);
        if b[cw] - a[cw] > 0.5 + 1e-9 {
            continue;
        }
        if grid(a[cw]) == grid(b[cw]) {
            same_grid += 1;
            assert_eq!(a[ce], b[ce], "E0 at {} / {} nm", a[cw], b[cw]);
            assert_eq!(a[ct], b[ct], "Tg at {} / {} nm", a[cw], b[cw]);
            if a[cl].is_finite() && b[cl].is_finite() {
                assert_eq!(a[cl], b[cl], "L at {} / {} nm", a[cw], b[cw]);
            }
        }
        if sixs_band_interval_nm(a[cw]) == sixs_band_interval_nm(b[cw]) {
            same_interval += 1;
            assert_eq!(
                a[ct], b[ct],
                "Tg on one interval at {} / {} nm",
                a[cw], b[cw]
            );
        } else if a[ct] != b[ct] {
            changes += 1;
        }
    }
    println!(
        "6S 0.5-nm pairs: {same_grid} on one grid point, {same_interval} on one interval, {changes} changes of Tg"
    );
    assert!(same_grid > 1000 && same_interval > same_grid && changes > 100);
    let (lo, hi) = sixs_band_interval_nm(1710.0);
    assert!((lo - 1e7 / 5850.0).abs() < 1e-9 && (hi - 1e7 / 5840.0).abs() < 1e-9);
    // 1999 nm runs at the grid point 2000 nm = 5000 cm⁻¹, the lower edge of [5000, 5010)
    assert_eq!(sixs_band_interval_nm(1999.0), (1e7 / 5010.0, 1e7 / 5000.0));
}

/// miepython 3.3.0 on the same Hale & Querry index, gamma r_eff 10 µm, v_eff 0.1: spectral shape of Cext, ssa, g.
/// A model built on given intervals keeps them when it is asked for a configuration of another structure (here
/// other solver settings, which rebuild the tables): the spectrum stays on the model's wavelengths.
#[test]
fn model_on_intervals_keeps_its_wavelengths_when_rebuilt() {
    let cfg = AtmosphereConfig::selene();
    let wl = [550.0, 1710.0];
    let iv: Vec<(f64, f64)> = wl.iter().map(|&l| sixs_band_interval_nm(l)).collect();
    let model = AtmosphereModel::on_intervals(&cfg, &wl, &iv).unwrap();
    let mut other = cfg.clone();
    other.solver.streams = 16;
    let rebuilt = model.compute(&other).unwrap();
    assert_eq!(rebuilt.wavelength_nm, wl);
    let direct = AtmosphereModel::on_intervals(&other, &wl, &iv)
        .unwrap()
        .compute(&other)
        .unwrap();
    assert_eq!(rebuilt, direct);
}

#[test]
fn cloud_droplets_match_miepython_table() {
    let t = Table::parse(
        "mie",
        include_str!("../luts/data/mie_water_cloud_reff10_gamma.csv"),
    )
    .unwrap();
    let (mut e_max, mut s_max, mut g_max) = (0.0f64, 0.0f64, 0.0f64);
    let o550 = droplet_optics(10.0, 0.1, 560.0);
    let r550 = t.rows.iter().find(|r| r[0] == 560.0).unwrap();
    for r in t.rows.iter().step_by(3) {
        let o = droplet_optics(10.0, 0.1, r[0]);
        e_max = e_max.max(((o.cext_um2 / o550.cext_um2) / (r[1] / r550[1]) - 1.0).abs());
        s_max = s_max.max((o.ssa - r[2]).abs());
        g_max = g_max.max((o.g - r[3]).abs());
    }
    println!(
        "cloud Mie vs miepython: spectral Cext shape rel {e_max:.2e}, ssa abs {s_max:.2e}, g abs {g_max:.2e}"
    );
    assert!(e_max < 0.015 && s_max < 0.012 && g_max < 0.02);
    // Hansen's gamma (shape (1-3v)/v = 7, scale a·v = 1 µm) has ⟨πr²⟩ = π·72 µm², so Cext ≈ 2.05·226 = 464 µm²
    // at 560 nm; the table's 583 µm² corresponds to a different gamma parameterisation (⟨r²⟩ = 90 µm²), so only
    // the spectral shape of Cext is compared with it.
    assert!(
        (o550.cext_um2 / (std::f64::consts::PI * 72.0) - 2.05).abs() < 0.05,
        "{}",
        o550.cext_um2
    );
}

/// Our Mie on the 6S basic components reproduces 6S's continental τ(λ)/τ(550) and ssa (6S computes them
/// itself with Mie and spectrally varying indices; ours are constant at their 550 nm values, so only the
/// visible/NIR is asserted: beyond 1 µm the constant indices miss the water-soluble/dust absorption rise and
/// the relative extinction is up to 20 % low. The model uses 6S's own τ(λ)/τ(550) and ssa; only g comes from
/// this Mie).
#[test]
fn continental_mie_close_to_6s() {
    let t = Table::parse(
        "aer",
        include_str!("../luts/data/aerosol_6sv11_models_rel550.csv"),
    )
    .unwrap();
    let wl = t.column("wavelength_nm", Some("continental")).unwrap();
    let rel = t
        .column("aerosol_optical_depth_rel550", Some("continental"))
        .unwrap();
    let ssa = t.column("aerosol_ssa", Some("continental")).unwrap();
    let m550 = mie_mixture(AerosolModel::Continental, 550.0).unwrap();
    println!(
        "continental Mie at 550 nm: ssa {:.4} g {:.4}",
        m550.ssa(),
        m550.g
    );
    let mut worst = (0.0f64, 0.0f64);
    for (i, &l) in wl.iter().enumerate() {
        if ![400.0, 550.0, 800.0, 1200.0, 1600.0, 2200.0].contains(&l) {
            continue;
        }
        let m = mie_mixture(AerosolModel::Continental, l).unwrap();
        let r = m.cext_um2 / m550.cext_um2;
        println!(
            "{l:6} nm  rel ext ours {r:.4} 6S {:.4}  ssa ours {:.4} 6S {:.4}  g {:.4}",
            rel[i],
            m.ssa(),
            ssa[i],
            m.g
        );
        if l <= 1000.0 {
            worst.0 = worst.0.max((r / rel[i] - 1.0).abs());
            worst.1 = worst.1.max((m.ssa() - ssa[i]).abs());
        }
    }
    assert!(worst.0 < 0.05, "relative extinction off by {:.3}", worst.0);
    assert!(worst.1 < 0.03, "ssa off by {:.3}", worst.1);
    assert!(
        (m550.g - 0.64).abs() < 0.06,
        "continental g at 550 nm {:.3}",
        m550.g
    );
}

/// Bodhaine et al. (1999): the full calculation (eqs. 2–23) against their own published fit eq. 30
/// (sea level, 45°, 360 ppm; quoted accurate to 0.01 % at 0.25–1 µm) and their table value of the King factor
/// and depolarisation at 550 nm (F = 1.0483, ρn = 0.0279).
#[test]
fn rayleigh_matches_bodhaine() {
    for l in [0.30, 0.40, 0.55, 0.70, 1.0] {
        let ours = rayleigh::optical_depth(l * 1e3, 1013.25, 360.0);
        let eq30 = rayleigh::bodhaine_eq30(l);
        println!("{l} um: tau ours {ours:.6} eq30 {eq30:.6}");
        assert!((ours / eq30 - 1.0).abs() < 5e-4, "{l}: {ours} {eq30}");
    }
    assert!((rayleigh::king_factor(0.55, 360e-6) - 1.04882).abs() < 2e-5);
    assert!((rayleigh::depolarisation_ratio(0.55, 360e-6) - 0.02832).abs() < 2e-5);
    // pressure scaling
    let r = rayleigh::optical_depth(550.0, 500.0, 400.0)
        / rayleigh::optical_depth(550.0, 1000.0, 400.0);
    assert!((r - 0.5).abs() < 1e-12);
}

/// The gas band model reproduces 6S's vertical one-way transmittance of the whole column (sea level) for the
/// six 6S atmospheres (its calibration target, so this checks the fit and its use), averaged over 10 nm.
#[test]
fn gas_band_model_vs_6s_vertical() {
    let t = Table::parse(
        "6s",
        include_str!("../luts/data/gas_transmittance_6sv11_vertical.csv"),
    )
    .unwrap();
    let us = profile(ProfileKind::UsStandard1976);
    let cases = [
        ("midlat_summer", ProfileKind::MidlatitudeSummer, 2.93, 0.319),
        (
            "subarctic_winter",
            ProfileKind::SubarcticWinter,
            0.419,
            0.480,
        ),
        ("tropical", ProfileKind::Tropical, 4.117, 0.247),
        ("us62", ProfileKind::UsStandard1976, 1.424, 0.344),
    ];
    let mut worst = 0.0f64;
    for (name, kind, w, o) in cases {
        let p = profile(kind);
        let cols = GasColumns::new(
            p,
            us,
            w / p.water_vapour_g_cm2(0.0),
            o / p.ozone_cm_atm(0.0),
            330.0,
        );
        let path = cols.segment(0.0, p.top_km());
        let wl6 = t.column("wavelength_nm", Some(name)).unwrap();
        let t6 = t.column("t_global_gas", Some(name)).unwrap();
        // our bins = the 10 cm⁻¹ intervals 6S's values stand for; both averaged over 4 grid points (10 nm)
        let iv: Vec<(f64, f64)> = wl6.iter().map(|&l| sixs_band_interval_nm(l)).collect();
        let ours = GasBins::from_intervals(&iv).transmittance(&path);
        let mut sum = 0.0;
        let mut n = 0;
        for (c6, co) in t6.chunks(4).zip(ours.chunks(4)) {
            let d = (c6.iter().sum::<f64>() - co.iter().sum::<f64>()).abs() / c6.len() as f64;
            worst = worst.max(d);
            sum += d;
            n += 1;
        }
        let centers = vec![0.0; n];
        println!(
            "{name}: 10-nm mean |T_ours - T_6S| = {:.4}",
            sum / centers.len() as f64
        );
        assert!(sum / (centers.len() as f64) < 0.0025, "{name}");
    }
    println!("worst 10-nm |dT| = {worst:.4}");
    // 10-nm mean |dT| 0.0016-0.0017; worst 0.016 (deep H2O bands, curve of growth not fully Malkmus-shaped;
    // 2290 nm, where CH4 and H2O overlap and 6S multiplies band means while we correlate the gases sample by
    // sample). These vertical paths are part of the training set of luts/scripts/fit_gas_malkmus_intervals.py
    // (the held-out test is tests/atmosphere_vs_6s.rs).
    assert!(worst < 0.02, "{worst}");
}

/// The aerosol phase function used by the solver (Legendre series of the 6S model, 1000 moments) against
/// 6SV1.1's own printed aerosol phase function (luts/aerosol_6s_phase.csv) at side and back angles, where the
/// path radiance of a downward-looking sensor is made, and its normalisation (χ0 = 1, 0 < g < 1).
#[test]
fn aerosol_phase_series_reproduces_6s_phase_function() {
    use chimes::atmosphere::aerosol::AerosolOptics;
    use chimes::atmosphere::config::AerosolSection;
    let t = Table::parse("phase", include_str!("../luts/aerosol_6s_phase.csv")).unwrap();
    let (cw, ca, cp) = (
        t.col("wavelength_nm").unwrap(),
        t.col("scattering_angle_deg").unwrap(),
        t.col("phase_function_i").unwrap(),
    );
    let (mut worst, mut at) = (0.0f64, String::new());
    for (name, model) in [
        ("continental", AerosolModel::Continental),
        ("maritime", AerosolModel::Maritime),
        ("urban", AerosolModel::Urban),
    ] {
        let section = AerosolSection {
            model,
            aot550: 0.2,
            ..Default::default()
        };
        let optics = AerosolOptics::new(&section);
        for l in [400.0, 550.0, 1000.0, 2200.0] {
            let chi = optics.moments(l, 1000).unwrap();
            assert!(
                (chi[0] - 1.0).abs() < 1e-9 && chi[1] > 0.3 && chi[1] < 0.95,
                "{name} {l}: chi0 {} g {}",
                chi[0],
                chi[1]
            );
            for (r, k) in t.rows.iter().zip(&t.keys) {
                if k != name || r[cw] != l || r[ca] < 20.0 {
                    continue;
                }
                let mu = r[ca].to_radians().cos();
                let (mut p0, mut p1) = (1.0, mu);
                let mut p = chi[0] + 3.0 * chi[1] * mu;
                for (k, c) in chi.iter().enumerate().skip(2) {
                    let p2 = ((2 * k - 1) as f64 * mu * p1 - (k - 1) as f64 * p0) / k as f64;
                    p += (2 * k + 1) as f64 * c * p2;
                    (p0, p1) = (p1, p2);
                }
                let e = (p / r[cp] - 1.0).abs();
                if e > worst {
                    worst = e;
                    at = format!("{name} {l} nm {} deg", r[ca]);
                }
            }
        }
    }
    println!("aerosol phase series vs 6S at 20–180°: worst relative error {worst:.4} ({at})");
    assert!(worst < 0.04, "worst {worst} at {at}");
}

/// The cached droplet optics (Mie tables at log-spaced radius nodes, interpolated in ln r) against direct
/// Lorenz–Mie at radii between the nodes: the cache must not differ by more than the direct size quadrature's
/// own jitter between neighbouring radii (or 0.1 %).
#[test]
fn cached_cloud_optics_match_direct_mie() {
    use chimes::atmosphere::cloud::{CloudOptics, NODES_NM};
    let mut worst = [(0.0f64, 0.0f64, 0.0f64); 3];
    for r in [3.1, 8.33, 14.7] {
        let (c, d) = (CloudOptics::new(r), CloudOptics::direct(r));
        for ((a, b), l) in c.table().iter().zip(d.table()).zip(NODES_NM) {
            for (k, e) in [a.qext / b.qext, a.ssa / b.ssa, a.g / b.g]
                .iter()
                .enumerate()
            {
                if (e - 1.0).abs() > worst[k].0 {
                    worst[k] = ((e - 1.0).abs(), r, l);
                }
            }
        }
    }
    // the direct size quadrature itself jitters from one radius to the next (single-droplet ripples): the cache
    // must stay within twice that jitter, measured here between r and r·1.002
    let mut jitter = 0.0f64;
    for r in [3.1, 8.33, 14.7] {
        let (a, b) = (CloudOptics::direct(r), CloudOptics::direct(r * 1.002));
        for (p, q) in a.table().iter().zip(b.table()) {
            jitter = jitter
                .max((p.qext / q.qext - 1.0).abs())
                .max((p.g / q.g - 1.0).abs());
        }
    }
    println!(
        "cached vs direct droplet Mie, worst relative difference (value, r µm, λ nm): qext {:?} ssa {:?} g {:?}; \
         direct quadrature jitter between r and 1.002 r: {jitter:.2e}",
        worst[0], worst[1], worst[2]
    );
    assert!(
        worst.iter().all(|w| w.0 < (2.0 * jitter).max(1e-3)) && jitter < 0.01,
        "{worst:?} jitter {jitter}"
    );
}
