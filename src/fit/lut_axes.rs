//! Coordinates of the fit LUT: the map between the free parameters and the unit cube on whose uniform grid
//! the table is stored, chosen from the physics of the cloud slab (paper eq. 25).
//!
//! The panel radiance depends on the liquid water Cw and the thickness R almost only through the optical
//! depth δ = 3 Cw R / (2 ρw r), which a (Cw, R) box spans over decades; R itself only moves the slab top
//! (gas paths, layer split). So with Cw and R free the table axes are ln δ (fine) and the position of R
//! inside the box at that δ (coarse): every node lies inside the searched (Cw, R) box, and a (ln δ, R)
//! table needs far fewer nodes than a Cw × R grid, whose every R column re-tabulates the whole δ curve.
//! A free δ (`cloud.optical_depth`), or Cw with R fixed, gets a ln axis; every other parameter a linear one.
use super::identifiability::{CW, OPTICAL_DEPTH, THICKNESS};
use crate::atmosphere::config::optical_depth_eq25;
use serde::{Deserialize, Serialize};

/// How one table axis maps to its parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AxisScale {
    /// Uniform in the parameter.
    Linear,
    /// Uniform in ln of the parameter (needs a positive lower bound).
    Log,
}

/// The (Cw, R) pair tabulated as (ln δ, position of R within the box at that δ).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CloudDepthAxes {
    /// Index of Cw among the free parameters (its axis holds ln δ).
    pub cw: usize,
    /// Index of R (its axis holds the position of R in the box's R range at that δ).
    pub thickness: usize,
    /// δ per unit Cw·R (g m⁻³ · km), eq. 25 at the fixed effective radius.
    pub depth_per_cw_r: f64,
}

/// Parameters ↔ unit cube of a LUT.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LutCoords {
    /// Bounds of the free parameters.
    pub bounds: Vec<(f64, f64)>,
    /// Scale of each parameter's own axis (the (Cw, R) pair of `cloud_depth` excepted).
    pub scales: Vec<AxisScale>,
    /// Set when Cw and R are tabulated through δ.
    pub cloud_depth: Option<CloudDepthAxes>,
    /// Starting node counts of an adaptive table ([`super::lut::NodeRule::Adaptive`]).
    pub start: Vec<usize>,
}

impl LutCoords {
    /// Linear axes over `bounds` (the plain tensor grid).
    pub fn linear(bounds: &[(f64, f64)]) -> Self {
        Self {
            bounds: bounds.to_vec(),
            scales: vec![AxisScale::Linear; bounds.len()],
            cloud_depth: None,
            start: vec![3; bounds.len()],
        }
    }

    /// Physics-led axes for `names` over `bounds`; `reff_um` is the fixed effective radius, when the
    /// model knows it and it is not free.
    pub fn physical(names: &[String], bounds: &[(f64, f64)], reff_um: Option<f64>) -> Self {
        let mut c = Self::linear(bounds);
        let pos = |n: &str| names.iter().position(|x| x == n);
        let positive = |i: usize| bounds[i].0 > 0.0 && bounds[i].1 > bounds[i].0;
        for (i, n) in names.iter().enumerate() {
            if (n == OPTICAL_DEPTH || n == CW) && positive(i) {
                c.scales[i] = AxisScale::Log;
            }
        }
        // ln axes start with 5 nodes (δ spans decades); R at known δ starts linear (2 nodes): it only
        // moves the slab top; the midpoint criterion refines either where the radiance needs it
        for i in 0..names.len() {
            if c.scales[i] == AxisScale::Log {
                c.start[i] = 5;
            }
        }
        if let (Some(r), Some(_)) = (pos(THICKNESS), pos(OPTICAL_DEPTH)) {
            c.start[r] = 2;
        }
        if let (Some(cw), Some(r), Some(reff)) = (pos(CW), pos(THICKNESS), reff_um)
            && positive(cw)
            && positive(r)
            && reff > 0.0
        {
            c.cloud_depth = Some(CloudDepthAxes {
                cw,
                thickness: r,
                depth_per_cw_r: optical_depth_eq25(1.0, 1.0, reff),
            });
            c.start[cw] = 5;
            c.start[r] = 2;
        }
        c
    }

    /// Number of axes.
    pub fn dim(&self) -> usize {
        self.bounds.len()
    }

    /// One word per axis for reports (`ln δ`, `R in box`, `ln cloud.optical_depth`, `aerosol.aot550`).
    pub fn axis_names(&self, names: &[String]) -> Vec<String> {
        (0..self.dim())
            .map(|i| match self.cloud_depth {
                Some(cd) if i == cd.cw => "ln δ (eq. 25)".to_string(),
                Some(cd) if i == cd.thickness => format!("{} within the box at δ", names[i]),
                _ => match self.scales[i] {
                    AxisScale::Log => format!("ln {}", names[i]),
                    AxisScale::Linear => names[i].clone(),
                },
            })
            .collect()
    }

    fn to_unit_1(&self, i: usize, x: f64) -> f64 {
        let (lo, hi) = self.bounds[i];
        match self.scales[i] {
            AxisScale::Linear => (x - lo) / (hi - lo),
            AxisScale::Log => (x / lo).ln() / (hi / lo).ln(),
        }
    }

    fn from_unit_1(&self, i: usize, u: f64) -> f64 {
        let (lo, hi) = self.bounds[i];
        match self.scales[i] {
            AxisScale::Linear => lo + (hi - lo) * u,
            AxisScale::Log => lo * (hi / lo).powf(u),
        }
    }

    /// δ range of the box and the R range of the box at optical depth δ.
    fn depth_ranges(&self, cd: &CloudDepthAxes, delta: f64) -> ((f64, f64), (f64, f64)) {
        let (cw_lo, cw_hi) = self.bounds[cd.cw];
        let (r_lo, r_hi) = self.bounds[cd.thickness];
        let k = cd.depth_per_cw_r;
        let d = (k * cw_lo * r_lo, k * cw_hi * r_hi);
        let r = (r_lo.max(delta / (k * cw_hi)), r_hi.min(delta / (k * cw_lo)));
        (d, r)
    }

    /// Unit-cube coordinates of `p` (inside the bounds), written into `u`.
    pub fn to_unit(&self, p: &[f64], u: &mut [f64]) {
        for i in 0..self.dim() {
            u[i] = self.to_unit_1(i, p[i]);
        }
        if let Some(cd) = &self.cloud_depth {
            let delta = cd.depth_per_cw_r * p[cd.cw] * p[cd.thickness];
            let ((d_lo, d_hi), (r_lo, r_hi)) = self.depth_ranges(cd, delta);
            u[cd.cw] = (delta / d_lo).ln() / (d_hi / d_lo).ln();
            u[cd.thickness] = if r_hi > r_lo {
                (p[cd.thickness] - r_lo) / (r_hi - r_lo)
            } else {
                0.0
            };
        }
        for v in u.iter_mut().take(self.dim()) {
            *v = v.clamp(0.0, 1.0);
        }
    }

    /// Parameters at unit-cube coordinates `u` (the inverse of [`LutCoords::to_unit`]).
    pub fn from_unit(&self, u: &[f64]) -> Vec<f64> {
        let mut p: Vec<f64> = (0..self.dim()).map(|i| self.from_unit_1(i, u[i])).collect();
        if let Some(cd) = &self.cloud_depth {
            let (cw_lo, cw_hi) = self.bounds[cd.cw];
            let ((d_lo, d_hi), _) = self.depth_ranges(cd, 0.0);
            let delta = d_lo * (d_hi / d_lo).powf(u[cd.cw]);
            let (_, (r_lo, r_hi)) = self.depth_ranges(cd, delta);
            let r = r_lo + (r_hi - r_lo).max(0.0) * u[cd.thickness];
            p[cd.thickness] = r;
            // rounding at the box corners must not step outside the Cw bounds
            p[cd.cw] = (delta / (cd.depth_per_cw_r * r)).clamp(cw_lo, cw_hi);
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Vec<String> {
        vec![
            CW.to_string(),
            THICKNESS.to_string(),
            "aerosol.aot550".into(),
        ]
    }

    #[test]
    fn cloud_depth_round_trip_stays_in_the_box() {
        let b = [(0.01, 0.25), (0.001, 0.040), (0.0, 0.5)];
        let c = LutCoords::physical(&names(), &b, Some(8.33));
        assert!(c.cloud_depth.is_some());
        let mut u = [0.0; 3];
        for &(cw, r, a) in &[
            (0.22, 0.024, 0.1),
            (0.01, 0.001, 0.0),
            (0.25, 0.04, 0.5),
            (0.25, 0.001, 0.3),
            (0.01, 0.04, 0.2),
        ] {
            c.to_unit(&[cw, r, a], &mut u);
            let p = c.from_unit(&u);
            for (x, y) in p.iter().zip([cw, r, a]) {
                assert!(
                    (x - y).abs() <= 1e-9 * y.abs().max(1e-3),
                    "{p:?} vs {cw} {r} {a}"
                );
            }
        }
        // every node of a grid lies inside the box
        for i in 0..=8 {
            for j in 0..=4 {
                let p = c.from_unit(&[i as f64 / 8.0, j as f64 / 4.0, 0.5]);
                for (k, &(lo, hi)) in b.iter().enumerate() {
                    assert!(p[k] >= lo - 1e-12 && p[k] <= hi + 1e-12, "{p:?}");
                }
            }
        }
        // the δ axis is ln δ: equal steps are equal ratios of δ = 3 Cw R/(2 ρw r)
        let k = optical_depth_eq25(1.0, 1.0, 8.33);
        let d = |u0: f64| {
            let p = c.from_unit(&[u0, 0.5, 0.0]);
            k * p[0] * p[1]
        };
        assert!((d(0.5) / d(0.0) - d(1.0) / d(0.5)).abs() < 1e-9 * d(1.0) / d(0.5));
    }

    #[test]
    fn scales_follow_the_parameters() {
        let n = vec![OPTICAL_DEPTH.to_string(), THICKNESS.to_string()];
        let c = LutCoords::physical(&n, &[(0.05, 1.8), (0.005, 0.04)], Some(8.33));
        assert_eq!(c.scales, vec![AxisScale::Log, AxisScale::Linear]);
        assert!(c.cloud_depth.is_none());
        // a zero lower bound keeps the axis linear
        let c = LutCoords::physical(
            &names(),
            &[(0.0, 0.25), (0.001, 0.04), (0.0, 0.5)],
            Some(8.33),
        );
        assert!(c.cloud_depth.is_none() && c.scales[0] == AxisScale::Linear);
    }
}
