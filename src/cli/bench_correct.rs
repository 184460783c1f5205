//! `chimes bench correct`: pixel-spectra per second of the atmospheric correction (issue 11) on a synthetic
//! 448-band cube, for the BOAEM (scene-mean background, 2 iterations), `none` and terrain-illumination
//! paths: the in-memory band kernel on 1 thread (the baseline of the same run) and on all threads (bands in
//! parallel), and the whole ENVI cube → ENVI cube streaming correction (serial, I/O included).
use super::bench_render::{peak_rss_mb, process_cpu_seconds};
use chimes::band_atmosphere::BandAtmosphere;
use chimes::correct::terrain::TerrainIllumination;
use chimes::correct::{BackgroundModel, CorrectionOptions, CorrectionSummary, correct_band};
use chimes::io::envi::{DataType, EnviCube, EnviHeader, EnviWriter, Interleave};
use rayon::prelude::*;
use std::time::Instant;

/// Arguments of `chimes bench correct`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Image edge, pixels.
    #[arg(long, default_value_t = 256)]
    pub size: usize,
    /// Bands.
    #[arg(long, default_value_t = 448)]
    pub bands: usize,
    /// Skip the ENVI cube → cube run.
    #[arg(long)]
    pub skip_cube: bool,
}

/// A smooth synthetic band atmosphere (values of the Selene order of magnitude).
fn atmosphere(nb: usize) -> BandAtmosphere {
    let f = |a: f64, b: f64| {
        (0..nb)
            .map(|i| a + b * i as f64 / nb as f64)
            .collect::<Vec<f64>>()
    };
    BandAtmosphere {
        centre_nm: f(400.0, 2100.0),
        lp_w_m2_sr_um: f(30.0, -29.0),
        a_dir_w_m2_sr_um: f(400.0, -380.0),
        a_dif_w_m2_sr_um: f(40.0, -39.0),
        spherical_albedo: f(0.2, -0.18),
        l_toa_unit_w_m2_sr_um: f(550.0, -500.0),
        e_global_ground_w_m2_um: f(1500.0, -1400.0),
        l_u0_w_m2_sr_um: f(30.0, -29.0),
        dl_u_w_m2_sr_um: f(40.0, -39.0),
    }
}

/// Run `chimes bench correct`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (n, nb) = (args.size, args.bands);
    let px = n * n;
    let atm = atmosphere(nb);
    // Band images of a patchy reflectance field through eq. 13 with a scene-mean background.
    let rho: Vec<f64> = (0..px)
        .map(|p| 0.05 + 0.4 * (((p % n) / 16 + (p / n) / 16) % 3) as f64 / 2.0)
        .collect();
    let mean = rho.iter().sum::<f64>() / px as f64;
    let images: Vec<Vec<f64>> = (0..nb)
        .map(|b| {
            rho.iter()
                .map(|&r| atm.radiance_small_target(b, r, mean))
                .collect()
        })
        .collect();
    let ignored = vec![false; px];
    let mu_s = 37.5f64.to_radians().cos();
    let terrain = TerrainIllumination {
        direct_factor: (0..px)
            .map(|p| mu_s * (0.8 + 0.2 * ((p % 7) as f64 / 6.0)))
            .collect(),
        sky_view: vec![0.95; px],
        sky_factor: vec![0.97; px],
        mu_sun: mu_s,
        direct_fraction: vec![0.8; nb],
    };
    let cases: Vec<(&str, CorrectionOptions)> = vec![
        (
            "boaem (scene mean, 2 iterations)",
            CorrectionOptions::default(),
        ),
        (
            "none (eq. 11)",
            CorrectionOptions {
                background: BackgroundModel::None,
                ..Default::default()
            },
        ),
        (
            "boaem + terrain terms",
            CorrectionOptions {
                illumination: Some(terrain),
                ..Default::default()
            },
        ),
    ];
    let threads = rayon::current_num_threads();
    println!("chimes bench correct: {n} × {n} pixels × {nb} bands ({px} pixel-spectra)\n");
    println!(
        "| path | threads | wall s | CPU s | pixel-spectra/s (wall) | per CPU-s | wall vs 1 thread |"
    );
    println!("|---|---|---|---|---|---|---|");
    let kernel = |opts: &CorrectionOptions, parallel: bool| -> anyhow::Result<(f64, f64, f64)> {
        let (t0, c0) = (Instant::now(), process_cpu_seconds());
        let one = |b: usize| -> anyhow::Result<f64> {
            let mut s = CorrectionSummary::default();
            let r = correct_band(b, &images[b], n, n, &atm, None, &ignored, opts, &mut s)?;
            Ok(r[px / 2])
        };
        let check: f64 = if parallel {
            (0..nb)
                .into_par_iter()
                .map(one)
                .collect::<anyhow::Result<Vec<_>>>()?
                .iter()
                .sum()
        } else {
            (0..nb)
                .map(one)
                .collect::<anyhow::Result<Vec<_>>>()?
                .iter()
                .sum()
        };
        let wall = t0.elapsed().as_secs_f64();
        Ok((wall, process_cpu_seconds() - c0, check))
    };
    for (name, opts) in &cases {
        let pool1 = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
        let (w1, c1, _) = pool1.install(|| kernel(opts, false))?;
        let (wn, cn, _) = kernel(opts, true)?;
        let rate = |s: f64| px as f64 / s.max(1e-9);
        println!(
            "| {name} | 1 | {w1:.3} | {c1:.3} | {:.3e} | {:.3e} | 1.00 |",
            rate(w1),
            rate(c1)
        );
        println!(
            "| {name} | {threads} | {wn:.3} | {cn:.3} | {:.3e} | {:.3e} | {:.2} |",
            rate(wn),
            rate(cn),
            w1 / wn
        );
    }
    if !args.skip_cube {
        // The streaming ENVI path of `chimes correct` (read BIL cube band by band, write BSQ).
        let dir = std::env::temp_dir().join(format!("chimes-bench-correct-{}", std::process::id()));
        std::fs::create_dir_all(&dir)?;
        let mut h = EnviHeader::new(n, n, nb, DataType::F32, Interleave::Bil);
        h.wavelength_nm = Some(atm.centre_nm.clone());
        let mut w = EnviWriter::create(dir.join("rad.hdr"), h)?;
        for (b, img) in images.iter().enumerate() {
            w.write_band(b, img)?;
        }
        let hdr = w.finish()?;
        let cube = EnviCube::open(&hdr)?;
        let (t0, c0) = (Instant::now(), process_cpu_seconds());
        chimes::correct::cube::correct_cube(
            &cube,
            &atm,
            None,
            Vec::new(),
            &CorrectionOptions::default(),
            &dir.join("refl.hdr"),
            "bench",
            |_, _| {},
        )?;
        let wall = t0.elapsed().as_secs_f64();
        let cpu = process_cpu_seconds() - c0;
        println!(
            "| ENVI cube → cube, boaem | 1 | {wall:.3} | {cpu:.3} | {:.3e} | {:.3e} | — |",
            px as f64 / wall,
            px as f64 / cpu.max(1e-9)
        );
        drop(cube);
        std::fs::remove_dir_all(&dir)?;
    }
    println!("\npeak RSS {:.0} MB", peak_rss_mb());
    Ok(())
}
