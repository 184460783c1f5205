//! The forward model inside the fit: free parameters → modelled band radiance of every panel
//! (paper section 3.2, figure 7: atmosphere → eq. 11/13 per panel → band convolution, eq. 26).
//!
//! [`PanelForwardModel`] is the one interface every solver, the LUT, the MCMC sampler and the Python
//! bindings evaluate. Implementations write into caller buffers so that one evaluation allocates
//! nothing in the fit loop (the atmosphere model itself may allocate its spectrum).
use crate::atmosphere::AtmosphereSpectrum;
use crate::error::{ChimesError, Result};

/// Free parameters → band radiance of every panel, W m⁻² sr⁻¹ µm⁻¹.
///
/// `out` has `n_panels() * n_bands()` values, panel-major (`out[p * n_bands + b]`); `scratch` has at least
/// `scratch_len()` values and carries no meaning between calls. Must be `Sync`: the MCMC sampler and the
/// grid search evaluate one model from several threads.
pub trait PanelForwardModel: Send + Sync {
    /// Dotted names of the parameters, in the order `params` are given.
    fn param_names(&self) -> &[String];
    /// Number of panels.
    fn n_panels(&self) -> usize;
    /// Number of sensor bands per panel.
    fn n_bands(&self) -> usize;
    /// Length of the scratch buffer [`PanelForwardModel::band_radiance_into`] needs.
    fn scratch_len(&self) -> usize {
        0
    }
    /// Modelled band radiance for `params`, written into `out`.
    fn band_radiance_into(
        &self,
        params: &[f64],
        scratch: &mut [f64],
        out: &mut [f64],
    ) -> Result<()>;
    /// One line describing the model (for reports).
    fn describe(&self) -> String;
    /// The value of a parameter that is *not* free, from the model's base atmosphere (e.g. the cloud
    /// effective radius that turns Cw·R into an optical depth, eq. 25), where the model knows it.
    fn fixed_param(&self, _name: &str) -> Option<f64> {
        None
    }
}

/// Free parameters (by dotted name) → the per-wavelength atmosphere quantities: the one source trait of
/// chimes ([`crate::sources::AtmosphereSource`]), implemented by the embedded model, chimes LUTs, imported
/// spectra and the analytic stand-in.
pub use crate::sources::AtmosphereSource;

/// Fine-grid spectrum → sensor bands (eq. 26).
pub trait BandProjection: Send + Sync {
    /// Number of bands.
    fn n_bands(&self) -> usize;
    /// Number of fine-grid samples expected by [`BandProjection::project`].
    fn n_fine(&self) -> usize;
    /// Band values of `fine`, written into `out` (length `n_bands`).
    fn project(&self, fine: &[f64], out: &mut [f64]);
}

/// Bands that are the fine-grid samples themselves (no convolution): for tests and band-resolved data.
#[derive(Debug, Clone)]
pub struct IdentityBands {
    /// Band centres = fine grid, nm.
    pub wavelength_nm: Vec<f64>,
}

impl BandProjection for IdentityBands {
    fn n_bands(&self) -> usize {
        self.wavelength_nm.len()
    }
    fn n_fine(&self) -> usize {
        self.wavelength_nm.len()
    }
    fn project(&self, fine: &[f64], out: &mut [f64]) {
        out.copy_from_slice(fine);
    }
}

/// What the ground around a panel is, for eq. 11 (homogeneous) or eq. 13 (small target).
#[derive(Debug, Clone, PartialEq)]
pub enum Background {
    /// The panel fills the scene: homogeneous Lambertian ground of eq. 11.
    Homogeneous,
    /// Small target in a background of the given reflectance on the fine grid (eq. 13).
    Reflectance(Vec<f64>),
    /// Small target in the scene-mean background (eq. 13), the reflectance inverted from the scene-mean
    /// radiance under the atmosphere of each evaluation.
    SceneMean(super::background::SceneMeanBackground),
}

/// One panel's surface on the atmosphere's fine wavelength grid.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelSurface {
    /// Panel name (`white`, `black`, …).
    pub name: String,
    /// Panel reflectance per fine-grid wavelength.
    pub reflectance: Vec<f64>,
    /// Background for eq. 13, or homogeneous ground.
    pub background: Background,
}

impl PanelSurface {
    /// Check the lengths against a fine grid of `n` samples and the values are physical reflectances.
    pub fn validate(&self, n: usize) -> Result<()> {
        let field = format!("panel {:?} reflectance", self.name);
        if self.reflectance.len() != n {
            return Err(ChimesError::invalid(
                field,
                format!("{} values for {n} wavelengths", self.reflectance.len()),
            ));
        }
        let check = |v: &[f64], f: &str| -> Result<()> {
            match v
                .iter()
                .position(|r| !r.is_finite() || *r < 0.0 || *r > 1.0)
            {
                Some(i) => Err(ChimesError::invalid(
                    f,
                    format!("value {} at index {i} is not in [0, 1]", v[i]),
                )),
                None => Ok(()),
            }
        };
        check(&self.reflectance, &field)?;
        if let Background::Reflectance(b) = &self.background {
            let bf = format!("panel {:?} background", self.name);
            if b.len() != n {
                return Err(ChimesError::invalid(
                    bf,
                    format!("{} values for {n} wavelengths", b.len()),
                ));
            }
            check(b, &bf)?;
        }
        if let Background::SceneMean(m) = &self.background
            && m.band_radiance_w_m2_sr_um.len() != m.usable.len()
        {
            return Err(ChimesError::invalid(
                format!("panel {:?} background", self.name),
                "scene mean and its band mask differ in length",
            ));
        }
        Ok(())
    }
}

/// The direct forward model: atmosphere source → eq. 11 or 13 per panel on the fine grid → bands.
pub struct AtmospherePanelModel {
    source: Box<dyn AtmosphereSource>,
    grid_nm: Vec<f64>,
    names: Vec<String>,
    panels: Vec<PanelSurface>,
    bands: Box<dyn BandProjection>,
}

impl AtmospherePanelModel {
    /// Build from a source, the free parameter names, panel surfaces on the source's grid and the bands.
    pub fn new(
        source: Box<dyn AtmosphereSource>,
        names: Vec<String>,
        panels: Vec<PanelSurface>,
        bands: Box<dyn BandProjection>,
    ) -> Result<Self> {
        let grid_nm = source.wavelength_nm()?;
        let n = grid_nm.len();
        if bands.n_fine() != n {
            return Err(ChimesError::invalid(
                "sensor bands",
                format!(
                    "band matrix expects {} fine samples, atmosphere grid has {n}",
                    bands.n_fine()
                ),
            ));
        }
        if panels.is_empty() {
            return Err(ChimesError::invalid(
                "panel",
                "at least one panel is needed",
            ));
        }
        for p in &panels {
            p.validate(n)?;
        }
        for name in &names {
            source.get_param(name)?;
        }
        Ok(Self {
            source,
            grid_nm,
            names,
            panels,
            bands,
        })
    }

    /// Wavelength grid of the source, nm.
    pub fn wavelength_nm(&self) -> &[f64] {
        &self.grid_nm
    }

    /// The atmosphere source.
    pub fn source(&self) -> &dyn AtmosphereSource {
        self.source.as_ref()
    }

    /// Fine-grid at-sensor radiance of one panel under `atm` (eq. 11 or 13), written into `out`; `bands`
    /// (the sensor) is needed to invert a scene-mean background.
    pub fn panel_fine_radiance(
        atm: &AtmosphereSpectrum,
        panel: &PanelSurface,
        bands: &dyn BandProjection,
        out: &mut [f64],
    ) -> Result<()> {
        let small_target = |b: &[f64], out: &mut [f64]| {
            for (i, o) in out.iter_mut().enumerate() {
                *o = atm.radiance_small_target_at(i, panel.reflectance[i], b[i]);
            }
        };
        match &panel.background {
            Background::Homogeneous => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = atm.radiance_lambertian_at(i, panel.reflectance[i]);
                }
            }
            Background::Reflectance(b) => small_target(b, out),
            Background::SceneMean(m) => {
                let mut b = vec![0.0; out.len()];
                m.fine_reflectance_into(atm, bands, &mut b)?;
                small_target(&b, out);
            }
        }
        Ok(())
    }
}

impl PanelForwardModel for AtmospherePanelModel {
    fn param_names(&self) -> &[String] {
        &self.names
    }
    fn n_panels(&self) -> usize {
        self.panels.len()
    }
    fn n_bands(&self) -> usize {
        self.bands.n_bands()
    }
    fn scratch_len(&self) -> usize {
        self.bands.n_fine()
    }
    fn fixed_param(&self, name: &str) -> Option<f64> {
        self.source.get_param(name).ok()
    }
    fn band_radiance_into(
        &self,
        params: &[f64],
        scratch: &mut [f64],
        out: &mut [f64],
    ) -> Result<()> {
        let named: Vec<(String, f64)> = self
            .names
            .iter()
            .cloned()
            .zip(params.iter().copied())
            .collect();
        let atm = self.source.spectrum(&named)?;
        let n = self.bands.n_fine();
        if atm.len() != n {
            return Err(ChimesError::Numerical(format!(
                "atmosphere returned {} wavelengths, expected {n}",
                atm.len()
            )));
        }
        let nb = self.bands.n_bands();
        let fine = &mut scratch[..n];
        for (p, panel) in self.panels.iter().enumerate() {
            Self::panel_fine_radiance(&atm, panel, self.bands.as_ref(), fine)?;
            self.bands.project(fine, &mut out[p * nb..(p + 1) * nb]);
        }
        Ok(())
    }
    fn describe(&self) -> String {
        format!(
            "direct: {} ({} panels × {} bands)",
            self.source.describe(),
            self.panels.len(),
            self.bands.n_bands()
        )
    }
}

/// The embedded atmosphere model as a fit source (δ = `cloud.optical_depth` is applied last, so it converts
/// to Cw at each evaluation's R and r): [`crate::sources::EmbeddedSource`].
pub type EmbeddedAtmosphere = crate::sources::EmbeddedSource;

impl BandProjection for crate::bands::ConvolutionMatrix {
    fn n_bands(&self) -> usize {
        crate::bands::ConvolutionMatrix::n_bands(self)
    }
    fn n_fine(&self) -> usize {
        self.n_grid()
    }
    fn project(&self, fine: &[f64], out: &mut [f64]) {
        // Lengths are fixed when the model is built (checked in AtmospherePanelModel::new).
        if self.apply(fine, out).is_err() {
            out.fill(f64::NAN);
        }
    }
}

/// A shared model (the direct model behind a LUT, reused to check the LUT optimum).
impl PanelForwardModel for std::sync::Arc<dyn PanelForwardModel> {
    fn param_names(&self) -> &[String] {
        (**self).param_names()
    }
    fn n_panels(&self) -> usize {
        (**self).n_panels()
    }
    fn n_bands(&self) -> usize {
        (**self).n_bands()
    }
    fn scratch_len(&self) -> usize {
        (**self).scratch_len()
    }
    fn fixed_param(&self, name: &str) -> Option<f64> {
        (**self).fixed_param(name)
    }
    fn band_radiance_into(
        &self,
        params: &[f64],
        scratch: &mut [f64],
        out: &mut [f64],
    ) -> Result<()> {
        (**self).band_radiance_into(params, scratch, out)
    }
    fn describe(&self) -> String {
        (**self).describe()
    }
}
