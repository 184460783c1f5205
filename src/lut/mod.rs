//! chimes' own look-up-table format: atmosphere quantities tabulated over free parameters (dotted config
//! names such as `aerosol.aot550`) so that `fit`, `mcmc` and `render` can use any source — the embedded
//! model, 6S, MODTRAN, libRadtran — through one [`AtmosphereSource`]. Multilinear interpolation with a
//! leave-one-out error estimate ([`interp`]); on-disk layout NPY + JSON ([`format`], `docs/rt-sources.md`).
pub mod format;
pub mod interp;

use crate::atmosphere::AtmosphereSpectrum;
use crate::atmosphere::quantities::COLUMNS;
use crate::error::{ChimesError, Result};
use crate::sources::AtmosphereSource;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// One axis of the table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// Dotted parameter name (`aerosol.aot550`).
    pub name: String,
    /// Unit of the values (`1`, `g cm-2`, `km`, `deg`, …).
    pub unit: String,
    /// Node values, strictly increasing.
    pub values: Vec<f64>,
}

/// Unit of a dotted parameter, from its name's suffix.
pub fn unit_of(name: &str) -> String {
    let suffixes = [
        ("_g_cm2", "g cm-2"),
        ("_cm_atm", "cm-atm"),
        ("_ppm", "ppm"),
        ("_km", "km"),
        ("_deg", "deg"),
        ("_g_m3", "g m-3"),
        ("_um", "um"),
    ];
    suffixes
        .iter()
        .find(|(s, _)| name.ends_with(s))
        .map_or("1", |(_, u)| u)
        .to_string()
}

/// Where the table came from.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LutProvenance {
    /// Backend: `embedded`, `sixs`, `modtran`, `libradtran`, …
    pub backend: String,
    /// chimes version that wrote the table.
    pub chimes_version: String,
    /// Base configuration (TOML text) the axes were varied around, when there is one.
    pub base_config: Option<String>,
    /// Source files and notes.
    pub files: Vec<String>,
    pub notes: Vec<String>,
    /// Keys the source does not provide (neutral values stored).
    pub unavailable: Vec<String>,
}

/// Quantities stored per node: every [`AtmosphereSpectrum`] column except the wavelength.
pub fn keys() -> Vec<String> {
    COLUMNS[1..].iter().map(|s| s.to_string()).collect()
}

/// A look-up table in memory. `data` is C-ordered `[axis0, …, axisK-1, key, wavelength]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Lut {
    pub axes: Vec<Axis>,
    pub wavelength_nm: Vec<f64>,
    pub keys: Vec<String>,
    pub data: Vec<f64>,
    /// `[axis0, …, axisK-1, 2]`: μs and μv per node.
    pub scalars: Vec<f64>,
    /// `[axis, key, wavelength]`: max |leave-one-out residual| along each axis (see [`interp`]).
    pub loo: Vec<f64>,
    /// Whether the axis has ≥ 3 nodes (a leave-one-out estimate exists).
    pub loo_available: Vec<bool>,
    pub provenance: LutProvenance,
}

impl Lut {
    /// Number of grid nodes.
    pub fn n_nodes(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }
    /// Values per node (keys × wavelengths).
    pub fn node_len(&self) -> usize {
        self.keys.len() * self.wavelength_nm.len()
    }

    /// Build from node spectra in C order of `axes` (last axis fastest).
    pub fn from_spectra(
        axes: Vec<Axis>,
        spectra: &[AtmosphereSpectrum],
        provenance: LutProvenance,
    ) -> Result<Self> {
        for a in &axes {
            if a.values.is_empty()
                || a.values.windows(2).any(|w| w[1] <= w[0])
                || a.values.iter().any(|v| !v.is_finite())
            {
                return Err(ChimesError::invalid(
                    &a.name,
                    "axis values must be finite and strictly increasing",
                ));
            }
        }
        let n_nodes: usize = axes.iter().map(|a| a.values.len()).product();
        if spectra.len() != n_nodes {
            return Err(ChimesError::invalid(
                "lut",
                format!("{} spectra for {n_nodes} nodes", spectra.len()),
            ));
        }
        let wl = spectra[0].wavelength_nm.clone();
        let keys = keys();
        let mut data = Vec::with_capacity(n_nodes * keys.len() * wl.len());
        let mut scalars = Vec::with_capacity(n_nodes * 2);
        for (i, s) in spectra.iter().enumerate() {
            s.validate()?;
            if s.wavelength_nm != wl {
                return Err(ChimesError::invalid(
                    "lut",
                    format!("node {i} has a different wavelength grid"),
                ));
            }
            for (_, col) in s.columns().into_iter().skip(1) {
                data.extend_from_slice(col);
            }
            scalars.extend([s.mu_sun, s.mu_view]);
        }
        let mut lut = Self {
            loo_available: axes.iter().map(|a| a.values.len() >= 3).collect(),
            loo: Vec::new(),
            axes,
            wavelength_nm: wl,
            keys,
            data,
            scalars,
            provenance,
        };
        lut.loo = interp::leave_one_out(&lut);
        Ok(lut)
    }

    /// Build by evaluating `source` at every node (in parallel).
    pub fn build(
        axes: Vec<Axis>,
        source: &dyn AtmosphereSource,
        provenance: LutProvenance,
    ) -> Result<Self> {
        let nodes = node_params(&axes);
        let spectra = nodes
            .par_iter()
            .map(|p| source.spectrum(p))
            .collect::<Result<Vec<_>>>()?;
        Self::from_spectra(axes, &spectra, provenance)
    }
}

/// Parameter lists of every node, C order.
pub fn node_params(axes: &[Axis]) -> Vec<Vec<(String, f64)>> {
    let n: usize = axes.iter().map(|a| a.values.len()).product();
    (0..n)
        .map(|mut flat| {
            let mut p = vec![(String::new(), 0.0); axes.len()];
            for (k, a) in axes.iter().enumerate().rev() {
                let m = a.values.len();
                p[k] = (a.name.clone(), a.values[flat % m]);
                flat /= m;
            }
            p
        })
        .collect()
}

/// A LUT as an atmosphere source (the drop-in replacement of the embedded model).
#[derive(Debug, Clone)]
pub struct LutSource {
    pub name: String,
    pub lut: Lut,
}

impl LutSource {
    pub fn open(dir: &std::path::Path) -> Result<Self> {
        Ok(Self {
            name: format!("lut:{}", dir.display()),
            lut: format::load(dir)?,
        })
    }
    /// The base configuration the table records (`provenance.base_config`), if any.
    pub fn base_config(&self) -> Option<Result<crate::atmosphere::AtmosphereConfig>> {
        self.lut.provenance.base_config.as_ref().map(|text| {
            crate::atmosphere::AtmosphereConfig::from_toml_str(
                text,
                std::path::Path::new("lut.json:provenance.base_config"),
            )
        })
    }
}

impl AtmosphereSource for LutSource {
    fn name(&self) -> &str {
        &self.name
    }
    fn parameter_names(&self) -> Vec<String> {
        self.lut.axes.iter().map(|a| a.name.clone()).collect()
    }
    fn spectrum(&self, params: &[(String, f64)]) -> Result<AtmosphereSpectrum> {
        Ok(interp::interpolate(&self.lut, params)?.0)
    }
    /// The base configuration's value when the table records one, else the middle node of the axis.
    fn get_param(&self, name: &str) -> Result<f64> {
        if let Some(Ok(cfg)) = self.base_config()
            && let Ok(v) = cfg.get_param(name)
        {
            return Ok(v);
        }
        self.lut
            .axes
            .iter()
            .find(|a| a.name == name)
            .map(|a| a.values[a.values.len() / 2])
            .ok_or_else(|| {
                crate::error::ChimesError::invalid(name, format!("not an axis of {}", self.name))
            })
    }
    fn wavelength_nm(&self) -> Result<Vec<f64>> {
        Ok(self.lut.wavelength_nm.clone())
    }
    /// A table built by the embedded backend has the embedded model's dome at the same parameters (section
    /// 5.1; the renderer rescales it to the table's diffuse irradiance); other tables have none.
    fn sky_radiance_on_grid(
        &self,
        params: &[(String, f64)],
        zenith_deg: &[f64],
        azimuth_deg: &[f64],
    ) -> Option<Result<crate::sources::SkyRadiance>> {
        if self.lut.provenance.backend != "embedded" {
            return None;
        }
        let cfg = self.base_config()?;
        Some(
            cfg.and_then(crate::sources::EmbeddedSource::new)
                .and_then(|e| {
                    e.sky_radiance_on_grid(params, zenith_deg, azimuth_deg)
                        .unwrap_or_else(|| {
                            Err(crate::error::ChimesError::invalid("sky", "no dome"))
                        })
                }),
        )
    }
    fn sky_radiance(
        &self,
        params: &[(String, f64)],
    ) -> Option<Result<crate::sources::SkyRadiance>> {
        let (z, a) = crate::sources::sky::dome_grid(9, 24);
        self.sky_radiance_on_grid(params, &z, &a)
    }
    fn describe(&self) -> String {
        format!(
            "{} ({} backend, {} nodes over {:?}, {} wavelengths)",
            self.name,
            self.lut.provenance.backend,
            self.lut.n_nodes(),
            self.lut
                .axes
                .iter()
                .map(|a| a.name.as_str())
                .collect::<Vec<_>>(),
            self.lut.wavelength_nm.len()
        )
    }
}
