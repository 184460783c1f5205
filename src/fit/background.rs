//! The scene-mean background of a small panel (paper eq. 13 with ρ̄ = the scene's mean reflectance).
//!
//! The scene mean is known as a band radiance L̄ (the mean of the ENVI cube the panel ROI comes from, or a
//! given spectrum). At every evaluation it is turned into a reflectance under the current atmosphere by
//! inverting the homogeneous-ground radiance of eq. 11, L(ρ) = Lp + A ρ / (1 − s ρ), band by band: the
//! band-effective Lp, A and s follow exactly from the band-convolved eq. 11 radiance at ρ = 0, ½ and 1 (the
//! three-albedo recipe), then ρ̄ = (L̄ − Lp) / (A + s (L̄ − Lp)). Reflectance is smooth in wavelength where
//! radiance is not, so ρ̄ of the usable bands (transmitting, finite, not excluded) is interpolated linearly
//! onto the atmosphere's fine grid (constant beyond the first/last usable band) and used in eq. 13.
use super::forward::BandProjection;
use crate::atmosphere::AtmosphereSpectrum;
use crate::error::{ChimesError, Result};

/// Bands whose transmitted term A/(1 − s) is below this fraction of its maximum are left out of the
/// inversion (saturated absorption bands, where L̄ − Lp is noise).
pub const MIN_TRANSMITTED_FRACTION: f64 = 0.05;

/// Scene-mean band radiance and which bands may be inverted.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneMeanBackground {
    /// Where the scene mean came from (for reports).
    pub source: String,
    /// Sensor band centres, nm.
    pub band_centres_nm: Vec<f64>,
    /// Scene-mean radiance per sensor band, W m⁻² sr⁻¹ µm⁻¹.
    pub band_radiance_w_m2_sr_um: Vec<f64>,
    /// Bands allowed in the inversion (finite scene mean, not in `bands_exclude`).
    pub usable: Vec<bool>,
}

impl SceneMeanBackground {
    /// Build from the scene-mean radiance per sensor band; non-finite or negative values and bands whose
    /// centre lies in one of `exclude_nm` are not inverted.
    pub fn new(
        source: String,
        band_centres_nm: Vec<f64>,
        band_radiance_w_m2_sr_um: Vec<f64>,
        exclude_nm: &[[f64; 2]],
    ) -> Result<Self> {
        if band_centres_nm.len() != band_radiance_w_m2_sr_um.len() {
            return Err(ChimesError::invalid(
                format!("scene mean {source}"),
                format!(
                    "{} values for {} sensor bands",
                    band_radiance_w_m2_sr_um.len(),
                    band_centres_nm.len()
                ),
            ));
        }
        let usable: Vec<bool> = band_centres_nm
            .iter()
            .zip(&band_radiance_w_m2_sr_um)
            .map(|(c, l)| {
                l.is_finite() && *l >= 0.0 && !exclude_nm.iter().any(|[a, b]| c >= a && c <= b)
            })
            .collect();
        if !usable.iter().any(|u| *u) {
            return Err(ChimesError::invalid(
                format!("scene mean {source}"),
                "no band with a finite, non-negative scene-mean radiance",
            ));
        }
        Ok(Self {
            source,
            band_centres_nm,
            band_radiance_w_m2_sr_um,
            usable,
        })
    }

    /// Scene-mean reflectance per sensor band under `atm` (`None` for bands not inverted).
    pub fn band_reflectance(
        &self,
        atm: &AtmosphereSpectrum,
        bands: &dyn BandProjection,
    ) -> Result<Vec<Option<f64>>> {
        let (n, nb) = (atm.len(), bands.n_bands());
        if nb != self.band_radiance_w_m2_sr_um.len() || bands.n_fine() != n {
            return Err(ChimesError::Numerical(format!(
                "scene mean has {} bands, the sensor {nb}",
                self.band_radiance_w_m2_sr_um.len()
            )));
        }
        let mut fine = vec![0.0; n];
        let mut at = |rho: f64| {
            for (i, f) in fine.iter_mut().enumerate() {
                *f = atm.radiance_lambertian_at(i, rho);
            }
            let mut b = vec![0.0; nb];
            bands.project(&fine, &mut b);
            b
        };
        let (l0, lh, l1) = (at(0.0), at(0.5), at(1.0));
        let d1: Vec<f64> = l1.iter().zip(&l0).map(|(a, b)| a - b).collect();
        let d1_max = d1
            .iter()
            .filter(|v| v.is_finite())
            .fold(0.0f64, |a, v| a.max(*v));
        Ok((0..nb)
            .map(|b| {
                let dh = lh[b] - l0[b];
                if !self.usable[b]
                    || !(d1[b] > MIN_TRANSMITTED_FRACTION * d1_max)
                    || !(dh > 0.0 && dh < d1[b])
                {
                    return None;
                }
                // L(½) − L(0) = A/(2 − s), L(1) − L(0) = A/(1 − s)
                let s = ((d1[b] - 2.0 * dh) / (d1[b] - dh)).clamp(0.0, 0.999);
                let a = d1[b] * (1.0 - s);
                let y = self.band_radiance_w_m2_sr_um[b] - l0[b];
                let rho = y / (a + s * y);
                rho.is_finite().then(|| rho.clamp(0.0, 1.0))
            })
            .collect())
    }

    /// Scene-mean reflectance on the fine grid of `atm` (linear between usable band centres), into `out`.
    pub fn fine_reflectance_into(
        &self,
        atm: &AtmosphereSpectrum,
        bands: &dyn BandProjection,
        out: &mut [f64],
    ) -> Result<()> {
        let per_band = self.band_reflectance(atm, bands)?;
        let nodes: Vec<(f64, f64)> = self
            .band_centres_nm
            .iter()
            .zip(&per_band)
            .filter_map(|(c, r)| r.map(|r| (*c, r)))
            .collect();
        let (Some(first), Some(last)) = (nodes.first(), nodes.last()) else {
            return Err(ChimesError::Numerical(format!(
                "scene mean {}: no band could be inverted to a reflectance (atmosphere opaque in every usable band)",
                self.source
            )));
        };
        for (o, &l) in out.iter_mut().zip(&atm.wavelength_nm) {
            *o = if l <= first.0 {
                first.1
            } else if l >= last.0 {
                last.1
            } else {
                let k = nodes.partition_point(|(c, _)| *c <= l);
                let ((c0, r0), (c1, r1)) = (nodes[k - 1], nodes[k]);
                if c1 > c0 {
                    r0 + (r1 - r0) * (l - c0) / (c1 - c0)
                } else {
                    r0
                }
            };
        }
        Ok(())
    }
}
