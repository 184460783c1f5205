//! `chimes fit SCENARIO.toml --out DIR`: fit the atmosphere to the measured panel radiance
//! (paper section 3.2 / 7.1) and write fit.json, spectra.csv, fit.png, trace.csv, convergence.png.
//! `chimes fit SCENARIO.toml --synthesize name=value,…` writes synthetic measured panels instead.
use anyhow::{Context, bail};
use chimes::fit::identifiability::analyse;
use chimes::fit::report::{FitReport, write_outputs};
use chimes::fit::scenario::{Scenario, ScenarioOptions, synthesize_into};
use chimes::fit::{Method, run_fit};
use chimes::noise::{NoiseModel, PerBand};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `chimes fit`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario TOML (see fits/README.md).
    pub scenario: PathBuf,
    /// Output directory (required unless --synthesize; with --synthesize the panel files go there).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override the scenario's [fit] method (nelder-mead, particle-swarm, lbfgs, gauss-newton, grid, global-local).
    #[arg(long)]
    pub method: Option<String>,
    /// Use the direct model even if the scenario asks for a LUT.
    #[arg(long)]
    pub no_lut: bool,
    /// No progress bar, no summary (for scripts).
    #[arg(long)]
    pub quiet: bool,
    /// Instead of fitting, write synthetic measured panels at these free-parameter values
    /// (`name=value,name=value`; others at the scenario's start) to the panels' `measured` paths.
    #[arg(long)]
    pub synthesize: Option<String>,
    /// With --synthesize: add Gaussian noise of this SNR (σ = L/SNR); 0 = noise-free.
    #[arg(long, default_value_t = 0.0)]
    pub snr: f64,
    /// With --synthesize: noise seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

fn parse_method(s: &str) -> anyhow::Result<Method> {
    let quoted = format!("\"{s}\"");
    serde_json::from_str(&quoted).with_context(|| {
        format!(
            "--method {s}: expected one of {}",
            Method::ALL.map(|m| m.as_str()).join(", ")
        )
    })
}

/// Run `chimes fit`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(truth) = &args.synthesize {
        let pairs = truth
            .split(',')
            .filter(|s| !s.trim().is_empty())
            .map(|kv| {
                let (k, v) = kv
                    .split_once('=')
                    .with_context(|| format!("--synthesize: {kv:?} is not name=value"))?;
                let v: f64 = v
                    .trim()
                    .parse()
                    .with_context(|| format!("--synthesize: {v:?} is not a number"))?;
                Ok((k.trim().to_string(), v))
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let noise = (args.snr > 0.0).then(|| NoiseModel::Snr {
            snr: PerBand::All(args.snr),
        });
        for p in synthesize_into(
            &args.scenario,
            &pairs,
            noise.as_ref(),
            args.seed,
            args.out.as_deref(),
        )? {
            if !args.quiet {
                println!("wrote {}", p.display());
            }
        }
        return Ok(());
    }
    let Some(out) = args.out.clone() else {
        bail!("--out DIR is required (or --synthesize)")
    };
    let t0 = Instant::now();
    let opts = ScenarioOptions {
        cache_dir: Some(out.join("cache")),
        no_lut: args.no_lut,
    };
    let sc = Scenario::load(&args.scenario, &opts)?;
    let setup = t0.elapsed().as_secs_f64();
    let mut solver = sc.solver().clone();
    if let Some(m) = &args.method {
        solver.method = parse_method(m)?;
    }
    if !args.quiet {
        println!("model: {}", sc.problem.model().describe());
        if let Some(l) = &sc.lut {
            let mid = if l.midpoint_error.is_empty() {
                String::new()
            } else {
                let list = |v: &[f64]| {
                    v.iter()
                        .map(|e| format!("{e:.2e}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                format!(
                    "; midpoint error per axis of the {:?} grid [{}], predicted for the table [{}] (tolerance {:.1e})",
                    l.verified_nodes.as_ref().unwrap_or(&l.nodes),
                    list(&l.midpoint_error),
                    list(&l.predicted_error),
                    l.tolerance.unwrap_or(f64::NAN)
                )
            };
            println!(
                "LUT {:?} nodes over {} ({}, {} direct evaluations in {:.2} s{mid})",
                l.nodes,
                l.axes.join(" × "),
                if l.from_cache { "from cache" } else { "built" },
                l.evaluations,
                l.build_time_s,
            );
            if let Some(e) = &l.error {
                println!(
                    "LUT interpolation error vs the direct model at {} random points (bands in use): max {:.3e} relative, rms {:.3e}",
                    e.test_points, e.max_relative, e.rms_relative
                );
                if let Some(t) = l.tolerance.filter(|t| e.max_relative > *t) {
                    println!(
                        "warning: the LUT error at random points exceeds lut_tolerance {t:.1e}: lower lut_tolerance or set lut_nodes"
                    );
                }
            }
        }
    }
    let result = run_fit(&sc.problem, &solver, !args.quiet)?;
    let ident = analyse(&sc.problem, &result.parameters)?;
    let report = FitReport::new(
        &sc.path,
        &sc.problem,
        sc.direct.as_ref(),
        &result,
        ident,
        sc.lut.clone(),
        setup,
    )?;
    write_outputs(&out, &sc.problem, &result, &report)?;
    if !args.quiet {
        println!(
            "{}: {} evaluations in {:.3} s ({:.1} µs/evaluation), setup {:.2} s; converged: {} ({})",
            result.solver,
            result.evaluations,
            result.wall_time_s,
            1e6 * report.time_per_evaluation_s,
            setup,
            result.converged,
            result.reason
        );
        for (n, v) in &report.parameters {
            let i = report
                .identifiability
                .names
                .iter()
                .position(|x| x == n)
                .unwrap_or(0);
            println!(
                "  {n} = {v:.6} ± {:.3e}",
                report.identifiability.std_error[i]
            );
        }
        for (n, v) in &report.nrmse_fit {
            println!("  NRMSE {n}: {:.2} %", 100.0 * v);
        }
        for w in &report.identifiability.warnings {
            println!("warning: {w}");
        }
        println!(
            "wall time {:.2} s including set-up, identifiability and outputs",
            t0.elapsed().as_secs_f64()
        );
        println!("wrote {}", out.display());
    }
    Ok(())
}
