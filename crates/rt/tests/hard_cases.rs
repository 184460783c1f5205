//! Hard cases and analytic limits: every result finite, and checked against a limit that does not come
//! from the solver itself (single scattering, energy conservation, symmetry, continuity in the inputs).
use chimes_rt::{Layer, OutputMode, PhaseFunction, Problem, RtError, Solution, Solver, solve};
use std::f64::consts::PI;

fn hg(g: f64) -> PhaseFunction {
    PhaseFunction::HenyeyGreenstein { g }
}

fn problem(layers: Vec<Layer>, nstr: usize, umu0: f64, albedo: f64) -> Problem {
    let total: f64 = layers.iter().map(|l| l.dtau).sum();
    Problem {
        layers,
        nstr,
        nmom: None,
        umu0,
        phi0_deg: 0.0,
        fbeam: 1.0,
        fisot: 0.0,
        albedo,
        utau: vec![0.0, 0.5 * total, total],
        umu: vec![-1.0, -0.6, -0.2, 0.2, 0.6, 1.0],
        phi_deg: vec![0.0, 60.0, 180.0, 300.0],
        mode: OutputMode::Full,
    }
}

fn all_finite(s: &Solution) -> bool {
    s.rfldir
        .iter()
        .chain(&s.rfldn)
        .chain(&s.flup)
        .chain(&s.uavg)
        .all(|v| v.is_finite())
        && s.uu.iter().flatten().flatten().all(|v| v.is_finite())
}

fn layer(dtau: f64, ssa: f64, phase: PhaseFunction) -> Layer {
    Layer { dtau, ssa, phase }
}

#[test]
fn optical_depths_from_1e_8_to_200_conserve_energy() {
    for &tau in &[1e-8, 1e-4, 1.0, 50.0, 200.0] {
        for &g in &[0.0, 0.7, 0.95] {
            let p = problem(vec![layer(tau, 1.0, hg(g))], 16, 0.6, 0.0);
            let s = solve(&p).unwrap();
            assert!(all_finite(&s), "tau={tau} g={g}");
            // conservative scattering, black ground: net flux is the same at every level
            let net: Vec<f64> = (0..3)
                .map(|l| s.rfldir[l] + s.rfldn[l] - s.flup[l])
                .collect();
            for l in 1..3 {
                assert!(
                    (net[l] - net[0]).abs() < 1e-6 * 0.6,
                    "tau={tau} g={g} net={net:?}"
                );
            }
            // reflected + transmitted = incident
            let out = s.flup[0] + s.rfldn[2] + s.rfldir[2];
            assert!(
                (out - 0.6).abs() < 1e-6 * 0.6,
                "tau={tau} g={g} balance {out}"
            );
        }
    }
}

#[test]
fn thin_layer_radiance_is_single_scattering() {
    // I(0, mu, phi) -> omega F0 P(Theta) tau / (4 pi mu) for tau -> 0
    let (tau, g, ssa, umu0) = (1e-5, 0.6, 0.8, 0.7);
    let p = problem(vec![layer(tau, ssa, hg(g))], 8, umu0, 0.0);
    let s = solve(&p).unwrap();
    for (iu, &mu) in p.umu.iter().enumerate().filter(|(_, m)| **m > 0.0) {
        for (j, &phi) in p.phi_deg.iter().enumerate() {
            let ct = -umu0 * mu
                + ((1.0 - umu0 * umu0) * (1.0 - mu * mu)).sqrt() * phi.to_radians().cos();
            let phase = (1.0 - g * g) / (1.0 + g * g - 2.0 * g * ct).powf(1.5);
            let want = ssa * phase * tau / (4.0 * PI * mu);
            let got = s.uu[iu][0][j];
            assert!(
                (got / want - 1.0).abs() < 1e-3,
                "mu={mu} phi={phi} got {got} want {want}"
            );
        }
    }
}

#[test]
fn non_scattering_layer_is_beer_lambert() {
    let mut p = problem(vec![layer(0.7, 0.0, hg(0.5))], 8, 0.5, 0.3);
    let s = solve(&p).unwrap();
    let tdir = (-0.7f64 / 0.5).exp();
    for l in 0..3 {
        assert!(s.rfldn[l].abs() < 1e-12);
    }
    // the ground reflects albedo * direct flux; upward flux is attenuated diffusely (E3 integral),
    // radiance along mu is attenuated as exp(-tau/mu)
    let fg = 0.3 * 0.5 * tdir;
    assert!((s.flup[2] - fg).abs() < 1e-12);
    for (iu, &mu) in p.umu.iter().enumerate() {
        let want = if mu > 0.0 {
            fg / PI * (-0.7 / mu).exp()
        } else {
            0.0
        };
        assert!((s.uu[iu][0][0] - want).abs() < 1e-12, "mu={mu}");
    }
    // also with the beam exactly at a quadrature node (resonant particular solution)
    let (nodes, _) = chimes_rt::quadrature::double_gauss(4);
    p.umu0 = nodes[2];
    let s = solve(&p).unwrap();
    assert!(all_finite(&s));
    assert!((s.flup[2] - 0.3 * p.umu0 * (-0.7 / p.umu0).exp()).abs() < 1e-9);
}

#[test]
fn beam_at_a_quadrature_node_is_continuous() {
    let (nodes, _) = chimes_rt::quadrature::double_gauss(4);
    let layers = vec![
        layer(0.3, 0.95, PhaseFunction::Rayleigh),
        layer(2.0, 0.0, hg(0.0)),
        layer(1.0, 0.9, hg(0.8)),
    ];
    let mut p = problem(layers, 8, nodes[1], 0.2);
    p.utau = vec![0.0, 0.3, 1.0, 3.3];
    let s0 = solve(&p).unwrap();
    assert!(all_finite(&s0));
    p.umu0 = nodes[1] * (1.0 + 1e-5);
    let s1 = solve(&p).unwrap();
    for l in 0..4 {
        for (a, b) in [(s0.flup[l], s1.flup[l]), (s0.rfldn[l], s1.rfldn[l])] {
            assert!(
                (a - b).abs() < 1e-4 * b.abs() + 1e-9,
                "level {l}: {a} vs {b}"
            );
        }
    }
    for (r0, r1) in s0.uu.iter().zip(&s1.uu) {
        for (c0, c1) in r0.iter().zip(r1) {
            for (a, b) in c0.iter().zip(c1) {
                assert!((a - b).abs() < 1e-4 * b.abs() + 1e-9, "{a} vs {b}");
            }
        }
    }
}

#[test]
fn user_angle_equal_to_umu0_is_continuous() {
    let haze = chimes_rt::json::named_moments("haze_l").unwrap();
    let mut p = problem(
        vec![layer(1.0, 1.0, PhaseFunction::Moments(haze))],
        32,
        0.5,
        0.2,
    );
    p.nmom = Some(82);
    p.fbeam = PI;
    p.fisot = 1.0 / PI;
    p.utau = vec![0.5, 1.0];
    p.phi_deg = vec![0.0, 45.0, 135.0, 180.0];
    let at = |u: f64| {
        let mut q = p.clone();
        q.umu = vec![u];
        solve(&q).unwrap().uu[0].clone()
    };
    let (a, b, c) = (at(-0.5), at(-0.5 - 1e-5), at(-0.5 + 1e-6));
    for l in 0..2 {
        for j in 0..4 {
            assert!(a[l][j].is_finite());
            assert!(
                (a[l][j] - b[l][j]).abs() < 1e-4 * a[l][j],
                "{l} {j}: {} {}",
                a[l][j],
                b[l][j]
            );
            assert!((a[l][j] - c[l][j]).abs() < 1e-5 * a[l][j]);
        }
    }
}

#[test]
fn grazing_sun_and_strong_forward_peak() {
    for &umu0 in &[0.02, 0.0201] {
        let p = problem(
            vec![
                layer(0.5, 1.0, PhaseFunction::Rayleigh),
                layer(5.0, 1.0, hg(0.95)),
            ],
            16,
            umu0,
            0.0,
        );
        let s = solve(&p).unwrap();
        assert!(all_finite(&s));
        let out = s.flup[0] + s.rfldn[2] + s.rfldir[2];
        assert!((out - umu0).abs() < 1e-6 * umu0, "umu0={umu0}: {out}");
    }
}

#[test]
fn white_ground_under_conservative_atmosphere_reflects_everything() {
    let p = problem(
        vec![
            layer(0.2, 1.0, PhaseFunction::Rayleigh),
            layer(3.0, 1.0, hg(0.85)),
        ],
        16,
        0.8,
        1.0,
    );
    let s = solve(&p).unwrap();
    assert!((s.flup[0] - 0.8).abs() < 1e-6 * 0.8, "{}", s.flup[0]);
    // and the black ground absorbs what reaches it
    let p0 = problem(p.layers.clone(), 16, 0.8, 0.0);
    let s0 = solve(&p0).unwrap();
    assert!(s0.flup[0] < s.flup[0] && s0.flup[2].abs() < 1e-12);
}

#[test]
fn zero_thickness_layer_changes_nothing() {
    let a = layer(0.4, 0.9, PhaseFunction::Rayleigh);
    let b = layer(1.5, 0.95, hg(0.7));
    let z = layer(0.0, 0.5, hg(0.2));
    let mut p2 = problem(vec![a.clone(), b.clone()], 16, 0.6, 0.1);
    p2.utau = vec![0.0, 0.2, 0.4, 1.0, 1.9];
    let mut p3 = p2.clone();
    p3.layers = vec![a, z, b];
    let (s2, s3) = (solve(&p2).unwrap(), solve(&p3).unwrap());
    for l in 0..5 {
        assert!(
            (s2.flup[l] - s3.flup[l]).abs() < 1e-12 && (s2.rfldn[l] - s3.rfldn[l]).abs() < 1e-12
        );
        for iu in 0..p2.umu.len() {
            for j in 0..p2.phi_deg.len() {
                assert!(
                    (s2.uu[iu][l][j] - s3.uu[iu][l][j]).abs() < 1e-11,
                    "l={l} iu={iu} j={j}"
                );
            }
        }
    }
}

#[test]
fn three_hundred_moments_and_every_stream_count() {
    let cloud = chimes_rt::json::named_moments("cloud_c1").unwrap();
    assert_eq!(cloud.len(), 300);
    for nstr in [2, 4, 6, 16, 64] {
        let p = problem(
            vec![layer(10.0, 0.99, PhaseFunction::Moments(cloud.clone()))],
            nstr,
            0.7,
            0.3,
        );
        let s = solve(&p).unwrap();
        assert!(all_finite(&s), "nstr={nstr}");
    }
}

#[test]
fn rayleigh_radiance_is_symmetric_in_azimuth() {
    let mut p = problem(vec![layer(0.3, 1.0, PhaseFunction::Rayleigh)], 16, 0.6, 0.1);
    p.phi_deg = vec![30.0, 330.0, 120.0, 240.0];
    let s = solve(&p).unwrap();
    for row in &s.uu {
        for c in row {
            assert!((c[0] - c[1]).abs() < 1e-14 && (c[2] - c[3]).abs() < 1e-14);
        }
    }
}

#[test]
fn nadir_from_mode_zero_equals_full_field() {
    let mut p = problem(
        vec![
            layer(0.1, 1.0, PhaseFunction::Rayleigh),
            layer(0.3, 0.9, hg(0.7)),
        ],
        16,
        0.8,
        0.05,
    );
    p.umu = vec![-1.0, 1.0];
    p.phi_deg = vec![0.0, 90.0];
    let full = solve(&p).unwrap();
    p.mode = OutputMode::FluxesAndAzimuthAveraged;
    let avg = solve(&p).unwrap();
    p.mode = OutputMode::FluxesOnly;
    let fl = solve(&p).unwrap();
    assert!(fl.uu.is_empty());
    assert_eq!(fl.flup, full.flup);
    for iu in 0..2 {
        for l in 0..3 {
            for j in 0..2 {
                assert!(
                    (full.uu[iu][l][j] - avg.uu[iu][l][j]).abs()
                        < 1e-13 * full.uu[iu][l][j].abs().max(1e-3)
                );
            }
        }
    }
}

#[test]
fn reused_solver_gives_the_same_answers() {
    let p1 = problem(vec![layer(0.3, 0.9, hg(0.7))], 16, 0.8, 0.05);
    let p2 = problem(
        vec![
            layer(0.1, 1.0, PhaseFunction::Rayleigh),
            layer(2.0, 0.99, hg(0.85)),
            layer(0.1, 0.5, hg(0.1)),
        ],
        8,
        0.4,
        0.5,
    );
    let mut solver = Solver::new();
    let a1 = solver.solve(&p1).unwrap();
    let a2 = solver.solve(&p2).unwrap();
    let b1 = solver.solve(&p1).unwrap();
    assert_eq!(a1, b1);
    assert_eq!(a2, solve(&p2).unwrap());
}

/// The solver keeps the Legendre tables of a geometry between solves: a change of only μ0, or of only
/// the user angles, at the same streams must not reuse them.
#[test]
fn reused_solver_follows_a_change_of_sun_or_view_alone() {
    let layers = vec![
        layer(0.1, 1.0, PhaseFunction::Rayleigh),
        layer(0.4, 0.9, hg(0.7)),
    ];
    // m = 0 only, so consecutive solves meet the same mode (a full field ends on the last mode)
    let mut p1 = problem(layers.clone(), 16, 0.8, 0.05);
    p1.mode = OutputMode::FluxesAndAzimuthAveraged;
    let mut p2 = p1.clone();
    p2.umu0 = 0.45;
    let mut p3 = p1.clone();
    p3.umu = vec![-0.9, -0.3, 0.25, 0.7];
    let mut solver = Solver::new();
    for p in [&p1, &p2, &p3, &p1, &p1] {
        assert_eq!(solver.solve(p).unwrap(), solve(p).unwrap());
    }
}

#[test]
fn invalid_inputs_name_the_field() {
    let base = problem(vec![layer(0.3, 0.9, hg(0.7))], 16, 0.8, 0.05);
    let field_of = |p: &Problem| match solve(p) {
        Err(RtError::Invalid { field, .. }) => field,
        other => panic!("expected an Invalid error, got {other:?}"),
    };
    let mut p = base.clone();
    p.layers[0].dtau = -1.0;
    assert_eq!(field_of(&p), "layers[0].dtau");
    let mut p = base.clone();
    p.layers[0].ssa = 1.01;
    assert_eq!(field_of(&p), "layers[0].ssa");
    let mut p = base.clone();
    p.layers[0].phase = hg(1.0);
    assert_eq!(field_of(&p), "layers[0].phase.g");
    let mut p = base.clone();
    p.nstr = 7;
    assert_eq!(field_of(&p), "nstr");
    let mut p = base.clone();
    p.layers[0].phase = PhaseFunction::Moments(vec![0.9, 0.5]);
    assert_eq!(field_of(&p), "layers[0].phase.moments");
    let mut p = base.clone();
    p.umu0 = 0.0;
    assert_eq!(field_of(&p), "umu0");
    let mut p = base.clone();
    p.albedo = f64::NAN;
    assert_eq!(field_of(&p), "albedo");
    let mut p = base.clone();
    p.utau = vec![0.5];
    assert_eq!(field_of(&p), "utau[0]");
    let mut p = base;
    p.umu = vec![0.0];
    assert_eq!(field_of(&p), "umu[0]");
}

#[test]
fn several_albedos_at_once_equal_separate_solves() {
    let mut p = problem(
        vec![
            layer(0.1, 1.0, PhaseFunction::Rayleigh),
            layer(0.5, 0.9, hg(0.7)),
        ],
        8,
        0.7,
        0.0,
    );
    let albedos = [0.0, 0.3, 1.0];
    let mut solver = Solver::new();
    for mode in [
        OutputMode::Full,
        OutputMode::FluxesAndAzimuthAveraged,
        OutputMode::FluxesOnly,
    ] {
        p.mode = mode;
        let many = solver.solve_albedos(&p, &albedos).unwrap();
        for (a, s) in albedos.iter().zip(&many) {
            let mut q = p.clone();
            q.albedo = *a;
            let one = solve(&q).unwrap();
            assert_eq!(one.flup.len(), s.flup.len());
            for (x, y) in one
                .flup
                .iter()
                .chain(&one.rfldn)
                .zip(s.flup.iter().chain(&s.rfldn))
            {
                assert!((x - y).abs() < 1e-14, "{mode:?} albedo {a}");
            }
            for (x, y) in one
                .uu
                .iter()
                .flatten()
                .flatten()
                .zip(s.uu.iter().flatten().flatten())
            {
                assert!((x - y).abs() < 1e-14, "{mode:?} albedo {a}");
            }
        }
    }
    assert!(
        matches!(solver.solve_albedos(&p, &[0.5, 1.5]), Err(RtError::Invalid { field, .. }) if field == "albedos[1]")
    );
}

#[test]
fn intensity_correction_keys_are_honoured() {
    use chimes_rt::json::ProblemJson;
    let base = serde_json::json!({
        "layers": [{"dtau": 0.5, "ssa": 0.9, "phase": {"type": "hg", "g": 0.8}}],
        "nstr": 8, "nmom": 64, "umu0": 0.6, "phi0": 0.0, "fbeam": 1.0,
        "utau": [0.0, 0.5], "umu": [-1.0, -0.5, 0.5, 1.0], "phi": [0.0, 90.0]
    });
    let with = |k: &str, v: bool| {
        let mut j = base.clone();
        j[k] = serde_json::Value::Bool(v);
        serde_json::from_value::<ProblemJson>(j).unwrap()
    };
    // the DISORT 4 correction is refused with the field named; off and default are accepted
    let e = with("old_intensity_correction", false)
        .intensity_correction()
        .unwrap_err();
    assert!(e.to_string().contains("old_intensity_correction"), "{e}");
    assert!(
        !with("intensity_correction", false)
            .intensity_correction()
            .unwrap()
    );
    let pj: ProblemJson = serde_json::from_value(base.clone()).unwrap();
    assert!(pj.intensity_correction().unwrap());
    // off: fluxes unchanged; radiance unchanged where the phase function is not truncated
    // (isotropic: exact and delta-M single scattering coincide), changed for HG g = 0.8
    let mut s = Solver::new();
    for (phase, changes) in [(hg(0.8), true), (PhaseFunction::Isotropic, false)] {
        let mut p = pj.to_problem().unwrap();
        p.layers[0].phase = phase;
        s.set_intensity_correction(true);
        let on = s.solve(&p).unwrap();
        s.set_intensity_correction(false);
        let off = s.solve(&p).unwrap();
        assert_eq!(on.flup, off.flup);
        assert_eq!(on.rfldn, off.rfldn);
        let diff = on
            .uu
            .iter()
            .flatten()
            .flatten()
            .zip(off.uu.iter().flatten().flatten())
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        if changes {
            assert!(diff > 1e-4, "correction had no effect ({diff:e})");
        } else {
            assert!(diff < 1e-14, "isotropic radiance changed by {diff:e}");
        }
    }
}

#[test]
fn azimuth_averaged_radiance_is_the_mean_of_the_full_field() {
    // off the nadir/zenith the averaged mode sums the moment series of P_k(μ) P_k(-μ0) (closed-form
    // phase functions do not apply); the full field averaged over a fine uniform azimuth grid must
    // agree, for a converged-HG layer, an explicit-moment layer and an unconverged HG (nmom cut)
    let chi: Vec<f64> = (0..=40).map(|k| 0.6f64.powi(k)).collect();
    for (nmom, phase) in [
        (None, hg(0.7)),
        (None, PhaseFunction::Moments(chi.clone())),
        (Some(12), hg(0.9)),
    ] {
        let mut p = problem(
            vec![
                layer(0.1, 1.0, PhaseFunction::Rayleigh),
                layer(0.4, 0.95, phase),
            ],
            8,
            0.7,
            0.1,
        );
        p.nmom = nmom;
        // no direction within the 10° aureole (the IMS is applied only with the azimuth)
        p.umu = vec![-0.5, -0.3, 0.4, 1.0];
        p.phi_deg = (0..720).map(|j| j as f64 * 0.5).collect();
        let full = solve(&p).unwrap();
        p.mode = OutputMode::FluxesAndAzimuthAveraged;
        p.phi_deg = vec![0.0];
        let avg = solve(&p).unwrap();
        for iu in 0..p.umu.len() {
            for l in 0..3 {
                let mean: f64 = full.uu[iu][l].iter().sum::<f64>() / 720.0;
                let a = avg.uu[iu][l][0];
                assert!(
                    (mean - a).abs() < 1e-9 * mean.abs().max(1e-3),
                    "nmom={nmom:?} umu={} level {l}: mean {mean} vs averaged {a}",
                    p.umu[iu]
                );
            }
        }
    }
}
