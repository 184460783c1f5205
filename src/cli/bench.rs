//! `chimes bench <what>`: benchmarks that print speed-against-error tables (one variant per subsystem).

/// Arguments of `chimes bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub what: What,
}

/// What to benchmark.
#[derive(Debug, clap::Subcommand)]
pub enum What {
    /// Plane-parallel RT solver against cdisort (same as `chimes rt bench`).
    Rt(crate::cli::rt_bench::BenchArgs),
    /// Eq. 26 band convolution: precomputed sparse matrix against direct evaluation.
    Bands(crate::cli::bands::BenchArgs),
    /// Embedded atmosphere: full spectrum 400–2500 nm at 1 nm, speed against error (streams, coarse grid).
    Atmosphere(crate::cli::bench_atmosphere::Args),
    /// Ensemble MCMC: samples/s on a 5-D Gaussian vs Python emcee, and on a panel posterior.
    Mcmc(crate::cli::bench_mcmc::Args),
    /// Path tracer: Mrays/s and samples/s, 1 thread vs all threads, peak RSS.
    Render(crate::cli::bench_render::Args),
    /// Panel fit: forward model direct vs LUT, every solver against the paper's 200-point grid.
    Fit(crate::cli::bench_fit::Args),
    /// Atmospheric correction: pixel-spectra/s, 1 thread vs all threads, and the ENVI cube path.
    Correct(crate::cli::bench_correct::Args),
}

/// Run a benchmark.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.what {
        What::Rt(a) => crate::cli::rt_bench::run(a),
        What::Bands(a) => crate::cli::bands::bench(a),
        What::Mcmc(a) => crate::cli::bench_mcmc::run(a),
        What::Atmosphere(a) => crate::cli::bench_atmosphere::run(a),
        What::Render(a) => crate::cli::bench_render::run(a),
        What::Fit(a) => crate::cli::bench_fit::run(a),
        What::Correct(a) => crate::cli::bench_correct::run(a),
    }
}
