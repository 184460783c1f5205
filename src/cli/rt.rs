//! `chimes rt solve PROBLEM.json [--out FILE]`: run the plane-parallel solver (crate `chimes-rt`) on a
//! problem in the layout of the `inputs` object of `../shared/refs/disort/*.json` and print (or write)
//! the result in the layout of their `outputs` (`rfldir`, `rfldn`, `flup`, `uavg`, `uu`).
//! `chimes rt bench` (also `chimes bench rt`) times the solver against cdisort (`nanodisort`).
use anyhow::Context;
use chimes_rt::json::{ProblemJson, SolutionJson};
use std::path::PathBuf;

/// Arguments of `chimes rt`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub action: Action,
}

/// `chimes rt` actions.
#[derive(Debug, clap::Subcommand)]
pub enum Action {
    /// Solve one problem given as JSON (DISORT reference `inputs` layout); prints the outputs as JSON.
    Solve {
        /// Problem file (JSON object, or a list of objects solved in turn).
        problem: PathBuf,
        /// Write the result to this file instead of stdout.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Speed-against-error table (two-layer aerosol and thin cloud, 4..32 streams) with cdisort ratios.
    Bench(crate::cli::rt_bench::BenchArgs),
}

/// Run `chimes rt`.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.action {
        Action::Solve { problem, out } => solve(&problem, out.as_deref()),
        Action::Bench(b) => crate::cli::rt_bench::run(b),
    }
}

fn solve_one(
    v: serde_json::Value,
    solver: &mut chimes_rt::Solver,
    what: &str,
) -> anyhow::Result<serde_json::Value> {
    let pj: ProblemJson =
        serde_json::from_value(v).with_context(|| format!("{what}: not a problem object"))?;
    let p = pj.to_problem().with_context(|| what.to_string())?;
    solver.set_intensity_correction(
        pj.intensity_correction()
            .with_context(|| what.to_string())?,
    );
    let s = solver.solve(&p).with_context(|| what.to_string())?;
    Ok(serde_json::to_value(SolutionJson::from(&s))?)
}

fn solve(path: &std::path::Path, out: Option<&std::path::Path>) -> anyhow::Result<()> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: invalid JSON", path.display()))?;
    let mut solver = chimes_rt::Solver::new();
    let name = path.display().to_string();
    let result = match v {
        serde_json::Value::Array(items) => serde_json::Value::Array(
            items
                .into_iter()
                .enumerate()
                .map(|(i, it)| solve_one(it, &mut solver, &format!("{name}[{i}]")))
                .collect::<anyhow::Result<Vec<_>>>()?,
        ),
        other => solve_one(other, &mut solver, &name)?,
    };
    let text = serde_json::to_string(&result)?;
    match out {
        Some(o) => {
            chimes::io::atomic::write_atomic(o, text.as_bytes())?;
        }
        None => println!("{text}"),
    }
    Ok(())
}
