//! `chimes atmosphere CONFIG.toml --out FILE.csv [--lambertian 0.02,0.99]`: every atmosphere quantity per
//! wavelength from the embedded model (docs/atmosphere-config.md), or per sensor band with `[spectral] bands`
//! (eq. 26), written atomically.
use anyhow::{Context, Result, bail};
use chimes::atmosphere::{AtmosphereConfig, compute};
use chimes::io::atomic::write_atomic;
use std::path::PathBuf;

/// Arguments of `chimes atmosphere`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Atmosphere configuration (TOML). `selene` uses the built-in paper scene (table 5).
    pub config: String,
    /// Output CSV (one row per wavelength).
    #[arg(long)]
    pub out: PathBuf,
    /// Lambertian ground reflectances for `radiance_rho_<v>_w_m2_sr_um` columns (eq. 11), comma separated.
    #[arg(long, value_delimiter = ',')]
    pub lambertian: Vec<f64>,
    /// Write the effective configuration (defaults filled in) to this TOML file as well.
    #[arg(long)]
    pub write_config: Option<PathBuf>,
}

/// Run `chimes atmosphere`.
pub fn run(args: Args) -> Result<()> {
    let cfg = if args.config == "selene" {
        AtmosphereConfig::selene()
    } else {
        AtmosphereConfig::from_file(&args.config)?
    };
    for &v in &args.lambertian {
        if !(0.0..=1.0).contains(&v) {
            bail!("--lambertian: reflectance {v} is outside [0, 1]");
        }
    }
    // [spectral] bands: relative paths are relative to the configuration file
    let base = std::path::Path::new(&args.config)
        .parent()
        .unwrap_or(std::path::Path::new("."))
        .to_path_buf();
    let bands = match &cfg.spectral.bands {
        Some(b) => Some(b.load(&base).context("[spectral] bands")?),
        None => None,
    };
    let t = std::time::Instant::now();
    let spec = compute(&cfg)?;
    let csv = match &bands {
        Some(b) => spec.to_band_csv_string(b, &args.lambertian)?,
        None => spec.to_csv_string(&args.lambertian)?,
    };
    write_atomic(&args.out, csv.as_bytes())
        .with_context(|| format!("writing {}", args.out.display()))?;
    if let Some(p) = &args.write_config {
        write_atomic(p, cfg.to_toml_string()?.as_bytes())?;
    }
    if let Some(b) = &bands {
        eprintln!("atmosphere: convolved to {} bands of {}", b.len(), b.name);
    }
    eprintln!(
        "atmosphere: {} wavelengths {}–{} nm in {:.1} ms → {}",
        spec.len(),
        spec.wavelength_nm.first().copied().unwrap_or(0.0),
        spec.wavelength_nm.last().copied().unwrap_or(0.0),
        t.elapsed().as_secs_f64() * 1e3,
        args.out.display()
    );
    Ok(())
}
