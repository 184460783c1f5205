//! The sky dome of a render from the atmosphere model (paper section 5.1): the downwelling sky radiance on
//! a zenith × azimuth grid ([`AtmosphereModel::sky_dome`]) with its Rayleigh degree of polarisation,
//! convolved to the sensor bands (eq. 26) and handed to the renderer as its environment map. The renderer
//! rescales it per band to the diffuse irradiance Eg(0) − E_dir, so only its angular shape matters for
//! eq. 11; the shape is what makes shadows, slopes and glossy surfaces see the real sky.
use super::config::{SkyConfig, SkyModel};
use crate::atmosphere::{AtmosphereConfig, AtmosphereModel};
use crate::bands::BandSet;
use crate::error::{ChimesError, Result};

/// Zenith cell centres (uniform in zenith angle within [0, 90)) and azimuth centres (k·360°/n).
pub fn dome_grid(zenith_cells: usize, azimuth_cells: usize) -> (Vec<f64>, Vec<f64>) {
    let dz = 90.0 / zenith_cells as f64;
    let da = 360.0 / azimuth_cells as f64;
    (
        (0..zenith_cells).map(|i| (i as f64 + 0.5) * dz).collect(),
        (0..azimuth_cells).map(|k| k as f64 * da).collect(),
    )
}

/// Whether the configuration asks for the model's dome (`auto` does when the atmosphere is a model
/// configuration rather than a table of quantities).
pub fn wants_model_dome(sky: &SkyConfig, have_model: bool) -> Result<bool> {
    match sky.model {
        SkyModel::Auto => Ok(have_model),
        SkyModel::Isotropic => Ok(false),
        SkyModel::Atmosphere if have_model => Ok(true),
        SkyModel::Atmosphere => Err(ChimesError::invalid(
            "sky.model",
            "\"atmosphere\" needs [atmosphere] config = …(a table of quantities has no angular sky)",
        )),
    }
}

/// The model's sky dome convolved to `bands`, with the degree of polarisation per cell and band
/// (radiance-weighted over each band's response).
pub fn band_sky_dome(
    model: &AtmosphereModel,
    cfg: &AtmosphereConfig,
    bands: &BandSet,
    sky: &SkyConfig,
) -> Result<chimes_renderer::SkyDome> {
    if sky.zenith_cells == 0 || sky.azimuth_cells == 0 {
        return Err(ChimesError::invalid(
            "sky",
            "zenith_cells and azimuth_cells must be positive",
        ));
    }
    let (zen, az) = dome_grid(sky.zenith_cells, sky.azimuth_cells);
    let dome = model.sky_dome(cfg, &zen, &az)?;
    let m = bands.matrix(&dome.wavelength_nm)?;
    let (nz, na, nb, nw) = (zen.len(), az.len(), bands.len(), dome.wavelength_nm.len());
    let mut radiance = Vec::with_capacity(nz * na * nb);
    let mut dop = Vec::with_capacity(nz * na * nb);
    let mut l = vec![0.0; nw];
    let mut lp = vec![0.0; nw];
    for iz in 0..nz {
        for ia in 0..na {
            for w in 0..nw {
                let i = dome.index(w, iz, ia);
                l[w] = dome.radiance_w_m2_sr_um[i];
                lp[w] = dome.radiance_w_m2_sr_um[i] * dome.dop[i];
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
    let d = chimes_renderer::SkyDome::new(&zen, na, nb, radiance)
        .and_then(|d| d.with_dop(dop))
        .map_err(|e| ChimesError::invalid("sky dome", e.to_string()))?;
    Ok(d)
}
