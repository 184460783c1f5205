//! Emitters: the sun as a directional source with its angular disc (paper section 5.1) and the sky dome, an
//! environment map of downwelling sky radiance on a zenith × azimuth grid, importance sampled per cell.
//!
//! Direction convention: unit vector towards the emitter in the scene frame (x east, y north, z up);
//! azimuth is measured clockwise from north, so a direction at zenith θ and azimuth φ is
//! (sinθ sinφ, sinθ cosφ, cosθ).
use crate::RenderError;
use crate::sampling::{Distribution1D, Frame, uniform_cone};
use glam::DVec3;
use std::f64::consts::PI;

/// Mean angular radius of the solar disc, degrees.
pub const SUN_ANGULAR_RADIUS_DEG: f64 = 0.2666;

/// Direction towards a point of the sky at zenith angle `zenith_deg` and azimuth `azimuth_deg`.
pub fn direction_from_angles(zenith_deg: f64, azimuth_deg: f64) -> DVec3 {
    let (t, p) = (zenith_deg.to_radians(), azimuth_deg.to_radians());
    DVec3::new(t.sin() * p.sin(), t.sin() * p.cos(), t.cos())
}

/// The sun: a uniform disc of half-angle `SUN_ANGULAR_RADIUS_DEG` around `direction`.
#[derive(Debug, Clone)]
pub struct Sun {
    /// Unit vector towards the sun's centre.
    pub direction: DVec3,
    /// Cosine of the disc's angular radius.
    pub cos_max: f64,
    /// Irradiance at the ground on a plane normal to the beam, per band, W m⁻² µm⁻¹
    /// (exo-atmospheric irradiance × direct transmittance sun → ground, gas included).
    pub irradiance_normal: Vec<f64>,
    frame: Frame,
}

impl Sun {
    /// A sun at the given zenith/azimuth with a beam irradiance per band.
    pub fn new(
        zenith_deg: f64,
        azimuth_deg: f64,
        irradiance_normal: Vec<f64>,
    ) -> Result<Self, RenderError> {
        if !(0.0..90.0).contains(&zenith_deg) {
            return Err(RenderError::invalid(
                "sun.zenith_deg",
                format!("{zenith_deg} must be in [0, 90)"),
            ));
        }
        if irradiance_normal.iter().any(|e| !e.is_finite() || *e < 0.0) {
            return Err(RenderError::invalid(
                "sun irradiance",
                "must be finite and ≥ 0",
            ));
        }
        let direction = direction_from_angles(zenith_deg, azimuth_deg);
        Ok(Self {
            direction,
            cos_max: SUN_ANGULAR_RADIUS_DEG.to_radians().cos(),
            irradiance_normal,
            frame: Frame::from_normal(direction),
        })
    }
    /// Solid angle of the disc, sr.
    pub fn solid_angle_sr(&self) -> f64 {
        2.0 * PI * (1.0 - self.cos_max)
    }
    /// Solid-angle pdf of [`Sun::sample`] (constant over the disc).
    pub fn pdf(&self) -> f64 {
        1.0 / self.solid_angle_sr()
    }
    /// Uniform direction on the disc.
    pub fn sample(&self, u1: f64, u2: f64) -> DVec3 {
        self.frame.to_world(uniform_cone(u1, u2, self.cos_max))
    }
    /// True when `dir` points into the disc.
    pub fn contains(&self, dir: DVec3) -> bool {
        dir.dot(self.direction) >= self.cos_max
    }
}

/// Sky radiance per band on cells uniform in azimuth and bounded in zenith by `zenith_edges_deg`.
#[derive(Debug, Clone)]
pub struct SkyDome {
    bands: usize,
    /// Cosines of the zenith cell edges, decreasing from cos(edge0) to cos(edgeN).
    mu_edges: Vec<f64>,
    n_azimuth: usize,
    /// Radiance per cell (zenith-major) and band, W m⁻² sr⁻¹ µm⁻¹.
    radiance: Vec<f64>,
    /// Degree of polarisation per cell and band, when known (section 5.1).
    dop: Option<Vec<f64>>,
    /// Its radiance-weighted band mean per cell.
    dop_cell: Vec<f64>,
    dist: Distribution1D,
}

impl SkyDome {
    /// A dome from cell radiances. `zenith_centres_deg` (increasing, within [0, 90]) give the zenith cells;
    /// their edges are the midpoints (first edge 0°, last 90°). `radiance` is `[zenith][azimuth][band]`,
    /// azimuth cells centred on `k · 360°/n_azimuth`.
    pub fn new(
        zenith_centres_deg: &[f64],
        n_azimuth: usize,
        bands: usize,
        radiance: Vec<f64>,
    ) -> Result<Self, RenderError> {
        let nz = zenith_centres_deg.len();
        if nz == 0 || n_azimuth == 0 || bands == 0 {
            return Err(RenderError::invalid(
                "sky",
                "needs at least one zenith, one azimuth and one band",
            ));
        }
        if radiance.len() != nz * n_azimuth * bands {
            return Err(RenderError::invalid(
                "sky.radiance",
                format!(
                    "{} values for {nz} zeniths × {n_azimuth} azimuths × {bands} bands",
                    radiance.len()
                ),
            ));
        }
        if zenith_centres_deg.windows(2).any(|w| w[1] <= w[0])
            || zenith_centres_deg[0] < 0.0
            || zenith_centres_deg[nz - 1] > 90.0
        {
            return Err(RenderError::invalid(
                "sky.zenith_deg",
                "must increase strictly within [0, 90]",
            ));
        }
        if radiance.iter().any(|l| !l.is_finite() || *l < 0.0) {
            return Err(RenderError::invalid(
                "sky.radiance",
                "must be finite and ≥ 0",
            ));
        }
        let mut edges = vec![0.0];
        edges.extend(zenith_centres_deg.windows(2).map(|w| 0.5 * (w[0] + w[1])));
        edges.push(90.0);
        let mu_edges = edges.iter().map(|e: &f64| e.to_radians().cos()).collect();
        let mut dome = Self {
            bands,
            mu_edges,
            n_azimuth,
            radiance,
            dop: None,
            dop_cell: Vec::new(),
            dist: Distribution1D::new(&[1.0]),
        };
        dome.rebuild_distribution();
        Ok(dome)
    }

    /// Attach the degree of polarisation per cell and band (`[zenith][azimuth][band]`, 0..1). The auxiliary
    /// layers report its radiance-weighted band mean per cell.
    pub fn with_dop(mut self, dop: Vec<f64>) -> Result<Self, RenderError> {
        if dop.len() != self.radiance.len() {
            return Err(RenderError::invalid(
                "sky.dop",
                format!(
                    "{} values for {} cells × bands",
                    dop.len(),
                    self.radiance.len()
                ),
            ));
        }
        if dop.iter().any(|d| !(0.0..=1.0).contains(d)) {
            return Err(RenderError::invalid("sky.dop", "must be within 0..1"));
        }
        self.dop = Some(dop);
        self.rebuild_distribution();
        Ok(self)
    }

    /// Degree of polarisation of a cell (0 when the dome carries none).
    #[inline]
    pub fn dop(&self, cell: usize) -> f64 {
        self.dop_cell.get(cell).copied().unwrap_or(0.0)
    }

    /// Degree of polarisation of a cell per band (`None` when the dome carries none).
    pub fn dop_bands(&self, cell: usize) -> Option<&[f64]> {
        self.dop
            .as_ref()
            .map(|d| &d[cell * self.bands..(cell + 1) * self.bands])
    }

    /// True when the dome carries a degree of polarisation.
    pub fn has_dop(&self) -> bool {
        self.dop.is_some()
    }

    /// Zenith cell edges, degrees (from 0 to 90), and the number of azimuth cells.
    pub fn grid(&self) -> (Vec<f64>, usize) {
        (
            self.mu_edges
                .iter()
                .map(|m| m.acos().to_degrees())
                .collect(),
            self.n_azimuth,
        )
    }

    /// An isotropic sky with the given radiance per band.
    pub fn isotropic(radiance: &[f64]) -> Result<Self, RenderError> {
        Self::new(&[45.0], 1, radiance.len(), radiance.to_vec())
    }

    fn cells(&self) -> usize {
        (self.mu_edges.len() - 1) * self.n_azimuth
    }
    fn dphi(&self) -> f64 {
        2.0 * PI / self.n_azimuth as f64
    }
    /// ∫ cosθ dω over a cell in ring `iz`.
    fn cell_cos_integral(&self, iz: usize) -> f64 {
        0.5 * (self.mu_edges[iz].powi(2) - self.mu_edges[iz + 1].powi(2)) * self.dphi()
    }

    fn rebuild_distribution(&mut self) {
        let w: Vec<f64> = (0..self.cells())
            .map(|c| {
                let iz = c / self.n_azimuth;
                let l = &self.radiance[c * self.bands..(c + 1) * self.bands];
                l.iter().sum::<f64>() / self.bands as f64 * self.cell_cos_integral(iz)
            })
            .collect();
        self.dist = Distribution1D::new(&w);
        let nb = self.bands;
        self.dop_cell = match &self.dop {
            None => Vec::new(),
            Some(dop) => (0..self.cells())
                .map(|c| {
                    let l = &self.radiance[c * nb..(c + 1) * nb];
                    let p = &dop[c * nb..(c + 1) * nb];
                    let sum: f64 = l.iter().sum();
                    if sum > 0.0 {
                        l.iter().zip(p).map(|(l, p)| l * p).sum::<f64>() / sum
                    } else {
                        p.iter().sum::<f64>() / nb as f64
                    }
                })
                .collect(),
        };
    }

    /// Number of bands.
    pub fn bands(&self) -> usize {
        self.bands
    }

    /// Irradiance on a horizontal plane, ∫ L cosθ dω per band (exact for piecewise-constant cells).
    pub fn horizontal_irradiance(&self) -> Vec<f64> {
        let mut e = vec![0.0; self.bands];
        for c in 0..self.cells() {
            let k = self.cell_cos_integral(c / self.n_azimuth);
            crate::spectrum::add_scaled(
                &mut e,
                k,
                &self.radiance[c * self.bands..(c + 1) * self.bands],
            );
        }
        e
    }

    /// Rescale each band so the horizontal irradiance equals `target` (bands with zero sky are left at 0).
    /// Returns the scale factors.
    pub fn normalise_to(&mut self, target: &[f64]) -> Vec<f64> {
        let e = self.horizontal_irradiance();
        let k: Vec<f64> = e
            .iter()
            .zip(target)
            .map(|(&e, &t)| if e > 0.0 { t / e } else { 0.0 })
            .collect();
        for c in 0..self.cells() {
            crate::spectrum::mul_assign(
                &mut self.radiance[c * self.bands..(c + 1) * self.bands],
                &k,
            );
        }
        self.rebuild_distribution();
        k
    }

    /// Add an isotropic radiance to every cell (the ground–atmosphere back-scattered light, taken as
    /// unpolarised: it dilutes the cell's degree of polarisation).
    pub fn add_isotropic(&mut self, radiance: &[f64]) {
        let nb = self.bands;
        for c in 0..self.cells() {
            if let Some(d) = self.dop.as_mut() {
                for b in 0..nb {
                    let own = self.radiance[c * nb + b];
                    if own + radiance[b] > 0.0 {
                        d[c * nb + b] *= own / (own + radiance[b]);
                    }
                }
            }
            crate::spectrum::add_scaled(
                &mut self.radiance[c * self.bands..(c + 1) * self.bands],
                1.0,
                radiance,
            );
        }
        self.rebuild_distribution();
    }

    /// Add `other · factor[b]` cell by cell (both domes on the same grid); the degree of polarisation is
    /// dropped, since the sum's is unknown.
    pub fn add_dome_scaled(&mut self, other: &SkyDome, factor: &[f64]) -> Result<(), RenderError> {
        if other.bands != self.bands
            || other.n_azimuth != self.n_azimuth
            || other.mu_edges != self.mu_edges
            || factor.len() != self.bands
        {
            return Err(RenderError::invalid(
                "sky",
                "domes to add need the same grid and band count",
            ));
        }
        let nb = self.bands;
        for (own, add) in self
            .radiance
            .chunks_exact_mut(nb)
            .zip(other.radiance.chunks_exact(nb))
        {
            for b in 0..nb {
                own[b] = (own[b] + add[b] * factor[b]).max(0.0);
            }
        }
        self.dop = None;
        self.dop_cell = vec![0.0; self.cells()];
        self.rebuild_distribution();
        Ok(())
    }

    /// Cell index of an upward direction (`dir.z > 0`).
    pub fn cell_of(&self, dir: DVec3) -> usize {
        let mu = dir.z.clamp(0.0, 1.0);
        let nz = self.mu_edges.len() - 1;
        let iz = self.mu_edges[1..].partition_point(|&m| m > mu).min(nz - 1);
        let mut phi = dir.x.atan2(dir.y);
        if phi < 0.0 {
            phi += 2.0 * PI;
        }
        // phi ≥ 0: the truncating cast is floor.
        let ia = ((phi / self.dphi() + 0.5) as usize) % self.n_azimuth;
        iz * self.n_azimuth + ia
    }

    /// True when every cell has the same spectrum (an isotropic dome).
    pub fn is_uniform(&self) -> bool {
        let (first, rest) = self.radiance.split_at(self.bands);
        rest.chunks(self.bands).all(|c| c == first)
    }

    /// Radiance of a cell per band.
    pub fn radiance(&self, cell: usize) -> &[f64] {
        &self.radiance[cell * self.bands..(cell + 1) * self.bands]
    }

    /// Radiance per band in direction `dir` (zero below the horizon).
    #[inline]
    pub fn radiance_towards(&self, dir: DVec3) -> Option<&[f64]> {
        (dir.z > 0.0).then(|| self.radiance(self.cell_of(dir)))
    }

    /// Solid-angle pdf of [`SkyDome::sample`] for an upward direction.
    pub fn pdf(&self, dir: DVec3) -> f64 {
        if dir.z <= 0.0 {
            return 0.0;
        }
        self.pdf_in_cell(self.cell_of(dir), dir.z)
    }

    /// [`SkyDome::pdf`] for a direction of zenith cosine `mu` known to lie in `cell`.
    #[inline]
    pub fn pdf_in_cell(&self, cell: usize, mu: f64) -> f64 {
        self.dist.pmf(cell) * mu / self.cell_cos_integral(cell / self.n_azimuth)
    }

    /// Sample a direction ∝ cell irradiance on a horizontal plane (band-mean L × ∫cosθ dω over the
    /// cell), with density ∝ cosθ within the cell: a horizontal Lambertian receiver sees no variance from the
    /// dome beyond its band-to-band shape differences. Returns (dir, cell, pdf).
    pub fn sample(&self, u: [f64; 3]) -> (DVec3, usize, f64) {
        let (c, p) = self.dist.sample(u[0]);
        let iz = c / self.n_azimuth;
        let ia = c % self.n_azimuth;
        let (m0, m1) = (self.mu_edges[iz + 1], self.mu_edges[iz]);
        let mu = (m0 * m0 + (m1 * m1 - m0 * m0) * u[1])
            .sqrt()
            .clamp(1e-6, 1.0);
        let (sin_p, cos_p) =
            crate::sampling::sin_cos_turns((ia as f64 - 0.5 + u[2]) / self.n_azimuth as f64);
        let s = (1.0 - mu * mu).max(0.0).sqrt();
        let dir = DVec3::new(s * sin_p, s * cos_p, mu);
        (dir, c, p * mu / self.cell_cos_integral(iz))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isotropic_irradiance_is_pi_l() {
        let d = SkyDome::isotropic(&[2.0, 3.0]).unwrap();
        let e = d.horizontal_irradiance();
        assert!((e[0] - 2.0 * PI).abs() < 1e-12 && (e[1] - 3.0 * PI).abs() < 1e-12);
    }

    #[test]
    fn sampled_directions_fall_in_their_cell_and_pdf_agrees() {
        let zen: Vec<f64> = (0..9).map(|i| 5.0 + 10.0 * i as f64).collect();
        let naz = 12;
        let rad: Vec<f64> = (0..zen.len() * naz).map(|c| 1.0 + (c % 7) as f64).collect();
        let d = SkyDome::new(&zen, naz, 1, rad).unwrap();
        for k in 0..500 {
            let u = [
                (k as f64 * 0.618) % 1.0,
                (k as f64 * 0.414) % 1.0,
                (k as f64 * 0.732) % 1.0,
            ];
            let (dir, c, p) = d.sample(u);
            assert_eq!(d.cell_of(dir), c);
            assert!((d.pdf(dir) - p).abs() < 1e-9 * p);
        }
    }

    #[test]
    fn normalise_hits_target() {
        let mut d = SkyDome::new(
            &[10.0, 40.0, 80.0],
            4,
            2,
            (0..24).map(|i| i as f64).collect(),
        )
        .unwrap();
        d.normalise_to(&[100.0, 50.0]);
        let e = d.horizontal_irradiance();
        assert!((e[0] - 100.0).abs() < 1e-9 && (e[1] - 50.0).abs() < 1e-9);
    }

    #[test]
    fn sun_samples_lie_in_disc() {
        let s = Sun::new(37.5, 199.88, vec![1.0]).unwrap();
        for k in 0..100 {
            let d = s.sample(k as f64 / 100.0, (k as f64 * 0.37) % 1.0);
            assert!(s.contains(d));
        }
        assert!((s.direction.z - 37.5f64.to_radians().cos()).abs() < 1e-12);
    }
}
