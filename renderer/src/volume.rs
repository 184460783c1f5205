//! The `volumetric` reference mode (paper section 5.2): the air between the ground and the sensor is a
//! homogeneous slab that absorbs and scatters with a Henyey–Greenstein phase function. Camera paths are
//! traced through it with free-flight sampling; at each scattering event the sun (attenuated to the event's
//! height) and the sky dome are sampled, and the path continues by phase-function sampling until it leaves
//! the slab or reaches a surface, which is then shaded with the surface integrator (the downwelling light at
//! the ground stays that of the 1-D model). Path radiance, diffuse transmittance and the adjacency effect
//! all come out of the scattering — nothing of eqs. 11–23 is used — so it checks the fast models.
//!
//! What is modelled where: the sensor looks down, so all path radiance comes from the column between the
//! ground and the sensor, which this mode scatters explicitly (orders up to `max_scatter_orders`); the 1-D
//! model supplies only the illumination entering the column — the solar beam at its top and, as the sky at
//! its top, the model's downwelling sky *at the sensor level* ([`SlabSky`]: black ground plus the
//! ground-coupled increment for the scene's mean albedo, so it holds the light of the air above the sensor
//! only) — and the irradiance of the ground. The column's optics (`chimes::scene::atmosphere::slab`) hold
//! the part of a cloud below the sensor with its Mie ω and g (a cloud inside the column treated with the
//! aerosol/Rayleigh g once made this mode ~26 % too bright at 414 nm). Agreement on a flat homogeneous ground
//! with eq. 11 (`tests/render_volumetric_flat.rs`, cloud below the sensor, ρ = 0.3, 256 spp): +0.3…+0.5 %
//! ± 0.2 % at 414–800 nm; the estimate is unbiased in spp (error ∝ 1/√spp).
//!
//! History of that residual: lit at the top with the ground-level sky, which already holds the column's own
//! diffuse light (above all the forward-scattered sun of a cloud below the sensor), the slab gave
//! +2.5 % (414 nm) to +1.8 % (800 nm). What remains likely comes from the ground–atmosphere coupling: the
//! ground is lit with the 1-D irradiance, which holds sρ̄E/(1 − sρ̄) for the whole atmosphere, and the slab
//! back-scatters ground light once more; and from the homogeneous slab standing in for a layered column.
//! Without an embedded `config` source (imported or LUT atmospheres) the top falls back to the scene's sky.
//!
//! Spectral free-flight: one distance is sampled per event with a reference extinction σ̄ (band mean) and
//! every band is weighted by σ_s,b e^{−σ_t,b t} / (σ̄ e^{−σ̄ t}) (or e^{−σ_t,b d}/e^{−σ̄ d} when passing through).
use crate::RenderError;
use crate::accel::offset_origin;
use crate::integrator::{PathSettings, RayCounts, Scratch};
use crate::phase::{hg, sample_hg};
use crate::sampling::power_heuristic;
use crate::scene::Scene;
use crate::sky::SkyDome;
use glam::DVec3;
use rand::RngExt;
use rand_xoshiro::Xoshiro256PlusPlus;

/// Optical properties of the air column below the sensor, per band.
#[derive(Debug, Clone)]
pub struct SlabInput {
    /// Extinction coefficient σ_t, 1/m (absorption by gases included).
    pub extinction_per_m: Vec<f64>,
    /// Single-scattering albedo σ_s/σ_t.
    pub single_scattering_albedo: Vec<f64>,
    /// HG asymmetry parameter g.
    pub asymmetry: Vec<f64>,
    /// Solar beam irradiance at the slab top on a plane normal to the sun, W m⁻² µm⁻¹.
    pub sun_irradiance_top: Vec<f64>,
    /// The downwelling sky at the slab top (the sensor level) from the 1-D model, without the slab's own
    /// diffuse light; `None` lights the top with the scene's ground-level sky (which holds that light too,
    /// so the column's path radiance comes out a few per cent high).
    pub sky_top: Option<SlabSky>,
}

/// The sky at the slab top for a Lambertian ground of albedo ρ and spherical albedo s is
/// `black + white_minus_black · (1 − s)ρ/(1 − sρ)` (exact in 1-D); the scene uses its mean albedo.
#[derive(Debug, Clone)]
pub struct SlabSky {
    /// Black ground.
    pub black: SkyDome,
    /// White ground minus black ground.
    pub white_minus_black: SkyDome,
}

/// The slab as used while rendering.
#[derive(Debug, Clone)]
pub struct Slab {
    pub top_z: f64,
    pub input: SlabInput,
    /// The sky at the top for the scene's mean albedo, when `input.sky_top` is given.
    sky: Option<SkyDome>,
    sigma_ref: f64,
    g_ref: f64,
}

impl Slab {
    /// The slab below a sensor at `top_z`; `mean_albedo` and `spherical_albedo` (per band) weight the
    /// ground's share of the sky at the top.
    pub fn new(
        input: SlabInput,
        top_z: f64,
        bands: usize,
        mean_albedo: &[f64],
        spherical_albedo: &[f64],
    ) -> Result<Self, RenderError> {
        for (n, v) in [
            ("extinction_per_m", &input.extinction_per_m),
            ("single_scattering_albedo", &input.single_scattering_albedo),
            ("asymmetry", &input.asymmetry),
            ("sun_irradiance_top", &input.sun_irradiance_top),
        ] {
            if v.len() != bands || v.iter().any(|x| !x.is_finite()) {
                return Err(RenderError::invalid(
                    format!("slab.{n}"),
                    format!("needs {bands} finite values"),
                ));
            }
        }
        if input.extinction_per_m.iter().any(|&s| s < 0.0)
            || input
                .single_scattering_albedo
                .iter()
                .any(|w| !(0.0..=1.0).contains(w))
        {
            return Err(RenderError::invalid(
                "slab",
                "extinction must be ≥ 0 and single-scattering albedo in 0..1",
            ));
        }
        if input.asymmetry.iter().any(|g| !(-0.99..=0.99).contains(g)) {
            return Err(RenderError::invalid(
                "slab.asymmetry",
                "must be in [-0.99, 0.99]",
            ));
        }
        let sigma_ref = crate::spectrum::mean(&input.extinction_per_m).max(1e-12);
        let g_ref = crate::spectrum::mean(&input.asymmetry);
        let sky = match &input.sky_top {
            Some(t) => {
                if t.black.bands() != bands || mean_albedo.len() != bands {
                    return Err(RenderError::invalid(
                        "slab.sky_top",
                        format!("needs {bands} bands"),
                    ));
                }
                let f: Vec<f64> = (0..bands)
                    .map(|b| {
                        let (r, s) = (
                            mean_albedo[b],
                            spherical_albedo.get(b).copied().unwrap_or(0.0),
                        );
                        (1.0 - s) * r / (1.0 - s * r)
                    })
                    .collect();
                let mut d = t.black.clone();
                d.add_dome_scaled(&t.white_minus_black, &f)?;
                Some(d)
            }
            None => None,
        };
        Ok(Self {
            top_z,
            input,
            sky,
            sigma_ref,
            g_ref,
        })
    }

    /// Distance from z along dir to the slab top (∞ for rays that do not rise).
    fn distance_to_top(&self, p: DVec3, dir: DVec3) -> f64 {
        if dir.z > 1e-12 {
            ((self.top_z - p.z) / dir.z).max(0.0)
        } else {
            f64::INFINITY
        }
    }
}

impl Scene {
    /// Add to `acc` the at-sensor radiance of a camera ray (origin at the sensor, inside the slab's top)
    /// traced through the scattering slab.
    #[allow(clippy::too_many_arguments)]
    pub fn trace_volumetric(
        &self,
        slab: &Slab,
        mut origin: DVec3,
        mut dir: DVec3,
        max_orders: u32,
        settings: &PathSettings,
        rng: &mut Xoshiro256PlusPlus,
        scratch: &mut Scratch,
        acc: &mut [f64],
        counts: &mut RayCounts,
    ) {
        let s = &slab.input;
        let sky = slab.sky.as_ref().unwrap_or(&self.sky);
        scratch.throughput.fill(1.0);
        let mut orders = 0u32;
        loop {
            let hit = self.accel.closest(origin, dir, f64::INFINITY);
            counts.bounce += 1;
            let seg = match &hit {
                Some(h) => h.t,
                None if dir.z < -1e-12 => (origin.z / -dir.z).max(0.0),
                None => slab.distance_to_top(origin, dir),
            };
            let t = -(1.0 - rng.random::<f64>()).ln() / slab.sigma_ref;
            if t >= seg {
                // No scattering before the surface (or before leaving the slab).
                if seg.is_finite() {
                    let k = (slab.sigma_ref * seg).exp();
                    for (tt, &st) in scratch.throughput.iter_mut().zip(&s.extinction_per_m) {
                        *tt *= (-st * seg).exp() * k;
                    }
                }
                match hit {
                    Some(h) => self.shade_surface(
                        h, dir, true, settings, rng, scratch, acc, counts, None, None, None,
                    ),
                    None => {
                        if dir.z > 0.0 {
                            // Escaped upwards: the sky dome above the slab (phase-sampled, MIS vs sky NEE).
                            if orders > 0 {
                                let cell = sky.cell_of(dir);
                                // The pdf of the phase strategy was folded in the throughput; its MIS weight
                                // uses the phase pdf of the last event, stored in scratch.sample[0].
                                let w = power_heuristic(scratch.sample[0], sky.pdf(dir));
                                crate::spectrum::add_product(
                                    acc,
                                    Some(&scratch.throughput),
                                    sky.radiance(cell),
                                    w,
                                );
                            }
                        } else {
                            crate::spectrum::add_product(
                                acc,
                                Some(&scratch.throughput),
                                &self.outside_radiance,
                                1.0,
                            );
                        }
                    }
                }
                return;
            }
            // A scattering event at distance t.
            orders += 1;
            if orders > max_orders {
                return;
            }
            let p = origin + dir * t;
            let k = (slab.sigma_ref * t).exp() / slab.sigma_ref;
            for b in 0..self.bands {
                let st = s.extinction_per_m[b];
                scratch.throughput[b] *= s.single_scattering_albedo[b] * st * (-st * t).exp() * k;
            }
            // Sun: attenuated from the slab top to the event, shadowed by the terrain.
            let wi = self.sun.sample(rng.random(), rng.random());
            counts.shadow += 1;
            if self.accel.unoccluded(p, wi, f64::INFINITY) {
                let d = slab.distance_to_top(p, wi);
                let cos_t = wi.dot(dir);
                for b in 0..self.bands {
                    let tr = (-s.extinction_per_m[b] * d).exp();
                    acc[b] += scratch.throughput[b]
                        * hg(cos_t, s.asymmetry[b])
                        * s.sun_irradiance_top[b]
                        * tr;
                }
            }
            // Sky dome, MIS against phase sampling.
            let (wi, cell, pdf_l) = sky.sample([rng.random(), rng.random(), rng.random()]);
            if pdf_l > 0.0 {
                counts.shadow += 1;
                if self.accel.unoccluded(p, wi, f64::INFINITY) {
                    let d = slab.distance_to_top(p, wi);
                    let cos_t = wi.dot(dir);
                    let w = power_heuristic(pdf_l, hg(cos_t, slab.g_ref)) / pdf_l;
                    let l = sky.radiance(cell);
                    for b in 0..self.bands {
                        let tr = (-s.extinction_per_m[b] * d).exp();
                        acc[b] += scratch.throughput[b] * hg(cos_t, s.asymmetry[b]) * l[b] * tr * w;
                    }
                }
            }
            // Continue by sampling the reference phase function; weight each band by p_b / p_ref.
            let new_dir = sample_hg(dir, slab.g_ref, rng.random(), rng.random());
            let cos_t = new_dir.dot(dir);
            let p_ref = hg(cos_t, slab.g_ref);
            for b in 0..self.bands {
                scratch.throughput[b] *= hg(cos_t, s.asymmetry[b]) / p_ref;
            }
            scratch.sample[0] = p_ref;
            origin = offset_origin(p, DVec3::ZERO);
            dir = new_dir;
        }
    }
}
