//! Atmosphere sources: where the per-wavelength quantities of [`AtmosphereSpectrum`] come from.
//!
//! One trait, [`AtmosphereSource`] (also used by the panel fit as `chimes::fit::AtmosphereSource`), is
//! implemented by the embedded model ([`EmbeddedSource`], the default),
//! by chimes' own look-up tables ([`crate::lut::LutSource`]) and by fixed spectra imported from other
//! radiative-transfer codes ([`ImportedSource`]): MODTRAN ([`modtran`]), 6S ([`sixs`]) and libRadtran
//! ([`libradtran`]). Formats, recipes and conventions: `docs/rt-sources.md`.
pub mod albedo_recipe;
pub mod import;
pub mod libradtran;
pub mod libradtran_sky;
pub mod modtran;
pub mod parameters;
pub mod sixs;
pub mod sixs_driver;
pub mod sky;
pub mod spectral;
pub mod terms;
pub mod text;

use crate::atmosphere::AtmosphereSpectrum;
use crate::atmosphere::config::AtmosphereConfig;
use crate::atmosphere::model::AtmosphereModel;
use crate::atmosphere::sky::SensorLevelSky;
use crate::error::{ChimesError, Result};
use serde::{Deserialize, Serialize};

pub use terms::Terms;

/// Downwelling sky radiance at the ground on a zenith × azimuth grid (for the sky dome).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SkyRadiance {
    pub wavelength_nm: Vec<f64>,
    /// Zenith angles of the viewing directions (0 = looking straight up), degrees.
    pub zenith_deg: Vec<f64>,
    /// Azimuths of the viewing directions, degrees clockwise from north.
    pub azimuth_deg: Vec<f64>,
    /// Radiance, W m⁻² sr⁻¹ µm⁻¹, index `[(w * n_zenith + z) * n_azimuth + a]`.
    pub radiance_w_m2_sr_um: Vec<f64>,
    /// Degree of polarisation (0..1), same layout, when the source has it.
    #[serde(default)]
    pub dop: Option<Vec<f64>>,
}

/// A source of atmosphere quantities, parameterised by dotted parameter names (`aerosol.aot550`, …): the one
/// interface behind `fit`, `mcmc`, `sweep`, `lut build` and `render` (embedded model, chimes LUTs, imported
/// 6S/MODTRAN/libRadtran spectra, the analytic stand-in of the tests).
pub trait AtmosphereSource: Send + Sync {
    /// Short name for reports (`embedded`, `lut:<file>`, `modtran:<file>`, …).
    fn name(&self) -> &str;
    /// Names of the parameters [`AtmosphereSource::spectrum`] accepts (empty: a fixed spectrum).
    fn parameter_names(&self) -> Vec<String> {
        Vec::new()
    }
    /// The quantities for the given parameter values (other parameters keep their configured values).
    fn spectrum(&self, params: &[(String, f64)]) -> Result<AtmosphereSpectrum>;
    /// Downwelling sky radiance at the ground, where the source has it.
    fn sky_radiance(&self, _params: &[(String, f64)]) -> Option<Result<SkyRadiance>> {
        None
    }
    /// The sky radiance at the directions `zenith_deg` × `azimuth_deg` (the render's dome grid): by default
    /// [`AtmosphereSource::sky_radiance`] resampled ([`SkyRadiance::resample`]); a source that can compute
    /// the directions themselves overrides it.
    fn sky_radiance_on_grid(
        &self,
        params: &[(String, f64)],
        zenith_deg: &[f64],
        azimuth_deg: &[f64],
    ) -> Option<Result<SkyRadiance>> {
        self.sky_radiance(params)
            .map(|s| s.and_then(|s| s.resample(zenith_deg, azimuth_deg)))
    }
    /// The downwelling sky at the sensor level (black ground and white-ground increment, for the top of
    /// the `volumetric` render mode's air column), where the source can compute it: only the embedded model.
    fn sensor_level_sky_on_grid(
        &self,
        _params: &[(String, f64)],
        _zenith_deg: &[f64],
        _azimuth_deg: &[f64],
    ) -> Option<Result<SensorLevelSky>> {
        None
    }
    /// The configured (fixed) value of a dotted parameter; an error names parameters the source lacks.
    fn get_param(&self, name: &str) -> Result<f64> {
        Err(ChimesError::invalid(
            name,
            format!(
                "not a parameter of atmosphere source {} (parameters: {})",
                self.name(),
                self.parameter_names().join(", ")
            ),
        ))
    }
    /// Wavelength grid the spectra are given on, nm.
    fn wavelength_nm(&self) -> Result<Vec<f64>> {
        Ok(self.spectrum(&[])?.wavelength_nm)
    }
    /// One line describing the source (for reports).
    fn describe(&self) -> String {
        self.name().to_string()
    }
}

/// Where an imported spectrum came from and how complete it is.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// Program and format, e.g. `6SV1.1 text output`.
    pub program: String,
    /// Input files.
    pub files: Vec<String>,
    /// Keys of [`AtmosphereSpectrum`] the source does not provide: set to a neutral value (transmittance 1
    /// with absorption folded into the scattering transmittances, optical depth 0) and listed here.
    pub unavailable: Vec<String>,
    /// Free-form notes (conventions applied, recipe used).
    pub notes: Vec<String>,
}

/// A fixed spectrum imported from a file: the source has no free parameters.
#[derive(Debug, Clone)]
pub struct ImportedSource {
    pub name: String,
    pub spectrum: AtmosphereSpectrum,
    pub provenance: Provenance,
    pub sky: Option<SkyRadiance>,
}

impl AtmosphereSource for ImportedSource {
    fn name(&self) -> &str {
        &self.name
    }
    fn spectrum(&self, params: &[(String, f64)]) -> Result<AtmosphereSpectrum> {
        if let Some((k, _)) = params.first() {
            return Err(ChimesError::invalid(
                k.as_str(),
                format!(
                    "source {} is a fixed imported spectrum without free parameters; build a LUT (`chimes lut build`) to vary it",
                    self.name
                ),
            ));
        }
        Ok(self.spectrum.clone())
    }
    fn sky_radiance(&self, _params: &[(String, f64)]) -> Option<Result<SkyRadiance>> {
        self.sky.clone().map(Ok)
    }
    fn wavelength_nm(&self) -> Result<Vec<f64>> {
        Ok(self.spectrum.wavelength_nm.clone())
    }
    fn describe(&self) -> String {
        format!(
            "{} ({}, fixed spectrum, {} wavelengths)",
            self.name,
            self.provenance.program,
            self.spectrum.wavelength_nm.len()
        )
    }
}

/// The embedded model as a source: a base configuration whose dotted parameters are replaced per call.
#[derive(Debug, Clone)]
pub struct EmbeddedSource {
    base: AtmosphereConfig,
    model: AtmosphereModel,
    grid_nm: Vec<f64>,
}

impl EmbeddedSource {
    pub fn new(base: AtmosphereConfig) -> Result<Self> {
        let model = AtmosphereModel::new(&base)?;
        let grid_nm = base.spectral.grid_nm();
        Ok(Self {
            base,
            model,
            grid_nm,
        })
    }
    /// The configuration with `params` applied; δ = `cloud.optical_depth` last, so that it converts to Cw
    /// at this call's R and r (eq. 25).
    pub fn config_with(&self, params: &[(String, f64)]) -> Result<AtmosphereConfig> {
        let mut cfg = self.base.clone();
        let delta = crate::fit::identifiability::OPTICAL_DEPTH;
        for (k, v) in params.iter().filter(|(k, _)| k != delta) {
            cfg.set_param(k, *v)?;
        }
        for (k, v) in params.iter().filter(|(k, _)| k == delta) {
            cfg.set_param(k, *v)?;
        }
        Ok(cfg)
    }
}

impl AtmosphereSource for EmbeddedSource {
    fn name(&self) -> &str {
        "embedded"
    }
    fn parameter_names(&self) -> Vec<String> {
        crate::atmosphere::config::PARAM_NAMES
            .iter()
            .map(|s| s.to_string())
            .collect()
    }
    fn spectrum(&self, params: &[(String, f64)]) -> Result<AtmosphereSpectrum> {
        self.model.compute(&self.config_with(params)?)
    }
    fn get_param(&self, name: &str) -> Result<f64> {
        self.base.get_param(name)
    }
    /// The model's dome (section 5.1) on the default render grid ([`sky::dome_grid`] 9 × 24).
    fn sky_radiance(&self, params: &[(String, f64)]) -> Option<Result<SkyRadiance>> {
        let (z, a) = sky::dome_grid(9, 24);
        self.sky_radiance_on_grid(params, &z, &a)
    }
    /// The model's dome computed at the given directions, with its Rayleigh degree of polarisation.
    fn sky_radiance_on_grid(
        &self,
        params: &[(String, f64)],
        zenith_deg: &[f64],
        azimuth_deg: &[f64],
    ) -> Option<Result<SkyRadiance>> {
        Some(self.config_with(params).and_then(|cfg| {
            self.model
                .sky_dome(&cfg, zenith_deg, azimuth_deg)
                .map(SkyRadiance::from)
        }))
    }
    fn sensor_level_sky_on_grid(
        &self,
        params: &[(String, f64)],
        zenith_deg: &[f64],
        azimuth_deg: &[f64],
    ) -> Option<Result<SensorLevelSky>> {
        Some(
            self.config_with(params)
                .and_then(|cfg| self.model.sky_dome_at_sensor(&cfg, zenith_deg, azimuth_deg)),
        )
    }
    fn wavelength_nm(&self) -> Result<Vec<f64>> {
        Ok(self.grid_nm.clone())
    }
    fn describe(&self) -> String {
        format!(
            "embedded atmosphere model, {} wavelengths {}–{} nm",
            self.grid_nm.len(),
            self.grid_nm.first().unwrap_or(&0.0),
            self.grid_nm.last().unwrap_or(&0.0)
        )
    }
}
