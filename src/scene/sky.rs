//! The sky dome of a render (paper section 5.1): the downwelling sky radiance of the atmosphere source on a
//! zenith × azimuth grid — the embedded model's dome ([`AtmosphereModel::sky_dome`]) with its Rayleigh
//! degree of polarisation, or one imported from another program (`sources::libradtran_sky`) — convolved to
//! the sensor bands (eq. 26) and handed to the renderer as its environment map. The renderer rescales it
//! per band to the diffuse irradiance Eg(0) − E_dir, so only its angular shape matters for eq. 11; the
//! shape is what makes shadows, slopes and glossy surfaces see the real sky.
use super::config::{SkyConfig, SkyModel};
use crate::atmosphere::{AtmosphereConfig, AtmosphereModel};
use crate::bands::BandSet;
use crate::error::{ChimesError, Result};
use crate::sources::SkyRadiance;

pub use crate::sources::sky::dome_grid;

/// Whether the configuration asks for the source's dome (`auto` does when the source has one).
pub fn wants_source_dome(sky: &SkyConfig, available: bool) -> Result<bool> {
    match sky.model {
        SkyModel::Auto => Ok(available),
        SkyModel::Isotropic => Ok(false),
        SkyModel::Atmosphere if available => Ok(true),
        SkyModel::Atmosphere => Err(ChimesError::invalid(
            "sky.model",
            "\"atmosphere\" needs a source with sky radiance: [atmosphere] config = …, a LUT built by the \
             embedded backend, or sky_file = … (a table of quantities has no angular sky)",
        )),
    }
}

/// The dome grid of `[sky]` (zenith and azimuth cell centres).
pub fn sky_grid(sky: &SkyConfig) -> Result<(Vec<f64>, Vec<f64>)> {
    if sky.zenith_cells == 0 || sky.azimuth_cells == 0 {
        return Err(ChimesError::invalid(
            "sky",
            "zenith_cells and azimuth_cells must be positive",
        ));
    }
    Ok(dome_grid(sky.zenith_cells, sky.azimuth_cells))
}

/// A spectral sky radiance convolved to `bands` (eq. 26), with the degree of polarisation per cell and
/// band (radiance-weighted over each band's response) when the sky carries one.
pub fn band_dome(sky: &SkyRadiance, bands: &BandSet) -> Result<chimes_renderer::SkyDome> {
    sky.validate()?;
    let n = sky.azimuth_deg.len();
    if sky
        .azimuth_deg
        .iter()
        .enumerate()
        .any(|(k, a)| (a - k as f64 * 360.0 / n as f64).abs() > 1e-9)
    {
        return Err(ChimesError::invalid(
            "sky azimuth_deg",
            "the renderer's dome needs azimuths k·360°/n (resample the sky onto the dome grid first)",
        ));
    }
    let m = bands.matrix(&sky.wavelength_nm)?;
    let (nz, na, nb, nw) = (
        sky.zenith_deg.len(),
        sky.azimuth_deg.len(),
        bands.len(),
        sky.wavelength_nm.len(),
    );
    let mut radiance = Vec::with_capacity(nz * na * nb);
    let mut dop = Vec::with_capacity(nz * na * nb);
    let mut l = vec![0.0; nw];
    let mut lp = vec![0.0; nw];
    for iz in 0..nz {
        for ia in 0..na {
            for w in 0..nw {
                let i = sky.index(w, iz, ia);
                l[w] = sky.radiance_w_m2_sr_um[i];
                lp[w] = l[w] * sky.dop.as_ref().map_or(0.0, |d| d[i]);
            }
            let lb = m.apply_vec(&l)?;
            let lpb = m.apply_vec(&lp)?;
            for (a, b) in lb.iter().zip(&lpb) {
                radiance.push(a.max(0.0));
                dop.push(if *a > 0.0 {
                    (b / a).clamp(0.0, 1.0)
                } else {
                    0.0
                });
            }
        }
    }
    let d = chimes_renderer::SkyDome::new(&sky.zenith_deg, na, nb, radiance)
        .map_err(|e| ChimesError::invalid("sky dome", e.to_string()))?;
    if sky.dop.is_none() {
        return Ok(d);
    }
    d.with_dop(dop)
        .map_err(|e| ChimesError::invalid("sky dome", e.to_string()))
}

/// The model's sky dome on the `[sky]` grid convolved to `bands`.
pub fn band_sky_dome(
    model: &AtmosphereModel,
    cfg: &AtmosphereConfig,
    bands: &BandSet,
    sky: &SkyConfig,
) -> Result<chimes_renderer::SkyDome> {
    let (zen, az) = sky_grid(sky)?;
    band_dome(&model.sky_dome(cfg, &zen, &az)?.into(), bands)
}

/// The sky at the sensor level convolved to `bands` (eq. 26), for the top of the `volumetric` mode's air
/// column ([`AtmosphereModel::sky_dome_at_sensor`]).
pub fn band_slab_sky(
    sky: crate::atmosphere::sky::SensorLevelSky,
    bands: &BandSet,
) -> Result<chimes_renderer::volume::SlabSky> {
    Ok(chimes_renderer::volume::SlabSky {
        black: band_dome(&sky.black.into(), bands)?,
        white_minus_black: band_dome(&sky.white_minus_black.into(), bands)?,
    })
}
