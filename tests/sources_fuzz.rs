//! Property-based fuzzing of every importer: arbitrary text and random mutations of valid samples must give
//! a value or an error — never a panic — and anything accepted must complete into a valid spectrum or an
//! error. Plus a property test of the three-albedo algebra.
mod sources_common;
use chimes::sources::albedo_recipe::{radiance_eq11, solve_three_albedos};
use chimes::sources::libradtran::{self, UvspecOptions};
use chimes::sources::libradtran_sky::{self, SkyRunOptions};
use chimes::sources::modtran::{acd, chn, csv, json, tape7};
use chimes::sources::spectral::SpectralAxis;
use chimes::sources::{Provenance, sixs};
use proptest::prelude::*;
use sources_common as common;
use std::path::Path;

fn samples() -> Vec<(&'static str, String)> {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/sources");
    let r = |n: &str| std::fs::read_to_string(d.join(n)).unwrap();
    let t = common::synthetic_terms(&common::grid(400.0, 1000.0, 200.0));
    vec![
        ("sixs", r("sixs_v1.1_MLS_aot0.2_550nm_rho0.99.txt")),
        ("tape7", r("modtran_iemsct2_wavenumber.tp7")),
        ("tape7", tape7::write_solar(&t, SpectralAxis::Nanometre)),
        ("acd", r("modtran_k2.acd")),
        ("chn", r("modtran6_albedo0.chn")),
        ("csv", r("modtran6_case.csv")),
        ("json", r("modtran6_output.json")),
        ("uvspec", r("uvspec_albedo0.out")),
        ("uvspec_sky", sky_sample()),
        ("modtran_sky", modtran_sky_sample()),
    ]
}

/// The same sky as MODTRAN 6 JSON looking-up cases.
fn modtran_sky_sample() -> String {
    let run = libradtran_sky::parse_sky(Path::new("s"), &sky_sample(), &SkyRunOptions::default())
        .unwrap();
    chimes::sources::modtran::sky::write_sky(&run.sky, 30.0, 180.0)
}

/// A small sky run (3 wavelengths, 4 umu, phi 0…180) as uvspec writes it.
fn sky_sample() -> String {
    let (zen, az) = (vec![10.0, 40.0, 70.0, 85.0], vec![0.0, 60.0, 120.0, 180.0]);
    let mut r = Vec::new();
    for w in 0..3 {
        for (iz, _) in zen.iter().enumerate() {
            for (ia, _) in az.iter().enumerate() {
                r.push(10.0 + w as f64 + iz as f64 + 0.5 * ia as f64);
            }
        }
    }
    let sky = chimes::sources::SkyRadiance {
        wavelength_nm: vec![500.0, 600.0, 700.0],
        zenith_deg: zen,
        azimuth_deg: az,
        radiance_w_m2_sr_um: r,
        dop: None,
    };
    libradtran_sky::write_sky(&sky, &[900.0; 3], &[90.0; 3], &SkyRunOptions::default())
}

/// Run the parser for `kind`; when it accepts, push the result through the completion too.
fn exercise(kind: &str, text: &str) {
    let p = Path::new("fuzz.txt");
    match kind {
        "sixs" => {
            if let Ok(r) = sixs::parse(p, text) {
                let _ = sixs::terms(&[r]).and_then(|t| t.into_spectrum(&mut Provenance::default()));
            }
        }
        "tape7" => {
            let _ = tape7::parse(p, text, None);
        }
        "acd" => {
            let _ = acd::parse(p, text);
        }
        "chn" => {
            let _ = chn::parse(p, text);
        }
        "csv" => {
            let _ = csv::parse(p, text, None);
        }
        "json" => {
            let _ = json::parse(p, text, None);
        }
        "uvspec" => {
            let o = UvspecOptions {
                solar_zenith_deg: 30.0,
                ..Default::default()
            };
            if let Ok(a) = libradtran::parse(p, text, &o) {
                let _ = libradtran::terms(&a, &a, &o, &mut Provenance::default())
                    .and_then(|t| t.into_spectrum(&mut Provenance::default()));
            }
        }
        "uvspec_sky" => {
            if let Ok(run) = libradtran_sky::parse_sky(p, text, &SkyRunOptions::default()) {
                let _ = libradtran_sky::energy_mismatch(&run);
                let (z, a) = chimes::sources::sky::dome_grid(9, 24);
                let _ = run.sky.resample(&z, &a);
            }
        }
        "modtran_sky" => {
            if let Ok(sky) = chimes::sources::modtran::sky::parse_sky(p, text, 180.0, None) {
                let (z, a) = chimes::sources::sky::dome_grid(9, 24);
                let _ = sky.resample(&z, &a);
            }
        }
        _ => unreachable!(),
    }
}

const KINDS: [&str; 9] = [
    "sixs",
    "tape7",
    "acd",
    "chn",
    "csv",
    "json",
    "uvspec",
    "uvspec_sky",
    "modtran_sky",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,400}", k in 0usize..9) {
        exercise(KINDS[k], &text);
    }

    #[test]
    fn numeric_soup_never_panics(text in "([-+0-9.eE* \\n]{0,12}|FREQ |WAVLEN |TOTAL_RAD |-9999\\. |SOL TR |---- ){0,60}", k in 0usize..9) {
        exercise(KINDS[k], &text);
    }

    #[test]
    fn mutated_samples_never_panic(
        which in 0usize..10,
        edits in proptest::collection::vec((any::<u16>(), prop::sample::select(vec!["*", "******", "-", "9", " ", "\n", "e", "x", ".", "", "NaN", "1e308", "0"])), 1..8),
        cut in proptest::option::of(any::<u16>()),
    ) {
        let (kind, base) = samples().swap_remove(which);
        let mut s: Vec<char> = base.chars().collect();
        for (pos, rep) in edits {
            if s.is_empty() { break; }
            let i = pos as usize % s.len();
            s.splice(i..i + 1, rep.chars());
        }
        if let Some(c) = cut {
            let n = s.len();
            if n > 0 { s.truncate(c as usize % n); }
        }
        let text: String = s.into_iter().collect();
        exercise(kind, &text);
    }

    #[test]
    fn three_albedo_algebra_recovers_random_terms(lp in 0.0f64..200.0, a in 0.01f64..500.0, s in 0.0f64..0.9) {
        let rhos = [0.0, 0.5, 1.0];
        let l: Vec<f64> = rhos.iter().map(|&r| radiance_eq11(lp, a, s, r)).collect();
        let t = solve_three_albedos([(0.0, &l[0..1]), (0.5, &l[1..2]), (1.0, &l[2..3])]).unwrap();
        prop_assert!((t.path_radiance[0] - lp).abs() <= 1e-9 * (lp + a));
        prop_assert!((t.ground_term[0] - a).abs() <= 1e-8 * (lp + a));
        prop_assert!((t.spherical_albedo[0] - s).abs() <= 1e-9 * (1.0 + (lp + a) / a));
    }
}
