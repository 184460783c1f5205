//! `chimes bench fit`: the forward model inside the fit (direct vs LUT: time per evaluation and the LUT's
//! measured error), the LUT build, every solver against the paper's 200-point grid on the same scenario,
//! and the whole fit including set-up — all as ratios to baselines measured in the same run.
use chimes::fit::scenario::{Scenario, ScenarioOptions};
use chimes::fit::{FitProblem, Method, SolverConfig, run_fit};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `chimes bench fit`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario (default: fits/selene/fit.toml).
    #[arg(long, default_value = "fits/selene/fit.toml")]
    pub scenario: PathBuf,
    /// Evaluations timed per model (the LUT is timed 100× as often).
    #[arg(long, default_value_t = 50)]
    pub evals: usize,
}

/// Mean time of one objective evaluation at the start point on `threads` threads.
fn time_per_eval(p: &FitProblem, n: usize, threads: usize) -> anyhow::Result<f64> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| {
        let x = p.start();
        p.objective(&x)?; // warm-up (per-thread buffers)
        let t = Instant::now();
        for _ in 0..n {
            std::hint::black_box(p.objective(std::hint::black_box(&x))?);
        }
        Ok(t.elapsed().as_secs_f64() / n as f64)
    })
}

fn load(path: &Path, cache_dir: Option<PathBuf>, no_lut: bool) -> anyhow::Result<Scenario> {
    Ok(Scenario::load(
        path,
        &ScenarioOptions { cache_dir, no_lut },
    )?)
}

/// Scenario load + fit with `method` (scenario's when None): (wall s, evaluations, objective).
fn whole_fit(
    path: &Path,
    cache_dir: Option<PathBuf>,
    no_lut: bool,
    method: Option<Method>,
) -> anyhow::Result<(f64, usize, f64)> {
    let t = Instant::now();
    let sc = load(path, cache_dir, no_lut)?;
    let cfg = SolverConfig {
        method: method.unwrap_or(sc.solver().method),
        ..sc.solver().clone()
    };
    let r = run_fit(&sc.problem, &cfg, false)?;
    Ok((t.elapsed().as_secs_f64(), r.evaluations, r.objective))
}

/// Run the benchmark.
pub fn run(args: Args) -> anyhow::Result<()> {
    let threads = rayon::current_num_threads();
    // one-off process-wide optics tables (6S phase moments, droplet Mie) are built by the first load
    let t0 = Instant::now();
    let direct = load(&args.scenario, None, true)?;
    direct.problem.objective(&direct.problem.start())?;
    let first = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let lut = load(&args.scenario, None, false)?;
    let setup_lut = t1.elapsed().as_secs_f64();
    let p = &direct.problem;
    println!(
        "scenario {}: {} panels × {} bands, free: {}; {threads} threads",
        args.scenario.display(),
        p.panels().len(),
        p.band_centres_nm().len(),
        p.param_names().join(", ")
    );
    println!("model: {}", p.model().describe());
    println!(
        "first load incl. one-off optics tables: {first:.3} s (excluded from the whole-fit rows)"
    );
    let td1 = time_per_eval(p, args.evals, 1)?;
    let tdn = time_per_eval(p, args.evals, threads)?;
    println!(
        "\nforward model, one objective evaluation (all panels and bands), baseline = direct on 1 thread:"
    );
    println!(
        "  {:<28} {:>12} {:>9}  error vs direct",
        "model", "µs/eval", "speed-up"
    );
    println!(
        "  {:<28} {:>12.1} {:>8.2}×  (reference)",
        "direct, 1 thread",
        1e6 * td1,
        1.0
    );
    println!(
        "  {:<28} {:>12.1} {:>8.2}×  (reference)",
        format!("direct, {threads} threads"),
        1e6 * tdn,
        td1 / tdn
    );
    if let Some(info) = &lut.lut {
        let tl = time_per_eval(&lut.problem, args.evals * 100, 1)?;
        let list = |v: &[f64]| {
            v.iter()
                .map(|e| format!("{e:.2e}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mid = format!(
            "{} (measured on the {:?} grid), predicted for the table [{}]",
            list(&info.midpoint_error),
            info.verified_nodes.as_ref().unwrap_or(&info.nodes),
            list(&info.predicted_error)
        );
        let rand = info.error.as_ref().map_or("not measured".into(), |e| {
            format!(
                "random points ({}): max {:.2e}, rms {:.2e}",
                e.test_points, e.max_relative, e.rms_relative
            )
        });
        println!(
            "  {:<28} {:>12.2} {:>8.0}×  max relative: midpoints per axis [{mid}], {rand}",
            "LUT, 1 thread",
            1e6 * tl,
            td1 / tl
        );
        println!(
            "\nLUT {:?} nodes over {}: built in {:.3} s ({} direct evaluations on {threads} threads, {:.1} ms each; tolerance {}); scenario set-up with the build {:.3} s",
            info.nodes,
            info.axes.join(" × "),
            info.build_time_s,
            info.evaluations,
            1e3 * info.build_time_s / info.evaluations.max(1) as f64,
            info.tolerance
                .map_or("fixed nodes".into(), |t| format!("{t:.1e} at midpoints")),
            setup_lut
        );
    }
    let search = if lut.lut.is_some() { &lut.problem } else { p };
    let mut rows = Vec::new();
    let mut grid_time = f64::NAN;
    let mut methods: Vec<Method> = vec![Method::Grid];
    methods.extend(Method::ALL.iter().copied().filter(|m| *m != Method::Grid));
    for m in methods {
        let mut cfg = direct.solver().clone();
        cfg.method = m;
        let r = run_fit(search, &cfg, false)?;
        if m == Method::Grid {
            grid_time = r.wall_time_s;
        }
        let nrmse = search.nrmse_per_panel(&r.parameters)?;
        rows.push((r, nrmse));
    }
    println!(
        "\nsolvers on the {} model (baseline: grid = the paper's exhaustive search):",
        if lut.lut.is_some() { "LUT" } else { "direct" }
    );
    println!(
        "{:<15} {:>6} {:>10} {:>9} {:>14}  {:<24} NRMSE fit per panel (eq. A3)",
        "solver", "evals", "time (ms)", "vs grid", "objective", "parameters"
    );
    for (r, nrmse) in &rows {
        let pars: Vec<String> = r.parameters.iter().map(|v| format!("{v:.5}")).collect();
        let nr: Vec<String> = nrmse
            .iter()
            .map(|(n, v)| format!("{n} {:.3} %", 100.0 * v))
            .collect();
        println!(
            "{:<15} {:>6} {:>10.2} {:>8.2}× {:>14.8e}  {:<24} {}",
            r.solver,
            r.evaluations,
            1e3 * r.wall_time_s,
            r.wall_time_s / grid_time,
            r.objective,
            pars.join(", "),
            nr.join(", ")
        );
    }
    // The whole fit as `chimes fit` runs it: scenario load (direct model set-up, LUT build or cache read
    // and its error check against the direct model) + fit. Baseline: the paper's grid on the direct model.
    let method = direct.solver().method;
    let cache = tempfile_dir()?;
    let runs: Vec<(String, anyhow::Result<(f64, usize, f64)>)> = vec![
        (
            "grid (200 points), direct model".into(),
            whole_fit(&args.scenario, None, true, Some(Method::Grid)),
        ),
        (
            "nelder-mead, direct model".into(),
            whole_fit(&args.scenario, None, true, Some(Method::NelderMead)),
        ),
        (
            format!("{}, LUT built", method.as_str()),
            whole_fit(&args.scenario, Some(cache.clone()), false, None),
        ),
        (
            format!("{}, LUT from cache", method.as_str()),
            whole_fit(&args.scenario, Some(cache.clone()), false, None),
        ),
    ];
    let _ = std::fs::remove_dir_all(&cache);
    println!("\nwhole fit including set-up (baseline: the paper's grid on the direct model):");
    println!(
        "{:<36} {:>9} {:>10} {:>6} {:>14}",
        "run", "wall (s)", "vs grid", "evals", "objective"
    );
    let mut base = f64::NAN;
    for (name, r) in runs {
        let (wall, evals, obj) = r?;
        if base.is_nan() {
            base = wall;
        }
        println!(
            "{name:<36} {wall:>9.3} {:>9.3}× {evals:>6} {obj:>14.8e}",
            wall / base
        );
    }
    Ok(())
}

/// A fresh cache directory for the LUT rows (removed afterwards).
fn tempfile_dir() -> anyhow::Result<PathBuf> {
    let d = std::env::temp_dir().join(format!("chimes-bench-fit-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d)?;
    Ok(d)
}
