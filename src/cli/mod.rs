//! The `chimes` command line: one submodule per subcommand. Errors are `anyhow` and are printed as a
//! single line by `main`.
use clap::{Parser, Subcommand};

pub mod atmosphere;
pub mod bands;
pub mod batch;
pub mod bench;
pub mod bench_atmosphere;
pub mod bench_correct;
pub mod bench_fit;
pub mod bench_mcmc;
pub mod bench_render;
pub mod classify;
pub mod compare;
pub mod convolve;
pub mod correct;
pub mod demo;
pub mod envi;
pub mod fit;
pub mod lut;
pub mod mcmc;
pub mod render;
pub mod rt;
pub mod rt_bench;
pub mod scenario_sections;
pub mod sweep;

/// chimes — panel-calibrated atmosphere fitting and spectral scene rendering for airborne hyperspectral data.
#[derive(Debug, Parser)]
#[command(name = "chimes", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the version and the embedded data tables.
    Info,
    /// Expand a manifest into content-hashed tasks and run them (shell loop, GNU parallel, Slurm array).
    Batch(batch::Args),
    /// Compare a simulated cube with a ground truth: l1 map, ROI NRMSE/l1 table, eigenvectors.
    Compare(compare::Args),
    /// Print or export a sensor band table (preset, band-table CSV or ENVI header).
    Bands(bands::Args),
    /// Convolve spectrum CSV columns with sensor band responses (eq. 26).
    Convolve(convolve::Args),
    /// The whole workflow on the shipped synthetic Selene-like scene: truth, fit, posterior, renders, comparison, report.
    Demo(demo::Args),
    /// Atmospheric compensation: radiance cube → reflectance cube with the fitted atmosphere.
    Correct(correct::Args),
    /// Inspect ENVI cubes, extract pixel spectra, convert interleave/data type/byte order.
    Envi(envi::Args),
    /// Plane-parallel radiative transfer solver: `rt solve PROBLEM.json`, `rt bench`.
    Rt(rt::Args),
    /// Benchmarks printing speed-against-error tables (`bench rt`, `bench mcmc`).
    Bench(bench::Args),
    /// Embedded atmosphere: every radiative quantity per wavelength to CSV (`atmosphere CONFIG.toml --out F.csv`).
    Atmosphere(atmosphere::Args),
    /// Render a nadir hyperspectral scene under its atmosphere: `render SCENE.toml --out DIR`.
    Render(render::Args),
    /// K-means classification of a reflectance cube into a material map and library: `classify CUBE.hdr --classes N --out DIR`.
    Classify(classify::Args),
    /// Fit the atmosphere to measured calibration-panel radiance (paper section 3.2).
    Fit(fit::Args),
    /// Sample the posterior of a fit scenario's free parameters (ensemble MCMC, emcee-style).
    Mcmc(mcmc::Args),
    /// Sensitivity of a fit scenario: 1-D/2-D objective landscapes, dL/dp, elasticities, one-at-a-time table.
    Sweep(sweep::Args),
    /// Atmosphere look-up tables: build (embedded model or 6S), import MODTRAN/6S/libRadtran outputs, info, export.
    Lut(lut::Args),
}

/// Run a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Fit(args) => fit::run(args),
        Command::Atmosphere(args) => atmosphere::run(args),
        Command::Mcmc(args) => mcmc::run(args),
        Command::Sweep(args) => sweep::run(args),
        Command::Info => {
            println!("chimes {}", env!("CARGO_PKG_VERSION"));
            Ok(())
        }
        Command::Batch(args) => batch::run(args),
        Command::Compare(args) => compare::run(args),
        Command::Bands(args) => bands::run(args),
        Command::Convolve(args) => convolve::run(args),
        Command::Correct(args) => correct::run(args),
        Command::Demo(args) => demo::run(args),
        Command::Envi(args) => envi::run(args),
        Command::Rt(args) => rt::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Render(args) => render::run(args),
        Command::Classify(args) => classify::run(args),
        Command::Lut(args) => lut::run(args),
    }
}
