//! Downwelling sky radiance at the ground as atmosphere sources give it ([`SkyRadiance`]): checks, the
//! hemispherical (cosine) integral that must equal the source's diffuse irradiance, and resampling onto the
//! zenith × azimuth grid of the renderer's sky dome (paper section 5.1).
//!
//! Grid convention (that of `chimes_renderer::SkyDome`): zenith cell centres increase within [0, 90]; a
//! cell's zenith edges are the midpoints between centres, the first edge 0°, the last 90°; azimuths are the
//! directions the light comes from, clockwise from north, and cover the full circle periodically.
use super::SkyRadiance;
use crate::error::{ChimesError, Result};
use std::f64::consts::PI;

impl From<crate::atmosphere::sky::SkyDome> for SkyRadiance {
    fn from(d: crate::atmosphere::sky::SkyDome) -> Self {
        Self {
            wavelength_nm: d.wavelength_nm,
            zenith_deg: d.zenith_deg,
            azimuth_deg: d.azimuth_deg,
            radiance_w_m2_sr_um: d.radiance_w_m2_sr_um,
            dop: Some(d.dop),
        }
    }
}

impl SkyRadiance {
    /// Index into the flat arrays: wavelength `w`, zenith `iz`, azimuth `ia`.
    pub fn index(&self, w: usize, iz: usize, ia: usize) -> usize {
        (w * self.zenith_deg.len() + iz) * self.azimuth_deg.len() + ia
    }

    /// Check shapes, the grid and the values (finite, radiance ≥ 0, degree of polarisation in 0..1).
    pub fn validate(&self) -> Result<()> {
        let (nw, nz, na) = (
            self.wavelength_nm.len(),
            self.zenith_deg.len(),
            self.azimuth_deg.len(),
        );
        if nw == 0 || nz == 0 || na == 0 {
            return Err(ChimesError::invalid(
                "sky radiance",
                format!("needs wavelengths, zeniths and azimuths (got {nw}, {nz}, {na})"),
            ));
        }
        if self.radiance_w_m2_sr_um.len() != nw * nz * na {
            return Err(ChimesError::invalid(
                "sky radiance",
                format!(
                    "{} values for {nw} wavelengths × {nz} zeniths × {na} azimuths",
                    self.radiance_w_m2_sr_um.len()
                ),
            ));
        }
        if self.zenith_deg.windows(2).any(|w| !(w[1] > w[0]))
            || !(self.zenith_deg[0] >= 0.0 && self.zenith_deg[nz - 1] <= 90.0)
        {
            return Err(ChimesError::invalid(
                "sky zenith_deg",
                "must increase strictly within [0, 90] (directions above the horizon)",
            ));
        }
        if self.azimuth_deg.windows(2).any(|w| !(w[1] > w[0]))
            || !(self.azimuth_deg[na - 1] - self.azimuth_deg[0] < 360.0)
        {
            return Err(ChimesError::invalid(
                "sky azimuth_deg",
                "must increase strictly and span less than 360°",
            ));
        }
        if self.wavelength_nm.windows(2).any(|w| !(w[1] > w[0])) {
            return Err(ChimesError::invalid(
                "sky wavelength_nm",
                "must increase strictly",
            ));
        }
        if let Some(i) = self
            .radiance_w_m2_sr_um
            .iter()
            .position(|l| !l.is_finite() || *l < 0.0)
        {
            return Err(ChimesError::invalid(
                "sky radiance",
                format!(
                    "value {} at index {i} is not finite and ≥ 0",
                    self.radiance_w_m2_sr_um[i]
                ),
            ));
        }
        if let Some(d) = &self.dop
            && (d.len() != self.radiance_w_m2_sr_um.len()
                || d.iter().any(|x| !(0.0..=1.0).contains(x)))
        {
            return Err(ChimesError::invalid(
                "sky dop",
                "needs one value in 0..1 per radiance value",
            ));
        }
        Ok(())
    }

    /// ∫ L cos θ dΩ over the upper hemisphere per wavelength, W m⁻² µm⁻¹: the diffuse downward irradiance of
    /// the sky, with the radiance constant over each cell (zenith edges as in the module documentation;
    /// each azimuth reaching halfway to its periodic neighbours, 360°/n on a uniform grid).
    pub fn diffuse_irradiance_w_m2_um(&self) -> Vec<f64> {
        let (nz, na) = (self.zenith_deg.len(), self.azimuth_deg.len());
        let ring = cell_cos_weights(&self.zenith_deg, 1);
        let width = azimuth_widths(&self.azimuth_deg);
        (0..self.wavelength_nm.len())
            .map(|w| {
                (0..nz)
                    .map(|iz| {
                        ring[iz]
                            * (0..na)
                                .map(|ia| {
                                    width[ia] * self.radiance_w_m2_sr_um[self.index(w, iz, ia)]
                                })
                                .sum::<f64>()
                    })
                    .sum()
            })
            .collect()
    }

    /// The radiance (and degree of polarisation) at the directions `zenith_deg` × `azimuth_deg`: linear in
    /// zenith angle (held constant beyond the first and last zenith given), linear and periodic in azimuth.
    pub fn resample(&self, zenith_deg: &[f64], azimuth_deg: &[f64]) -> Result<SkyRadiance> {
        self.validate()?;
        if zenith_deg == self.zenith_deg.as_slice() && azimuth_deg == self.azimuth_deg.as_slice() {
            return Ok(self.clone());
        }
        let zs: Vec<(usize, usize, f64)> = zenith_deg
            .iter()
            .map(|&z| bracket(&self.zenith_deg, z))
            .collect();
        let az: Vec<(usize, usize, f64)> = azimuth_deg
            .iter()
            .map(|&a| bracket_periodic(&self.azimuth_deg, a))
            .collect();
        let nw = self.wavelength_nm.len();
        let mut rad = Vec::with_capacity(nw * zs.len() * az.len());
        let mut dop = self
            .dop
            .as_ref()
            .map(|_| Vec::with_capacity(rad.capacity()));
        for w in 0..nw {
            for &(z0, z1, tz) in &zs {
                for &(a0, a1, ta) in &az {
                    let at = |v: &[f64]| {
                        let g = |iz, ia| v[self.index(w, iz, ia)];
                        (1.0 - tz) * ((1.0 - ta) * g(z0, a0) + ta * g(z0, a1))
                            + tz * ((1.0 - ta) * g(z1, a0) + ta * g(z1, a1))
                    };
                    rad.push(at(&self.radiance_w_m2_sr_um));
                    if let (Some(out), Some(d)) = (dop.as_mut(), self.dop.as_ref()) {
                        out.push(at(d).clamp(0.0, 1.0));
                    }
                }
            }
        }
        let out = SkyRadiance {
            wavelength_nm: self.wavelength_nm.clone(),
            zenith_deg: zenith_deg.to_vec(),
            azimuth_deg: azimuth_deg.to_vec(),
            radiance_w_m2_sr_um: rad,
            dop,
        };
        out.validate()?;
        Ok(out)
    }
}

/// A sky given at azimuths relative to the sun (`relative_deg`, 0 = towards the sun) on the absolute
/// azimuth grid (clockwise from north, sorted): `value(w, iz, j)` is the radiance at wavelength `w`, zenith
/// `iz`, relative azimuth `relative_deg[j]`. Relative azimuths all within [0, 180] (more than one) are
/// mirrored to the full circle: a plane-parallel sky is symmetric about the solar principal plane.
pub fn sky_from_relative_azimuths(
    wavelength_nm: Vec<f64>,
    zenith_deg: Vec<f64>,
    relative_deg: &[f64],
    sun_azimuth_deg: f64,
    value: impl Fn(usize, usize, usize) -> f64,
) -> Result<SkyRadiance> {
    let rel: Vec<f64> = relative_deg.iter().map(|r| r.rem_euclid(360.0)).collect();
    let mut cols: Vec<(f64, usize)> = rel.iter().enumerate().map(|(j, r)| (*r, j)).collect();
    if rel.len() > 1 && rel.iter().all(|r| *r <= 180.0 + 1e-9) {
        for (j, r) in rel.iter().enumerate() {
            let m = (360.0 - r).rem_euclid(360.0);
            if !cols
                .iter()
                .any(|c| (c.0 - m).abs() < 1e-9 || (c.0 - m).abs() > 360.0 - 1e-9)
            {
                cols.push((m, j));
            }
        }
    }
    let mut az: Vec<(f64, usize)> = cols
        .iter()
        .map(|(r, j)| ((sun_azimuth_deg + r).rem_euclid(360.0), *j))
        .collect();
    az.sort_by(|a, b| a.0.total_cmp(&b.0));
    if az.windows(2).any(|w| w[1].0 - w[0].0 < 1e-9) {
        return Err(ChimesError::invalid(
            "sky azimuth",
            "repeated azimuth (values equal modulo 360°)",
        ));
    }
    let (nw, nz) = (wavelength_nm.len(), zenith_deg.len());
    let mut rad = Vec::with_capacity(nw * nz * az.len());
    for w in 0..nw {
        for iz in 0..nz {
            for &(_, j) in &az {
                rad.push(value(w, iz, j));
            }
        }
    }
    let sky = SkyRadiance {
        wavelength_nm,
        zenith_deg,
        azimuth_deg: az.iter().map(|a| a.0).collect(),
        radiance_w_m2_sr_um: rad,
        dop: None,
    };
    sky.validate()?;
    Ok(sky)
}

/// The renderer's dome grid: zenith cell centres uniform in zenith angle within [0, 90) and azimuth
/// centres k·360°/n.
pub fn dome_grid(zenith_cells: usize, azimuth_cells: usize) -> (Vec<f64>, Vec<f64>) {
    let dz = 90.0 / zenith_cells as f64;
    let da = 360.0 / azimuth_cells as f64;
    (
        (0..zenith_cells).map(|i| (i as f64 + 0.5) * dz).collect(),
        (0..azimuth_cells).map(|k| k as f64 * da).collect(),
    )
}

/// ∫ cos θ dΩ of one cell in each zenith ring (edges at the midpoints, 0° and 90°; `n_azimuth` cells).
pub fn cell_cos_weights(zenith_deg: &[f64], n_azimuth: usize) -> Vec<f64> {
    let nz = zenith_deg.len();
    let edge = |i: usize| -> f64 {
        if i == 0 {
            0.0
        } else if i == nz {
            90.0
        } else {
            0.5 * (zenith_deg[i - 1] + zenith_deg[i])
        }
    };
    let dphi = 2.0 * PI / n_azimuth as f64;
    (0..nz)
        .map(|i| {
            let (a, b) = (edge(i).to_radians().cos(), edge(i + 1).to_radians().cos());
            0.5 * (a * a - b * b) * dphi
        })
        .collect()
}

/// Share of the full circle (fractions summing to 1) of each azimuth of an increasing grid spanning less
/// than 360°: from halfway to the previous azimuth to halfway to the next, periodically.
pub fn azimuth_widths(azimuth_deg: &[f64]) -> Vec<f64> {
    let n = azimuth_deg.len();
    if n == 1 {
        return vec![1.0];
    }
    (0..n)
        .map(|i| {
            let next = if i + 1 < n {
                azimuth_deg[i + 1] - azimuth_deg[i]
            } else {
                azimuth_deg[0] + 360.0 - azimuth_deg[i]
            };
            let prev = if i > 0 {
                azimuth_deg[i] - azimuth_deg[i - 1]
            } else {
                azimuth_deg[0] + 360.0 - azimuth_deg[n - 1]
            };
            0.5 * (next + prev) / 360.0
        })
        .collect()
}

/// Neighbours and weight of `x` in the increasing `grid`, held constant beyond its ends.
fn bracket(grid: &[f64], x: f64) -> (usize, usize, f64) {
    let n = grid.len();
    if n == 1 || x <= grid[0] {
        return (0, 0, 0.0);
    }
    if x >= grid[n - 1] {
        return (n - 1, n - 1, 0.0);
    }
    let k = grid.partition_point(|g| *g <= x).clamp(1, n - 1);
    (k - 1, k, (x - grid[k - 1]) / (grid[k] - grid[k - 1]))
}

/// Neighbours and weight of azimuth `a` on the periodic increasing `grid` (degrees).
fn bracket_periodic(grid: &[f64], a: f64) -> (usize, usize, f64) {
    let n = grid.len();
    if n == 1 {
        return (0, 0, 0.0);
    }
    let base = grid[0];
    let x = (a - base).rem_euclid(360.0);
    let rel = |i: usize| grid[i] - base;
    if x >= rel(n - 1) {
        let span = 360.0 - rel(n - 1);
        return (n - 1, 0, (x - rel(n - 1)) / span);
    }
    let k = grid.partition_point(|g| g - base <= x).clamp(1, n - 1);
    (k - 1, k, (x - rel(k - 1)) / (rel(k) - rel(k - 1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dome(zen: Vec<f64>, az: Vec<f64>, f: impl Fn(f64, f64) -> f64) -> SkyRadiance {
        let mut r = Vec::new();
        for &z in &zen {
            for &a in &az {
                r.push(f(z, a));
            }
        }
        SkyRadiance {
            wavelength_nm: vec![550.0],
            zenith_deg: zen,
            azimuth_deg: az,
            radiance_w_m2_sr_um: r,
            dop: None,
        }
    }

    #[test]
    fn isotropic_sky_integrates_to_pi_l() {
        let (z, a) = dome_grid(9, 24);
        let d = dome(z, a, |_, _| 2.0);
        let e = d.diffuse_irradiance_w_m2_um()[0];
        assert!((e - 2.0 * PI).abs() < 1e-12, "{e}");
        let d = dome(vec![3.0, 40.0, 70.0], vec![10.0, 20.0, 200.0], |_, _| 2.0);
        let e = d.diffuse_irradiance_w_m2_um()[0];
        assert!((e - 2.0 * PI).abs() < 1e-12, "non-uniform grid: {e}");
    }

    #[test]
    fn linear_in_cos_zenith_sky_integrates_exactly_on_fine_cells() {
        // L = a + b cos θ: ∫ L cos θ dΩ = π a + 2π b / 3; midpoint cells converge as O(h²).
        let zen: Vec<f64> = (0..90).map(|i| 0.5 + i as f64).collect();
        let d = dome(zen, vec![0.0, 90.0, 180.0, 270.0], |z, _| {
            1.0 + 3.0 * z.to_radians().cos()
        });
        let e = d.diffuse_irradiance_w_m2_um()[0];
        let want = PI + 2.0 * PI;
        assert!((e / want - 1.0).abs() < 1e-4, "{e} vs {want}");
    }

    #[test]
    fn resampling_reproduces_a_field_linear_in_zenith_and_azimuth() {
        // L = 1 + z/90 + 0.5 cos(a): linear in z exactly; cos(a) sampled every 10° → error ≤ 0.5·(1−cos 5°).
        let zen: Vec<f64> = (0..=17).map(|i| 2.5 + 5.0 * i as f64).collect();
        let az: Vec<f64> = (0..36).map(|k| 10.0 * k as f64).collect();
        let f = |z: f64, a: f64| 1.0 + z / 90.0 + 0.5 * a.to_radians().cos();
        let d = dome(zen, az, f);
        let (tz, ta) = (vec![7.0, 33.3, 81.0], vec![5.0, 123.0, 355.0]);
        let r = d.resample(&tz, &ta).unwrap();
        for (i, &z) in tz.iter().enumerate() {
            for (j, &a) in ta.iter().enumerate() {
                let got = r.radiance_w_m2_sr_um[i * 3 + j];
                assert!((got - f(z, a)).abs() < 0.5 * (1.0 - 5f64.to_radians().cos()) + 1e-12);
            }
        }
    }

    #[test]
    fn bad_grids_are_refused() {
        let d = dome(vec![10.0, 5.0], vec![0.0], |_, _| 1.0);
        assert!(d.validate().is_err());
        let d = dome(vec![10.0], vec![0.0, 360.0], |_, _| 1.0);
        assert!(d.validate().is_err());
        let mut d = dome(vec![10.0], vec![0.0], |_, _| 1.0);
        d.radiance_w_m2_sr_um[0] = f64::NAN;
        assert!(d.validate().is_err());
    }
}
