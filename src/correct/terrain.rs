//! Terrain illumination in the inversion (paper section 3.1; the terms ATCOR-type codes add over rugged
//! terrain): with a DEM, a pixel's irradiance is not the flat-ground Eg(0)/(1 − sρ̄) of eq. 11 but
//!
//!   E_t / Eg(0) = K = g·V cos i / μs + (1 − g)·F_L + (F·s ρ̄ + (1 − F)·ρn) / (1 − s ρ̄),
//!
//! with g = E_dir/Eg(0) the band's direct fraction, V cos i the cast-shadow × local-incidence factor, F the
//! sky-view factor, F_L its sky-radiance-weighted form (the anisotropic dome's share on the local surface), ρ̄ the scene-mean reflectance that feeds the ground–atmosphere back-scatter (an
//! isotropic sky seen through F) and ρn the reflectance of the terrain seen through 1 − F, lit like flat
//! ground. Flat open ground gives K = 1/(1 − sρ̄). The at-sensor radiance is then
//!
//!   L = Lp + a_dir ρt K + a_dif U,   U = ρt K (no adjacency) or ρb/(1 − s ρb) (BOAEM/TIAEM, eq. 13),
//!
//! which is what the renderer computes for a Lambertian DEM scene (its auxiliary layers are V cos i and F),
//! and it is inverted for ρt pixel by pixel.
use crate::band_atmosphere::BandTerms;
use crate::error::{ChimesError, Result};

/// Per-pixel geometry and per-band direct fractions for the terrain-aware inversion.
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainIllumination {
    /// V·max(cos i, 0) per pixel (row-major).
    pub direct_factor: Vec<f64>,
    /// Sky-view factor F per pixel.
    pub sky_view: Vec<f64>,
    /// Dome-weighted sky factor F_L per pixel (= F for an isotropic sky).
    pub sky_factor: Vec<f64>,
    /// Cosine of the solar zenith angle μs.
    pub mu_sun: f64,
    /// Direct fraction g = ⟨E_dir⟩/⟨Eg(0)⟩ per band.
    pub direct_fraction: Vec<f64>,
}

impl TerrainIllumination {
    /// Flat open ground (V cos i = μs, F = 1): the inversion then differs from eq. 11 only in taking the
    /// back-scatter from the scene mean ρ̄ rather than from the pixel itself.
    pub fn flat(pixels: usize, mu_sun: f64, direct_fraction: Vec<f64>) -> Self {
        Self {
            direct_factor: vec![mu_sun; pixels],
            sky_view: vec![1.0; pixels],
            sky_factor: vec![1.0; pixels],
            mu_sun,
            direct_fraction,
        }
    }

    /// Check sizes and ranges against an image of `pixels` and `bands`.
    pub fn validate(&self, pixels: usize, bands: usize) -> Result<()> {
        if self.direct_factor.len() != pixels
            || self.sky_view.len() != pixels
            || self.sky_factor.len() != pixels
        {
            return Err(ChimesError::invalid(
                "terrain illumination",
                format!(
                    "{} / {} values for {pixels} pixels",
                    self.direct_factor.len(),
                    self.sky_view.len()
                ),
            ));
        }
        if self.direct_fraction.len() != bands {
            return Err(ChimesError::invalid(
                "terrain illumination",
                format!(
                    "{} direct fractions for {bands} bands",
                    self.direct_fraction.len()
                ),
            ));
        }
        if !(self.mu_sun > 0.0 && self.mu_sun <= 1.0) {
            return Err(ChimesError::invalid(
                "terrain illumination",
                "the sun must be above the horizon",
            ));
        }
        Ok(())
    }

    /// Irradiance factor K of pixel `p` in band `b` (see the module doc).
    #[inline]
    pub fn factor(&self, b: usize, p: usize, s: f64, rho_mean: f64, rho_terrain: f64) -> f64 {
        let g = self.direct_fraction[b];
        let f = self.sky_view[p];
        g * self.direct_factor[p] / self.mu_sun
            + (1.0 - g) * self.sky_factor[p]
            + (f * s * rho_mean + (1.0 - f) * rho_terrain) / (1.0 - s * rho_mean)
    }
}

/// The forward model of the module doc: radiance of a target ρt with irradiance factor `k` and, for the
/// adjacency term, either the target itself (`background = None`) or a background ρb.
pub fn radiance(t: &BandTerms, rho_target: f64, k: f64, background: Option<f64>) -> f64 {
    match background {
        None => t.lp + (t.a_dir + t.a_dif) * rho_target * k,
        Some(rb) => t.lp + t.a_dir * rho_target * k + t.a_dif * rb / (1.0 - t.s * rb),
    }
}

/// Inverse of [`radiance`] for ρt; NaN when the band carries no signal.
pub fn invert(t: &BandTerms, radiance: f64, k: f64, background: Option<f64>) -> f64 {
    match background {
        None => {
            let a = (t.a_dir + t.a_dif) * k;
            if a > 0.0 {
                (radiance - t.lp) / a
            } else {
                f64::NAN
            }
        }
        Some(rb) => {
            let a = t.a_dir * k;
            if a > 0.0 {
                (radiance - t.lp - t.a_dif * rb / (1.0 - t.s * rb)) / a
            } else {
                f64::NAN
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: BandTerms = BandTerms {
        lp: 20.0,
        a_dir: 300.0,
        a_dif: 30.0,
        s: 0.15,
    };

    #[test]
    fn flat_open_ground_is_eq11_and_eq13() {
        let ill = TerrainIllumination::flat(1, 0.8, vec![0.7]);
        for rho in [0.02, 0.3, 0.99] {
            let k = ill.factor(0, 0, T.s, rho, rho);
            assert!((radiance(&T, rho, k, None) - T.radiance(rho, rho)).abs() < 1e-10);
            assert!((radiance(&T, rho, k, Some(rho)) - T.radiance(rho, rho)).abs() < 1e-10);
            let rb = 0.2;
            let k = ill.factor(0, 0, T.s, rb, rb);
            assert!((radiance(&T, rho, k, Some(rb)) - T.radiance(rho, rb)).abs() < 1e-10);
        }
    }

    #[test]
    fn inversion_round_trips_in_shadow_and_on_slopes() {
        let ill = TerrainIllumination {
            direct_factor: vec![0.0, 0.95, 0.4],
            sky_view: vec![0.7, 0.9, 1.0],
            sky_factor: vec![0.6, 0.95, 1.0],
            mu_sun: 0.6,
            direct_fraction: vec![0.8],
        };
        for p in 0..3 {
            for bg in [None, Some(0.25)] {
                let k = ill.factor(0, p, T.s, 0.2, 0.3);
                let l = radiance(&T, 0.4, k, bg);
                assert!((invert(&T, l, k, bg) - 0.4).abs() < 1e-12);
            }
        }
        // A cast shadow keeps only the diffuse part: much darker than the sunlit pixel.
        let dark = ill.factor(0, 0, T.s, 0.2, 0.3);
        let lit = ill.factor(0, 1, T.s, 0.2, 0.3);
        assert!(dark < 0.3 * lit);
    }
}
