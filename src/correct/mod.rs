//! Atmospheric compensation with the fitted atmosphere: at-sensor radiance cube → surface reflectance
//! cube, the inverse of the forward model the fit and the renderer use.
//!
//! Per band, the homogeneous-ground inversion of eq. 11 gives a first reflectance image ρh; the adjacency
//! effect is then removed with the background model the renderer uses — none, the scene mean (BOAEM,
//! eq. 16) or the height-dependent 1/Rs²-weighted neighbourhood (TIAEM, eqs. 17 and 20) — by inverting
//! the small-target form of eq. 13 for ρt given the background ρb, iterated (as ATCOR-type codes do)
//! with the background recomputed from the last estimate. Bands where the atmosphere transmits almost
//! nothing are flagged in the ENVI bad-band list instead of being filled with noise. An optional
//! per-pixel water-vapour column from the 940 nm band (continuum-interpolated band ratio) selects, per
//! pixel, between atmospheres computed at several water columns. With a DEM, the irradiance of each pixel
//! takes the terrain terms of [`terrain`] (cast shadow, local incidence angle, sky-view factor).
pub mod background;
pub mod bad_bands;
pub mod cube;
pub mod panels;
pub mod terrain;
pub mod water_vapour;

use crate::band_atmosphere::BandAtmosphere;
use crate::error::{ChimesError, Result};
pub use background::BackgroundModel;
use water_vapour::WaterVapourMap;

/// Options of a correction run.
#[derive(Debug, Clone)]
pub struct CorrectionOptions {
    /// Background model for the adjacency effect.
    pub background: BackgroundModel,
    /// Number of background/inversion iterations (1 or 2 is usual; 0 = homogeneous inversion only).
    pub iterations: usize,
    /// Bands whose two-way ground→sensor transmittance is below this are flagged bad.
    pub min_two_way_transmittance: f64,
    /// Clip reflectance to this range when set (the count is reported either way).
    pub clip: Option<(f64, f64)>,
    /// Range outside which a reflectance counts as implausible in the report.
    pub plausible: (f64, f64),
    /// Terrain illumination (cast shadow, local incidence, sky-view factor) from a DEM; `None` inverts
    /// eq. 11/13 for flat ground.
    pub illumination: Option<terrain::TerrainIllumination>,
}

impl Default for CorrectionOptions {
    fn default() -> Self {
        Self {
            background: BackgroundModel::SceneMean,
            iterations: 2,
            min_two_way_transmittance: 0.05,
            clip: None,
            plausible: (0.0, 1.5),
            illumination: None,
        }
    }
}

/// What a correction run did.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct CorrectionSummary {
    /// Bands kept (true) or flagged bad (false).
    pub good_bands: Vec<bool>,
    /// Reflectance values outside the plausible range (before any clipping), over good bands.
    pub implausible_values: u64,
    /// Values clipped (0 when clipping is off).
    pub clipped_values: u64,
    /// Pixels skipped because they hold the `data ignore value`.
    pub ignored_pixels: u64,
}

/// Correct one band image (row-major `rows × cols`) in place from radiance to reflectance.
///
/// `atm_at(pixel)` gives the band atmosphere index/weights of each pixel when a water-vapour map is used;
/// otherwise `atm` alone is used. `ignored[pixel]` marks no-data pixels (left as they are).
pub fn correct_band(
    band: usize,
    radiance: &[f64],
    rows: usize,
    cols: usize,
    atm: &BandAtmosphere,
    water: Option<&WaterVapourMap>,
    ignored: &[bool],
    opts: &CorrectionOptions,
    summary: &mut CorrectionSummary,
) -> Result<Vec<f64>> {
    let n = rows * cols;
    if radiance.len() != n || ignored.len() != n {
        return Err(ChimesError::invalid(
            "band image",
            format!("{} values for {rows} × {cols}", radiance.len()),
        ));
    }
    // One set of terms for the whole band unless the water column varies per pixel (hoisted: the
    // per-pixel work is then a few multiply-adds the compiler can keep in registers).
    let uniform = atm.terms(band);
    let terms = |p: usize| match water {
        Some(w) => w.terms_at(band, p),
        None => uniform,
    };
    let mut rho: Vec<f64> = (0..n)
        .map(|p| {
            if ignored[p] {
                f64::NAN
            } else {
                terms(p).invert_homogeneous(radiance[p])
            }
        })
        .collect();
    if let Some(ill) = &opts.illumination {
        ill.validate(n, atm.len())?;
        // Fixed point over the scene mean ρ̄ (back-scatter), the background ρb and ρt (see `terrain`).
        let adjacency = !matches!(opts.background, BackgroundModel::None);
        for _ in 0..opts.iterations.max(2) + 1 {
            let (sum, k) = rho
                .iter()
                .filter(|v| v.is_finite())
                .fold((0.0, 0usize), |(s, k), v| (s + v, k + 1));
            let mean = if k > 0 { sum / k as f64 } else { 0.0 };
            let bg = if adjacency {
                Some(opts.background.background(&rho, rows, cols)?)
            } else {
                None
            };
            for p in 0..n {
                if ignored[p] {
                    continue;
                }
                let t = terms(p);
                let rb = bg.as_ref().map(|b| b[p]);
                let kf = ill.factor(band, p, t.s, mean, mean);
                rho[p] = terrain::invert(&t, radiance[p], kf, rb);
            }
        }
    } else if !matches!(opts.background, BackgroundModel::None) {
        for _ in 0..opts.iterations {
            let bg = opts.background.background(&rho, rows, cols)?;
            for p in 0..n {
                if !ignored[p] {
                    rho[p] = terms(p).invert_small_target(radiance[p], bg[p]);
                }
            }
        }
    }
    for p in 0..n {
        if ignored[p] {
            continue;
        }
        let v = rho[p];
        if !v.is_finite() {
            return Err(ChimesError::Numerical(format!(
                "band {band}: reflectance of pixel (row {}, col {}) is not finite (radiance {})",
                p / cols,
                p % cols,
                radiance[p]
            )));
        }
        if v < opts.plausible.0 || v > opts.plausible.1 {
            summary.implausible_values += 1;
        }
        if let Some((lo, hi)) = opts.clip
            && (v < lo || v > hi)
        {
            rho[p] = v.clamp(lo, hi);
            summary.clipped_values += 1;
        }
    }
    Ok(rho)
}
