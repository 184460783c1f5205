//! `chimes compare SIM.hdr GT.hdr [--rois ROIS.csv] --out DIR`: evaluation of a simulated radiance cube
//! against a ground truth (paper section 7, appendix A).
use anyhow::Context;
use chimes::compare::cube::{BandSubset, good_bands};
use chimes::compare::output::{OutputOptions, l1_caption, roi_table, write_outputs};
use chimes::compare::{CompareOptions, Resampled, SpectralCube, check_grids, compare, read_rois};
use chimes::io::envi::EnviCube;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `chimes compare`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Simulated radiance cube (ENVI header or data file).
    pub sim: PathBuf,
    /// Ground-truth radiance cube, the reference of every metric.
    pub gt: PathBuf,
    /// Regions of interest: CSV with name,material,row,col,rows,cols[,polygon].
    #[arg(long)]
    pub rois: Option<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Resample the simulation onto the ground truth's pixels and bands when they differ.
    #[arg(long)]
    pub resample: bool,
    /// Number of leading eigenvectors compared.
    #[arg(long, default_value_t = 4)]
    pub eigen: usize,
    /// Use every n-th pixel for the scene covariance (1 = all).
    #[arg(long, default_value_t = 1)]
    pub eigen_stride: usize,
    /// Name of the simulation in legends and tables.
    #[arg(long, default_value = "SIM")]
    pub sim_name: String,
    /// Name of the ground truth in legends.
    #[arg(long, default_value = "GT")]
    pub gt_name: String,
    /// Print only the output directory.
    #[arg(long)]
    pub quiet: bool,
}

/// Run `chimes compare`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let sim = EnviCube::open(&args.sim)?;
    let gt = EnviCube::open(&args.gt)?;
    let rois = match &args.rois {
        Some(p) => read_rois(p)?,
        None => Vec::new(),
    };
    let mismatch = check_grids(&sim, &gt);
    let resampled;
    let sim_view: &dyn SpectralCube = if mismatch.is_empty() {
        &sim
    } else if args.resample {
        resampled = Resampled::onto(&sim, &gt)?;
        if !args.quiet {
            println!(
                "resampling {}: {}",
                args.sim.display(),
                mismatch.differences.join("; ")
            );
        }
        &resampled
    } else {
        chimes::compare::require_same_grid(&sim, &gt)?;
        &sim
    };
    let opts = CompareOptions {
        n_eigen: args.eigen,
        eigen_stride: args.eigen_stride,
    };
    // Bands flagged bad in the ENVI `bbl` of either cube (the simulation's only when on the same bands)
    // are left out of every metric.
    let sim_bbl = mismatch
        .is_empty()
        .then_some(sim.header.bbl.as_deref())
        .flatten();
    let keep = good_bands(gt.bands(), &[gt.header.bbl.as_deref(), sim_bbl]);
    let dropped = gt.bands() - keep.len();
    let mut c = if dropped > 0 {
        let (s, g) = (
            BandSubset::new(sim_view, keep.clone())?,
            BandSubset::new(&gt, keep)?,
        );
        compare(&s, &g, &rois, &opts)?
    } else {
        compare(sim_view, &gt, &rois, &opts)?
    };
    if dropped > 0 {
        c.notes.push(format!(
            "{dropped} of {} bands are marked bad in the ENVI bbl and were left out",
            gt.bands()
        ));
    }
    let t_analysis = t0.elapsed().as_secs_f64();
    let o = OutputOptions {
        sim_name: args.sim_name.clone(),
        gt_name: args.gt_name.clone(),
        map_info: gt.header.map_info.clone(),
        ..Default::default()
    };
    let out = write_outputs(&c, &args.out, &o)
        .with_context(|| format!("writing the comparison into {}", args.out.display()))?;
    let t_total = t0.elapsed().as_secs_f64();
    if args.quiet {
        println!("{}", args.out.display());
        return Ok(());
    }
    println!(
        "{} × {} pixels × {} bands, {} valid; {}",
        c.rows,
        c.cols,
        c.bands,
        c.valid_pixels,
        l1_caption(&c)
    );
    if !c.rois.is_empty() {
        print!("{}", roi_table(&c).to_markdown());
    }
    let scene: Vec<String> = c
        .scene_eigen
        .matches
        .iter()
        .enumerate()
        .map(|(k, m)| match m {
            Some(m) => format!("{}: {:.2} %", k + 1, m.nrmse_error_percent),
            None => format!("{}: undefined", k + 1),
        })
        .collect();
    println!("scene eigenvector NRMSE: {}", scene.join(", "));
    for n in &c.notes {
        println!("note: {n}");
    }
    println!(
        "wrote {} (analysis {t_analysis:.2} s, total {t_total:.2} s)",
        out.report_md.display()
    );
    Ok(())
}
