//! The atmosphere as the renderer needs it: [`AtmosphereSpectrum`] convolved to the sensor bands (eq. 26)
//! through [`BandAtmosphere`], so that for a homogeneous Lambertian ground the renderer's at-sensor radiance
//! is exactly the band-level eq. 11 of `BandAtmosphere::radiance_homogeneous`:
//! * Eg(0) = ⟨E_dir + E_dif⟩, the sun's beam = ⟨E_dir⟩/μs, the sky carries the rest;
//! * τdir·Tg = π⟨τdir Tg Eg/π⟩/⟨Eg⟩, τdif·Tg likewise, so τ·Eg/π reproduces the convolved products;
//! * Lp, s and Δρu·E0μs/π as convolved by `BandAtmosphere`.
//!
//! Also the scattering air slab of the `volumetric` mode, from the same quantities.
use crate::atmosphere::AtmosphereSpectrum;
pub use crate::atmosphere::quantities::read_atmosphere_table;
use crate::band_atmosphere::BandAtmosphere;
use crate::bands::BandSet;
use crate::error::{ChimesError, Result};
use chimes_renderer::volume::SlabSky;
use chimes_renderer::{PathAtmosphere, SlabInput};
use std::f64::consts::PI;

/// The atmosphere terms of one render, per sensor band.
#[derive(Debug, Clone)]
pub struct RenderAtmosphere {
    pub path: PathAtmosphere,
    /// Solar beam irradiance at the ground on a plane normal to the sun, W m⁻² µm⁻¹.
    pub sun_normal_w_m2_um: Vec<f64>,
    pub band: BandAtmosphere,
}

/// Convolve the atmosphere to the bands and split it into the renderer's terms.
pub fn render_atmosphere(atm: &AtmosphereSpectrum, bands: &BandSet) -> Result<RenderAtmosphere> {
    let m = bands.matrix(&atm.wavelength_nm)?;
    let band = BandAtmosphere::from_spectrum(atm, &m, &bands.centres_nm())?;
    let e_dir = m.apply_vec(&atm.e_dir_ground_w_m2_um)?;
    let nb = band.len();
    let eg = &band.e_global_ground_w_m2_um;
    let per_unit = |a: &[f64]| -> Vec<f64> {
        (0..nb)
            .map(|b| if eg[b] > 0.0 { PI * a[b] / eg[b] } else { 0.0 })
            .collect()
    };
    if !(atm.mu_sun > 0.0) {
        return Err(ChimesError::invalid(
            "mu_sun",
            "the sun must be above the horizon",
        ));
    }
    let path = PathAtmosphere {
        path_radiance: band.lp_w_m2_sr_um.clone(),
        t_up_direct: per_unit(&band.a_dir_w_m2_sr_um),
        t_up_diffuse: per_unit(&band.a_dif_w_m2_sr_um),
        e_global_black: eg.clone(),
        spherical_albedo: band
            .spherical_albedo
            .iter()
            .map(|s| s.clamp(0.0, 0.999))
            .collect(),
        delta_upwelled_radiance: band.dl_u_w_m2_sr_um.clone(),
    };
    let sun_normal_w_m2_um = e_dir.iter().map(|e| e / atm.mu_sun).collect();
    Ok(RenderAtmosphere {
        path,
        sun_normal_w_m2_um,
        band,
    })
}

/// A liquid-water cloud and the fraction of its optical depth that lies in the air column below the
/// sensor (eq. 25 cloud of the atmosphere model, section 2.2).
#[derive(Debug, Clone)]
pub struct ColumnCloud {
    pub section: crate::atmosphere::config::CloudSection,
    /// Fraction of the cloud's geometric thickness below the sensor altitude (0..1).
    pub fraction_below_sensor: f64,
}

impl ColumnCloud {
    /// The cloud of `cfg` as seen by the column between the ground and the sensor (None without a cloud).
    pub fn from_config(cfg: &crate::atmosphere::AtmosphereConfig) -> Option<Self> {
        let c = cfg.cloud.as_ref()?;
        let h = cfg.geometry.sensor_altitude_km;
        let top = c.base_km + c.thickness_km;
        let f = if c.thickness_km > 0.0 {
            ((h - c.base_km) / c.thickness_km).clamp(0.0, 1.0)
        } else if top <= h {
            1.0
        } else {
            0.0
        };
        Some(Self {
            section: c.clone(),
            fraction_below_sensor: f,
        })
    }
}

/// The air between the ground and the sensor as a homogeneous slab of `column_m` metres (paper section
/// 5.2): extinction from the direct upward transmittance (gas included); the scattering optical depth of the
/// column (from the gas-free direct transmittance) holds the part of the cloud below the sensor (Mie ω, g of
/// its droplets, eq. 25) and the rest is split between Rayleigh (g = 0, ω = 1) and aerosol (`aerosol_ssa`,
/// `aerosol_g`) in the ratio of their column optical depths; the solar beam at the slab top = beam at the
/// ground / e^{−τ/μs}; `sky_top`, the sky at the sensor level ([`super::sky::band_slab_sky`]),
/// lights its top (without it the renderer uses the ground-level sky).
pub fn slab(
    atm: &AtmosphereSpectrum,
    bands: &BandSet,
    r: &RenderAtmosphere,
    column_m: f64,
    aerosol_ssa: f64,
    aerosol_g: f64,
    cloud: Option<&ColumnCloud>,
    sky_top: Option<SlabSky>,
) -> Result<SlabInput> {
    if !(column_m > 0.0) {
        return Err(ChimesError::invalid(
            "sensor_altitude_m",
            "the sensor must be above the ground",
        ));
    }
    let m = bands.matrix(&atm.wavelength_nm)?;
    let t_scat = m.apply_vec(&atm.t_dir_up)?;
    let tau_r = m.apply_vec(&atm.tau_rayleigh)?;
    let tau_a = m.apply_vec(&atm.tau_aerosol)?;
    let centres = bands.centres_nm();
    let cloud_optics = cloud.filter(|c| c.fraction_below_sensor > 0.0).map(|c| {
        let o = crate::atmosphere::cloud::CloudOptics::new(c.section.effective_radius_um);
        let at: Vec<_> = centres.iter().map(|&l| o.at(&c.section, l)).collect();
        (c.fraction_below_sensor, at)
    });
    let nb = r.path.bands();
    let mu_v = atm.mu_view.max(1e-3);
    let mut ext = Vec::with_capacity(nb);
    let mut ssa = Vec::with_capacity(nb);
    let mut g = Vec::with_capacity(nb);
    let mut top = Vec::with_capacity(nb);
    for b in 0..nb {
        let tau_ext = -(r.path.t_up_direct[b].max(1e-12)).ln() * mu_v;
        let tau_sc_all = -(t_scat[b].max(1e-12)).ln() * mu_v;
        // The cloud's share of the column (capped by the column's scattering-particle optical depth).
        let (tau_c, w_c, g_c) = match &cloud_optics {
            Some((f, at)) => ((f * at[b].tau).min(tau_sc_all), at[b].ssa, at[b].g),
            None => (0.0, 1.0, 0.0),
        };
        let rest = (tau_sc_all - tau_c).max(0.0);
        let (tr, ta) = (tau_r[b].max(0.0), tau_a[b].max(0.0));
        let (tr_col, ta_col) = if tr + ta > 0.0 {
            (rest * tr / (tr + ta), rest * ta / (tr + ta))
        } else {
            (rest, 0.0)
        };
        let scat = tr_col + aerosol_ssa * ta_col + w_c * tau_c;
        let w = if tau_ext > 0.0 {
            (scat / tau_ext).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let gg = if scat > 0.0 {
            (aerosol_g * aerosol_ssa * ta_col + g_c * w_c * tau_c) / scat
        } else {
            0.0
        };
        ext.push(tau_ext / column_m);
        ssa.push(w);
        g.push(gg.clamp(-0.95, 0.95));
        top.push(r.sun_normal_w_m2_um[b] * (tau_ext / atm.mu_sun).min(50.0).exp());
    }
    Ok(SlabInput {
        extinction_per_m: ext,
        single_scattering_albedo: ssa,
        asymmetry: g,
        sun_irradiance_top: top,
        sky_top,
    })
}
