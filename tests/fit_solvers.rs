//! Synthetic recovery: panels made by the (stand-in) forward model at known parameters, with and without
//! noise; every solver recovers the truth within the noise-implied uncertainty and agrees with the grid.
use chimes::fit::standin::StandInAtmosphere;
use chimes::fit::*;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

const TRUTH: [f64; 2] = [0.12, 0.15];

fn problem(noise_rel: f64, seed: u64, objective: ObjectiveKind) -> FitProblem {
    let atm = StandInAtmosphere::regular(400.0, 2500.0, 5.0).unwrap();
    let grid = atm.wavelength_nm().unwrap();
    let n = grid.len();
    let names = vec![
        "cloud.liquid_water_g_m3".to_string(),
        "aerosol.aot550".to_string(),
    ];
    let surfaces = vec![
        PanelSurface {
            name: "white".into(),
            reflectance: vec![0.99; n],
            background: Background::Homogeneous,
        },
        PanelSurface {
            name: "black".into(),
            reflectance: vec![0.02; n],
            background: Background::Homogeneous,
        },
    ];
    let model = AtmospherePanelModel::new(
        Box::new(atm),
        names,
        surfaces,
        Box::new(IdentityBands {
            wavelength_nm: grid.clone(),
        }),
    )
    .unwrap();
    let mut out = vec![0.0; 2 * n];
    let mut scratch = vec![0.0; model.scratch_len()];
    model
        .band_radiance_into(&TRUTH, &mut scratch, &mut out)
        .unwrap();
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    let panels = ["white", "black"]
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let clean = &out[k * n..(k + 1) * n];
            let sigma: Vec<f64> = clean.iter().map(|l| (noise_rel * l).max(1e-3)).collect();
            let meas = clean
                .iter()
                .zip(&sigma)
                .map(|(l, s)| {
                    if noise_rel > 0.0 {
                        l + Normal::new(0.0, *s).unwrap().sample(&mut rng)
                    } else {
                        *l
                    }
                })
                .collect();
            MeasuredPanel {
                name: name.to_string(),
                radiance_w_m2_sr_um: meas,
                sigma_w_m2_sr_um: sigma,
                weight: 1.0,
                used_bands: (0..n).collect(),
            }
        })
        .collect();
    FitProblem::new(
        vec![(0.01, 0.25), (0.0, 0.5)],
        vec![0.05, 0.3],
        panels,
        grid,
        objective,
        Box::new(model),
    )
    .unwrap()
}

#[test]
fn every_solver_recovers_noise_free_truth() {
    let p = problem(0.0, 1, ObjectiveKind::Nrmse);
    for method in Method::ALL {
        let mut cfg = SolverConfig::with_method(method);
        cfg.grid.insert(
            "aerosol.aot550".into(),
            solvers::GridAxis::Range {
                start: 0.0,
                step: 0.05,
                end: 0.5,
            },
        );
        let r = run_fit(&p, &cfg, false).unwrap();
        let tol = if method == Method::Grid || method == Method::ParticleSwarm {
            [0.006, 0.03]
        } else {
            [1e-4, 1e-3]
        };
        println!(
            "{:>15}: {:?} obj {:.3e} evals {} {}",
            r.solver, r.parameters, r.objective, r.evaluations, r.reason
        );
        for i in 0..2 {
            assert!(
                (r.parameters[i] - TRUTH[i]).abs() < tol[i],
                "{method:?}: {:?} vs {TRUTH:?}",
                r.parameters
            );
        }
    }
}

#[test]
fn noisy_data_every_solver_within_noise_uncertainty_and_agrees_with_grid() {
    let p = problem(0.005, 7, ObjectiveKind::Chi2);
    let best = run_fit(&p, &SolverConfig::with_method(Method::GaussNewton), false).unwrap();
    let id = identifiability::analyse(&p, &best.parameters).unwrap();
    // The noise-implied 1σ (Gauss–Newton covariance with the true σ): truth within 4σ.
    for i in 0..2 {
        assert!(
            (best.parameters[i] - TRUTH[i]).abs() < 4.0 * id.std_error[i],
            "{i}: {:?} ± {:?}",
            best.parameters,
            id.std_error
        );
    }
    let mut grid_cfg = SolverConfig::with_method(Method::Grid);
    grid_cfg.grid.insert(
        "aerosol.aot550".into(),
        solvers::GridAxis::Range {
            start: 0.0,
            step: 0.01,
            end: 0.5,
        },
    );
    for method in Method::ALL {
        let cfg = if method == Method::Grid {
            grid_cfg.clone()
        } else {
            SolverConfig::with_method(method)
        };
        let r = run_fit(&p, &cfg, false).unwrap();
        // Local and global solvers agree with each other to a small fraction of σ; the grid to its spacing.
        let tol = match method {
            Method::Grid => [0.0051, 0.0051],
            // A swarm alone (40 iterations, no polish) is coarse: within 2σ; global-local polishes it.
            Method::ParticleSwarm => [2.0 * id.std_error[0], 2.0 * id.std_error[1]],
            _ => [0.05 * id.std_error[0], 0.05 * id.std_error[1]],
        };
        for i in 0..2 {
            assert!(
                (r.parameters[i] - best.parameters[i]).abs() <= tol[i],
                "{method:?}: {:?} vs {:?}",
                r.parameters,
                best.parameters
            );
        }
        assert!(r.objective >= best.objective - 1e-6 * best.objective);
    }
}

/// L-BFGS (FD gradients, sigmoid box) ends at the Nelder–Mead optimum of the noisy NRMSE objective, not
/// on the flat floor above it (its cost tolerance is relative, and it restarts with fresh memory).
#[test]
fn lbfgs_reaches_the_nelder_mead_optimum() {
    let p = problem(0.005, 7, ObjectiveKind::Nrmse);
    let nm = run_fit(&p, &SolverConfig::with_method(Method::NelderMead), false).unwrap();
    let lb = run_fit(&p, &SolverConfig::with_method(Method::Lbfgs), false).unwrap();
    assert!(
        lb.objective <= nm.objective * (1.0 + 1e-8),
        "L-BFGS {:.12e} ({}) vs Nelder–Mead {:.12e}",
        lb.objective,
        lb.reason,
        nm.objective
    );
    assert!(lb.converged, "{}", lb.reason);
}

#[test]
fn nrmse_matches_the_metrics_module_and_log_likelihood_is_half_chi2() {
    let p = problem(0.01, 3, ObjectiveKind::Nrmse);
    let x = [0.1, 0.2];
    let model = p.panel_radiance(&x).unwrap();
    let per = p.nrmse_per_panel(&x).unwrap();
    for (k, (name, v)) in per.iter().enumerate() {
        let reference =
            chimes::metrics::nrmse_fit(&p.panels()[k].radiance_w_m2_sr_um, &model[k]).unwrap();
        assert!((v - reference).abs() < 1e-12, "{name}: {v} vs {reference}");
    }
    let mean_err = per.iter().map(|(_, v)| 1.0 - v).sum::<f64>() / 2.0;
    assert!((p.objective(&x).unwrap() - mean_err).abs() < 1e-12);
    let r = p.residuals(&x).unwrap();
    let chi2: f64 = r.iter().map(|v| v * v).sum();
    assert!((p.log_likelihood(&x).unwrap() + 0.5 * chi2).abs() < 1e-9 * chi2);
}
