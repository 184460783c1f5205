//! What 6SV1.1's aircraft-case jump at AOT → 0 is (docs/atmosphere.md, "6S's aircraft-case discontinuity").
//!
//! With any aerosol (AOT550 = 0.001) 6S's aircraft-level path reflectance exceeds its no-aerosol value plus
//! its own aerosol reflectance by a fixed fraction of the Rayleigh part (tests/data/sixs_plane_aot0_jump.csv).
//! Hypothesis tested here: in its aerosol runs 6S puts the share 1 − e^(−z/8 km) of the Rayleigh optical
//! depth below a plane at altitude z (an exponential Rayleigh profile of scale height 8 km), while its
//! no-aerosol run uses the share it prints as "optical depth plane" (tests/data/sixs_plane_rayleigh_depth.csv),
//! which follows the pressure profile. For the optically thin column below the plane the path reflectance is
//! proportional to that optical depth, so the jump should be (1 − e^(−z/8 km)) / (τ_plane/τ_total) − 1:
//! +7.4 % for MLS but +4.6–4.8 % for SAS and US62, whose Rayleigh columns are almost the same. A wrong
//! mechanism (polarisation, an aerosol-amount effect, multiple scattering) would not give these per-profile
//! values or their flatness in wavelength. Measured (median 400–600 nm) against predicted: MLS 7.48 / 7.44 %,
//! SAS 4.60 / 4.58 %, US62 4.76 / 4.77 %. The plane pressures that 6S prints agree with chimes' AFGL profiles,
//! so the pressure share is the physical one and the 8-km share the artefact.
use chimes::atmosphere::profiles::{ProfileKind, profile};

const JUMP: &str = include_str!("data/sixs_plane_aot0_jump.csv");
const DEPTH: &str = include_str!("data/sixs_plane_rayleigh_depth.csv");
const PLANE_KM: f64 = 0.944;
const RAYLEIGH_SCALE_HEIGHT_KM: f64 = 8.0;

/// Data rows of a CSV (comment lines and the header dropped), split on commas.
fn rows(csv: &str) -> Vec<Vec<&str>> {
    csv.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect()
}

fn num(f: &[&str], i: usize) -> f64 {
    f[i].parse::<f64>()
        .unwrap_or_else(|_| panic!("non-numeric field {i} in {f:?}"))
}

fn kind(atmosphere: &str) -> ProfileKind {
    match atmosphere {
        "MLS" => ProfileKind::MidlatitudeSummer,
        "SAS" => ProfileKind::SubarcticSummer,
        // 6S's US62 profile with user water and ozone; below 50 km it is the US standard atmosphere
        a if a.starts_with("US62") => ProfileKind::UsStandard1976,
        a => panic!("unexpected atmosphere {a}"),
    }
}

#[test]
fn plane_pressures_of_6s_match_the_afgl_profiles() {
    for f in rows(DEPTH) {
        let p = profile(kind(f[0])).at(PLANE_KM).p_hpa;
        assert!(
            (p - num(&f, 2)).abs() < 0.5,
            "{}: AFGL pressure at 0.944 km {p} hPa, 6S prints {}",
            f[0],
            f[2]
        );
    }
}

#[test]
fn aircraft_jump_is_an_8_km_rayleigh_scale_height() {
    let below_exponential = 1.0 - (-PLANE_KM / RAYLEIGH_SCALE_HEIGHT_KM).exp();
    let depth = rows(DEPTH);
    let mut atmospheres: Vec<&str> = depth.iter().map(|f| f[0]).collect();
    atmospheres.dedup();
    assert_eq!(atmospheres.len(), 4);
    println!(
        "atmosphere  median jump / rho_R (6S, 400-600 nm)  predicted (8-km Rayleigh below plane)"
    );
    let mut medians = vec![];
    for a in &atmospheres {
        let mut measured = vec![];
        let mut predicted = vec![];
        for f in depth.iter().filter(|f| f[0] == *a) {
            let wl = num(f, 1);
            let j = rows(JUMP)
                .into_iter()
                .find(|r| r[0] == *a && num(r, 1) == wl)
                .unwrap_or_else(|| panic!("{a} {wl} nm missing from sixs_plane_aot0_jump.csv"));
            measured.push(num(&j, 6) / num(&j, 3));
            predicted.push(below_exponential / (num(f, 4) / num(f, 3)) - 1.0);
        }
        let median = |v: &mut Vec<f64>| {
            v.sort_by(|x, y| x.total_cmp(y));
            v[v.len() / 2]
        };
        let (m, p) = (median(&mut measured), median(&mut predicted));
        println!(
            "{a:<10}  {:>6.2} %                                {:>6.2} %",
            100.0 * m,
            100.0 * p
        );
        // 6S prints 5 decimals: the jump is resolved to ~0.2 points at 400–600 nm
        assert!(
            (m - p).abs() < 0.003,
            "{a}: 6S jump {m} of the Rayleigh path reflectance, predicted {p}"
        );
        medians.push((a.to_string(), m));
    }
    // the mechanism separates MLS from SAS by ~3 points although their Rayleigh optical depths differ by 0.6 %
    let m = |n: &str| medians.iter().find(|x| x.0 == n).map_or(f64::NAN, |x| x.1);
    assert!(m("MLS") - m("SAS") > 0.02);
}
