//! `chimes correct`: radiance cube → surface reflectance cube with the fitted (or configured) atmosphere.
use anyhow::{Context, Result, bail};
use chimes::atmosphere::config::AtmosphereConfig;
use chimes::band_atmosphere::BandAtmosphere;
use chimes::bands::BandSet;
use chimes::correct::cube::correct_cube;
use chimes::correct::panels::{markdown, read_panels};
use chimes::correct::terrain::TerrainIllumination;
use chimes::correct::water_vapour::WaterVapourLut;
use chimes::correct::{BackgroundModel, CorrectionOptions};
use chimes::io::atomic::write_atomic;
use chimes::io::envi::EnviCube;
use std::path::PathBuf;

/// Adjacency background model.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Adjacency {
    /// Homogeneous-ground inversion (eq. 11) only.
    None,
    /// One scene-average background (BOAEM, eq. 16).
    Boaem,
    /// Height-dependent 1/Rs² neighbourhood (TIAEM, eqs. 17, 20).
    Tiaem,
}

/// Arguments of `chimes correct`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// At-sensor radiance cube (ENVI header), W m⁻² sr⁻¹ µm⁻¹, with `wavelength` (and `fwhm`) in its header.
    pub radiance: PathBuf,
    /// Atmosphere: an atmosphere config TOML (as for `chimes atmosphere`), or a fit scenario with its
    /// `fit.json` given by `--fit`.
    #[arg(long)]
    pub atmosphere: PathBuf,
    /// A `fit.json` whose fitted parameters are applied to the atmosphere config.
    #[arg(long)]
    pub fit: Option<PathBuf>,
    /// Output reflectance cube (ENVI header path, X.hdr).
    #[arg(long)]
    pub out: PathBuf,
    /// Adjacency correction.
    #[arg(long, value_enum, default_value = "boaem")]
    pub adjacency: Adjacency,
    /// Background/inversion iterations.
    #[arg(long, default_value_t = 2)]
    pub iterations: usize,
    /// Ground sampling distance, m (needed by `tiaem`).
    #[arg(long)]
    pub gsd_m: Option<f64>,
    /// Terrain height per pixel for `tiaem` (ENVI, one band, m); default: the config's ground altitude.
    #[arg(long)]
    pub dem: Option<PathBuf>,
    /// With --dem: ignore the terrain illumination terms (cast shadow, incidence, sky view) and invert
    /// for flat ground (the DEM then only sets the TIAEM ranges).
    #[arg(long)]
    pub no_terrain_illumination: bool,
    /// Footprint points per pixel for the terrain illumination terms.
    #[arg(long, default_value_t = 16)]
    pub illumination_samples: u32,
    /// Retrieve per-pixel water vapour from the 940 nm band.
    #[arg(long)]
    pub water_vapour: bool,
    /// FWHM assumed when the header has no `fwhm`, nm.
    #[arg(long)]
    pub default_fwhm_nm: Option<f64>,
    /// Bands with two-way transmittance below this are flagged bad (bbl = 0).
    #[arg(long, default_value_t = 0.05)]
    pub min_transmittance: f64,
    /// Clip reflectance to LO,HI (the count is reported either way).
    #[arg(long, value_parser = parse_pair)]
    pub clip: Option<(f64, f64)>,
    /// Panel ROIs to check (the `chimes compare` ROI CSV: name,material,row,col,rows,cols).
    #[arg(long)]
    pub panels: Option<PathBuf>,
    /// Known panel reflectances, NAME=VALUE, comma separated (e.g. white=0.99,black=0.02).
    #[arg(long, value_delimiter = ',', value_parser = parse_named, default_value = "white=0.99,black=0.02")]
    pub panel_reflectance: Vec<(String, f64)>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

fn parse_named(s: &str) -> std::result::Result<(String, f64), String> {
    let (n, v) = s
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=VALUE, got \"{s}\""))?;
    let v = v
        .trim()
        .parse::<f64>()
        .map_err(|_| format!("\"{v}\" is not a number"))?;
    Ok((n.trim().to_string(), v))
}

fn parse_pair(s: &str) -> std::result::Result<(f64, f64), String> {
    let v: Vec<&str> = s.split(',').collect();
    let p = |t: &str| {
        t.trim()
            .parse::<f64>()
            .map_err(|_| format!("\"{t}\" is not a number"))
    };
    match v.as_slice() {
        [a, b] if p(a)? < p(b)? => Ok((p(a)?, p(b)?)),
        _ => Err(format!("expected LO,HI with LO < HI, got \"{s}\"")),
    }
}

/// Apply the `parameters` of a fit.json (dotted name → value) to a config.
pub fn apply_fit(cfg: &mut AtmosphereConfig, fit_json: &std::path::Path) -> Result<()> {
    for (k, x) in chimes::sources::parameters::read_fit_parameters(fit_json)? {
        cfg.set_param(&k, x)
            .with_context(|| format!("{}: parameters.{k}", fit_json.display()))?;
    }
    Ok(())
}

/// Terrain illumination terms of a DEM on the cube's pixel grid (nadir, the DEM samples being the
/// pixels) for the sun of `cfg`, with the bands' direct fraction ⟨E_dir⟩/⟨Eg(0)⟩.
fn terrain_illumination(
    cfg: &AtmosphereConfig,
    bands: &BandSet,
    heights_m: &[f64],
    (rows, cols, _): (usize, usize, usize),
    gsd_m: f64,
    samples: u32,
) -> Result<TerrainIllumination> {
    let model = chimes::atmosphere::AtmosphereModel::new(cfg)?;
    let spec = model.compute(cfg)?;
    // The same dome `chimes render` samples, for the anisotropic sky's share on slopes.
    let dome = chimes::scene::sky::band_sky_dome(
        &model,
        cfg,
        bands,
        &chimes::scene::config::SkyConfig::default(),
    )?;
    let m = bands.matrix(&spec.wavelength_nm)?;
    let e_dir = m.apply_vec(&spec.e_dir_ground_w_m2_um)?;
    let e_dif = m.apply_vec(&spec.e_dif_ground_w_m2_um)?;
    let direct_fraction = e_dir
        .iter()
        .zip(&e_dif)
        .map(|(a, d)| if a + d > 0.0 { a / (a + d) } else { 0.0 })
        .collect();
    let (sza, saa) = cfg.solar_angles_deg()?;
    let dem = chimes_renderer::HeightField {
        nx: cols,
        ny: rows,
        gsd_m,
        heights_m: heights_m.to_vec(),
    };
    let t = chimes_renderer::illumination::terrain_illumination(
        &dem,
        sza,
        saa,
        Some(&dome),
        samples,
        0,
    )
    .map_err(|e| anyhow::anyhow!("terrain illumination: {e}"))?;
    Ok(TerrainIllumination {
        direct_factor: t.direct_factor,
        sky_view: t.sky_view,
        sky_factor: t.sky_factor,
        mu_sun: sza.to_radians().cos(),
        direct_fraction,
    })
}

/// Run `chimes correct`.
pub fn run(args: Args) -> Result<()> {
    let cube = EnviCube::open(&args.radiance)?;
    let bands = BandSet::from_envi_header(&cube.header, "cube", args.default_fwhm_nm)
        .with_context(|| format!("{}: band table", args.radiance.display()))?;
    let mut cfg = AtmosphereConfig::from_file(&args.atmosphere)?;
    if let Some(f) = &args.fit {
        apply_fit(&mut cfg, f)?;
    }
    let band_atm = |cfg: &AtmosphereConfig| -> Result<BandAtmosphere> {
        let spec = chimes::atmosphere::model::compute(cfg)?;
        let m = bands.matrix(&spec.wavelength_nm)?;
        Ok(BandAtmosphere::from_spectrum(
            &spec,
            &m,
            &bands.centres_nm(),
        )?)
    };
    let atm = band_atm(&cfg)?;
    let dem_heights = match &args.dem {
        Some(p) => {
            let (rows, cols, _) = cube.shape();
            let d = EnviCube::open(p)?;
            if (d.rows(), d.cols()) != (rows, cols) {
                bail!(
                    "{}: DEM is {} × {}, the radiance cube {rows} × {cols}",
                    p.display(),
                    d.rows(),
                    d.cols()
                );
            }
            Some(d.band_image(0)?)
        }
        None => None,
    };
    let illumination = match &dem_heights {
        Some(h) if !args.no_terrain_illumination => Some(terrain_illumination(
            &cfg,
            &bands,
            h,
            cube.shape(),
            args.gsd_m.context(
                "--dem needs --gsd-m for the terrain illumination (or give --no-terrain-illumination)",
            )?,
            args.illumination_samples,
        )?),
        _ => None,
    };
    let water = if args.water_vapour {
        let nodes = [0.1, 0.4, 0.8, 1.3, 2.0, 3.0, 4.5, 6.0];
        let mut atms = Vec::new();
        for w in nodes {
            let mut c = cfg.clone();
            c.set_param("atmosphere.water_vapour_g_cm2", w)?;
            atms.push(band_atm(&c)?);
        }
        Some(WaterVapourLut::new(nodes.to_vec(), atms)?)
    } else {
        None
    };
    let (rows, cols, _) = cube.shape();
    let background = match args.adjacency {
        Adjacency::None => BackgroundModel::None,
        Adjacency::Boaem => BackgroundModel::SceneMean,
        Adjacency::Tiaem => {
            let gsd_m = args
                .gsd_m
                .context("--adjacency tiaem needs --gsd-m (ground sampling distance, m)")?;
            let terrain_height_m = match dem_heights.clone() {
                Some(h) => h,
                None => vec![cfg.get_param("geometry.ground_altitude_km")? * 1000.0; rows * cols],
            };
            BackgroundModel::Tiaem {
                sensor_altitude_m: cfg.get_param("geometry.sensor_altitude_km")? * 1000.0,
                terrain_height_m,
                gsd_m,
                max_levels: 8,
            }
        }
    };
    let opts = CorrectionOptions {
        background,
        iterations: args.iterations,
        min_two_way_transmittance: args.min_transmittance,
        clip: args.clip,
        illumination,
        ..Default::default()
    };
    let panels = match &args.panels {
        Some(p) => read_panels(p, &args.panel_reflectance)?,
        None => Vec::new(),
    };
    let provenance = format!(
        "radiance {}; atmosphere {}{}; adjacency {:?}; terrain illumination {}",
        args.radiance.display(),
        args.atmosphere.display(),
        args.fit
            .as_ref()
            .map(|f| format!(" + fit {}", f.display()))
            .unwrap_or_default(),
        args.adjacency,
        if opts.illumination.is_some() {
            "from the DEM"
        } else {
            "flat"
        }
    );
    let bar = chimes::progress::bar(cube.bands() as u64, "bands", args.quiet);
    let res = correct_cube(
        &cube,
        &atm,
        water.as_ref(),
        panels,
        &opts,
        &args.out,
        &provenance,
        |i, _| bar.set_position(i as u64),
    )?;
    bar.finish_and_clear();

    // quicklook and report beside the cube
    let out = EnviCube::open(&res.output)?;
    if let Some([r, g, b]) = chimes::plot::true_colour_bands(&bands.centres_nm()) {
        chimes::plot::rgb_quicklook(
            args.out.with_extension("png"),
            rows,
            cols,
            &out.band_image(r)?,
            &out.band_image(g)?,
            &out.band_image(b)?,
        )?;
    }
    let report = serde_json::to_string_pretty(&res)?;
    write_atomic(args.out.with_extension("report.json"), report.as_bytes())?;
    let bad = res.summary.good_bands.iter().filter(|g| !**g).count();
    println!(
        "{}: {rows} × {cols} × {} bands, {bad} flagged bad; {} values outside [0, 1.5], {} clipped",
        res.output.display(),
        cube.bands(),
        res.summary.implausible_values,
        res.summary.clipped_values
    );
    if let Some((lo, mean, hi)) = res.water_vapour_g_cm2 {
        println!(
            "water vapour: {lo:.3}–{hi:.3} g/cm², mean {mean:.3} ({} pixels clamped)",
            res.water_vapour_clamped
        );
    }
    if !res.panels.is_empty() {
        let md = markdown(&res.panels);
        write_atomic(args.out.with_extension("panels.md"), md.as_bytes())?;
        print!("{md}");
    }
    Ok(())
}
