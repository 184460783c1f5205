//! `chimes bench mcmc`: posterior samples per second of the ensemble sampler on the 5-D Gaussian
//! (chimes::mcmc::targets::gaussian_5d) with 1 thread and with all threads, against Python emcee 3.1.6
//! on the same log-probability in the same run (notebooks/bench_emcee.py), and on the panel posterior
//! of a fit scenario (goal: 10^5 panel-model evaluations in < 60 s on 2 cores).
use super::scenario_sections::load_scenario;
use anyhow::Context;
use chimes::fit::FitProblem;
use chimes::mcmc::{
    EnsembleSampler, JointPrior, StretchMove, ball_around, estimate_tau, log_posterior,
    targets::gaussian_5d,
};
use std::path::PathBuf;
use std::time::Instant;

/// Options of `chimes bench mcmc`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Walkers of the 5-D Gaussian run (emcee gets the same).
    #[arg(long, default_value_t = 32)]
    pub walkers: usize,
    /// Steps of the 5-D Gaussian run (emcee gets the same).
    #[arg(long, default_value_t = 5000)]
    pub steps: usize,
    /// Python interpreter with emcee 3.1.6 (default: $CHIMES_PYTHON, ./.venv/bin/python, python3).
    #[arg(long)]
    pub python: Option<PathBuf>,
    /// Skip the Python emcee comparison.
    #[arg(long)]
    pub no_python: bool,
    /// Fit scenario whose panel posterior is sampled (flat priors on its bounds).
    #[arg(long, default_value = "fits/selene/fit.toml")]
    pub scenario: PathBuf,
    /// Panel-model evaluations of the panel-posterior runs on the LUT (goal: 10^5 in < 60 s on 2 cores).
    #[arg(long, default_value_t = 100_000)]
    pub panel_evaluations: usize,
    /// Evaluations of the runs on the direct embedded model (each solves the radiative transfer of all
    /// wavelengths, ~10–20 ms), for chimes with all threads and with one, and for emcee.
    #[arg(long, default_value_t = 2_000)]
    pub direct_evaluations: usize,
}

/// One timed row of the table.
struct Row {
    what: String,
    evaluations: f64,
    wall_s: f64,
    /// CPU time of the run (all threads), s: on a loaded machine `cpu_s / cores` estimates the
    /// uncontended wall time.
    cpu_s: Option<f64>,
    acceptance: f64,
    tau_max: Option<f64>,
}

/// CPU time of this process (user + system, all threads), s, from /proc/self/stat (Linux; USER_HZ = 100).
fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let after = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = after.split_whitespace().collect();
    let (utime, stime): (f64, f64) = (fields.get(11)?.parse().ok()?, fields.get(12)?.parse().ok()?);
    Some((utime + stime) / 100.0)
}

impl Row {
    fn print(&self, baseline: Option<f64>) {
        let rate = self.evaluations / self.wall_s;
        let ess = self
            .tau_max
            .map_or("-".to_string(), |t| format!("{:.0}", rate / t));
        let ratio = baseline.map_or("-".to_string(), |b| format!("{:.1}×", rate / b));
        let tau = self.tau_max.map_or("-".to_string(), |t| format!("{t:.1}"));
        let cpu = self.cpu_s.map_or("-".to_string(), |c| format!("{c:.2}"));
        println!(
            "{:<62} {:>9.0} {:>9.3} {:>8} {:>12.0} {:>7.3} {:>7} {:>10} {:>8}",
            self.what, self.evaluations, self.wall_s, cpu, rate, self.acceptance, tau, ess, ratio
        );
    }
}

fn header() {
    println!(
        "{:<62} {:>9} {:>9} {:>8} {:>12} {:>7} {:>7} {:>10} {:>8}",
        "run", "evals", "wall_s", "cpu_s", "samples/s", "accept", "tau", "ESS/s", "vs emcee"
    );
}

/// Sample `lnp` from `init` for `steps` steps on a pool of `threads` threads and time it.
fn timed_run(
    what: String,
    threads: usize,
    lnp: impl Fn(&[f64]) -> f64 + Sync,
    init: &[Vec<f64>],
    steps: usize,
) -> anyhow::Result<Row> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| {
        let (t0, c0) = (Instant::now(), process_cpu_s());
        let mut s = EnsembleSampler::new(&lnp, StretchMove::default(), init, 1)?;
        s.run(steps, |_| Ok(()))?;
        let wall_s = t0.elapsed().as_secs_f64();
        let cpu_s = process_cpu_s().zip(c0).map(|(a, b)| a - b);
        let tau_max = estimate_tau(s.chain(), steps / 5, 5.0)
            .into_iter()
            .flatten()
            .reduce(f64::max);
        Ok(Row {
            what: format!("{what}, {threads} thread(s)"),
            evaluations: s.evaluations() as f64,
            wall_s,
            cpu_s,
            acceptance: s.mean_acceptance(),
            tau_max,
        })
    })
}

fn gaussian_row(threads: usize, walkers: usize, steps: usize) -> anyhow::Result<Row> {
    let target = gaussian_5d();
    let init = ball_around(&[0.0; 5], &[0.1; 5], walkers, 1, |_| true)?;
    timed_run(
        "chimes 5-D Gaussian, stretch".into(),
        threads,
        |p: &[f64]| target.ln_p(p),
        &init,
        steps,
    )
}

fn python_interpreter(arg: &Option<PathBuf>) -> PathBuf {
    if let Some(p) = arg {
        return p.clone();
    }
    if let Some(p) = std::env::var_os("CHIMES_PYTHON") {
        return p.into();
    }
    let venv = PathBuf::from(".venv/bin/python");
    if venv.exists() {
        venv
    } else {
        PathBuf::from("python3")
    }
}

/// Run notebooks/bench_emcee.py on `spec` (see its doc string); emcee's version and its timed runs.
fn emcee_script(
    args: &Args,
    spec: &serde_json::Value,
) -> anyhow::Result<(String, Vec<serde_json::Value>)> {
    let dir = tempfile_dir()?;
    let spec_path = dir.join("spec.json");
    std::fs::write(&spec_path, spec.to_string())
        .with_context(|| format!("writing {}", spec_path.display()))?;
    let local = PathBuf::from("notebooks/bench_emcee.py");
    let script = if local.exists() {
        local
    } else {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("notebooks/bench_emcee.py")
    };
    let py = python_interpreter(&args.python);
    let out = std::process::Command::new(&py)
        .arg(&script)
        .arg(&spec_path)
        .output()
        .with_context(|| format!("running {} {}", py.display(), script.display()))?;
    let _ = std::fs::remove_dir_all(&dir);
    if !out.status.success() {
        anyhow::bail!(
            "{} failed: {}",
            script.display(),
            String::from_utf8_lossy(&out.stderr)
                .lines()
                .last()
                .unwrap_or("")
        );
    }
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).context("parsing bench_emcee.py output")?;
    let version = v["emcee_version"].as_str().unwrap_or("?").to_string();
    let runs = v["runs"]
        .as_array()
        .context("bench_emcee.py output has no runs")?
        .clone();
    Ok((version, runs))
}

/// Table rows of emcee's runs on `what` (`evaluations` log-probability calls each).
fn emcee_table_rows(
    version: &str,
    what: &str,
    evaluations: usize,
    runs: &[serde_json::Value],
) -> Vec<Row> {
    runs.iter()
        .map(|r| Row {
            what: format!(
                "emcee {version} {what}{}",
                if r["vectorize"].as_bool() == Some(true) {
                    ", vectorize=True"
                } else {
                    ""
                }
            ),
            evaluations: evaluations as f64,
            wall_s: r["wall_s"].as_f64().unwrap_or(f64::NAN),
            cpu_s: r["cpu_s"].as_f64(),
            acceptance: r["acceptance"].as_f64().unwrap_or(f64::NAN),
            tau_max: r["tau"]
                .as_array()
                .and_then(|t| t.iter().filter_map(|x| x.as_f64()).reduce(f64::max)),
        })
        .collect()
}

/// emcee on the same 5-D Gaussian; rows for its plain and vectorised runs.
fn emcee_rows(args: &Args) -> anyhow::Result<Vec<Row>> {
    let target = gaussian_5d();
    let spec = serde_json::json!({
        "mean": target.mean, "cov": target.cov, "walkers": args.walkers, "steps": args.steps,
        "seed": 1, "start": vec![0.0; 5], "start_sd": 0.1,
    });
    let (version, runs) = emcee_script(args, &spec)?;
    Ok(emcee_table_rows(
        &version,
        "5-D Gaussian",
        args.walkers * args.steps,
        &runs,
    ))
}

/// emcee on the scenario's panel posterior through the chimes Python bindings (same start ball as
/// `panel_row`), on the LUT when the scenario has one, else on the direct model.
fn emcee_panel_rows(args: &Args, lut: bool) -> anyhow::Result<Vec<Row>> {
    let evaluations = if lut {
        args.panel_evaluations
    } else {
        args.direct_evaluations
    };
    let steps = (evaluations / args.walkers).max(2);
    let spec = serde_json::json!({
        "scenario": args.scenario, "no_lut": !lut, "walkers": args.walkers, "steps": steps,
        "seed": 1, "start_frac": 1e-3,
    });
    let (version, runs) = emcee_script(args, &spec)?;
    let what = if lut {
        "panel posterior, LUT (bindings)"
    } else {
        "panel posterior, direct (bindings)"
    };
    Ok(emcee_table_rows(
        &version,
        what,
        args.walkers * steps,
        &runs,
    ))
}

fn tempfile_dir() -> anyhow::Result<PathBuf> {
    let dir = std::env::temp_dir().join(format!("chimes-bench-mcmc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    Ok(dir)
}

/// Run the benchmark and print the table.
pub fn run(args: Args) -> anyhow::Result<()> {
    let threads = rayon::current_num_threads();
    println!(
        "chimes bench mcmc: {} walkers × {} steps, rayon threads available: {threads}",
        args.walkers, args.steps
    );
    let emcee = if args.no_python {
        Vec::new()
    } else {
        match emcee_rows(&args) {
            Ok(rows) => rows,
            Err(e) => {
                println!("(emcee comparison skipped: {e:#})");
                Vec::new()
            }
        }
    };
    let baseline = emcee.first().map(|r| r.evaluations / r.wall_s);
    header();
    for r in &emcee {
        r.print(baseline);
    }
    for t in [1, threads.max(1)]
        .into_iter()
        .collect::<std::collections::BTreeSet<_>>()
    {
        gaussian_row(t, args.walkers, args.steps)?.print(baseline);
    }
    println!();
    println!(
        "panel posterior of {} (emcee calls the same log-posterior through the chimes Python bindings):",
        args.scenario.display()
    );
    let rows = panel_rows(&args, threads)?;
    let has_lut = rows.len() > 1 && rows[0].what.contains("LUT");
    let mut emcee_panel = Vec::new();
    if !args.no_python {
        for lut in [true, false] {
            if lut && !has_lut {
                continue;
            }
            match emcee_panel_rows(&args, lut) {
                Ok(r) => emcee_panel.extend(r),
                Err(e) => {
                    println!(
                        "(emcee panel comparison skipped: {e:#}; build the bindings with `pip install ./crates/py`)"
                    );
                    break;
                }
            }
        }
    }
    header();
    // ratios against emcee's plain run on the same model (LUT rows vs LUT, direct vs direct)
    let base = |lut: bool| {
        emcee_panel
            .iter()
            .find(|r| {
                r.what.contains(if lut { "LUT" } else { "direct" }) && !r.what.contains("vectorize")
            })
            .map(|r| r.evaluations / r.wall_s)
    };
    for r in &emcee_panel {
        r.print(base(r.what.contains("LUT")));
    }
    for r in &rows {
        r.print(base(r.what.contains("LUT")));
    }
    Ok(())
}

/// Sample the panel posterior of `problem` for about `evaluations` log-likelihood evaluations.
fn panel_row(
    what: &str,
    problem: &FitProblem,
    evaluations: usize,
    walkers: usize,
    threads: usize,
) -> anyhow::Result<Row> {
    let prior = JointPrior::new(problem.param_names(), problem.bounds(), &[])?;
    let post = log_posterior(&prior, |p: &[f64]| {
        problem.log_likelihood(p).unwrap_or(f64::NAN)
    });
    let scale: Vec<f64> = problem
        .bounds()
        .iter()
        .map(|(lo, hi)| 1e-3 * (hi - lo))
        .collect();
    let init = ball_around(&problem.start(), &scale, walkers, 1, |p| {
        post(p).is_finite()
    })?;
    let steps = (evaluations / walkers).saturating_sub(1).max(1);
    timed_run(
        format!("chimes panel posterior, {what}"),
        threads,
        post,
        &init,
        steps,
    )
}

/// Rows for the panel posterior of the scenario: on its LUT (if any) and on the direct model.
fn panel_rows(args: &Args, threads: usize) -> anyhow::Result<Vec<Row>> {
    let path = &args.scenario;
    let scenario = load_scenario(path, false, None)?;
    let direct = scenario.direct.as_ref().unwrap_or(&scenario.problem);
    let mut rows = Vec::new();
    if scenario.direct.is_some() {
        rows.push(panel_row(
            "LUT",
            &scenario.problem,
            args.panel_evaluations,
            args.walkers,
            threads,
        )?);
    }
    rows.push(panel_row(
        "direct model",
        direct,
        args.direct_evaluations,
        args.walkers,
        threads,
    )?);
    if threads > 1 {
        // the 1-thread baseline, for the parallel speed-up
        rows.push(panel_row(
            "direct model",
            direct,
            args.direct_evaluations,
            args.walkers,
            1,
        )?);
    }
    Ok(rows)
}
