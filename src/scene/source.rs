//! The scene's `[atmosphere]` as one [`AtmosphereSource`]: the embedded model (`config`), a chimes LUT
//! (`lut`), another program's output (`import`: MODTRAN, 6S, libRadtran) or a chimes quantity table
//! (`table`), evaluated at the parameter values of a fit (`parameters` = fit.json) and/or `at`; the sun
//! from the source where it has one; the sky dome from the source or from a libRadtran sky run
//! (`sky_file`), on the `[sky]` grid.
use super::atmosphere::{ColumnCloud, read_atmosphere_table};
use super::config::{AtmosphereSource as AtmosphereSection, SkyConfig, SkyFileFormat, SkyModel};
use crate::atmosphere::{AtmosphereConfig, AtmosphereSpectrum};
use crate::error::{ChimesError, Result};
use crate::lut::LutSource;
use crate::sources::libradtran_sky::{self, SkyRunOptions};
use crate::sources::{
    AtmosphereSource, EmbeddedSource, ImportedSource, Provenance, SkyRadiance, import, parameters,
};
use std::path::{Path, PathBuf};

/// Largest relative difference between an imported sky's cosine integral and its run's `edn` accepted.
pub const SKY_ENERGY_TOLERANCE: f64 = 0.1;

/// The atmosphere of one render, resolved from its source.
pub struct SceneAtmosphere {
    pub spectrum: AtmosphereSpectrum,
    pub sun_zenith_deg: f64,
    pub sun_azimuth_deg: f64,
    /// Spectral sky radiance on the `[sky]` grid, when the source (or `sky_file`) has one and `[sky]` wants it.
    pub sky: Option<SkyRadiance>,
    /// The embedded model's cloud, for the volumetric mode.
    pub column_cloud: Option<ColumnCloud>,
    /// The source itself, for what only some renders need (the volumetric mode's sky at the sensor level).
    pub source: Box<dyn AtmosphereSource>,
    /// `source.describe()` and the parameter values used.
    pub description: String,
    pub parameters: Vec<(String, f64)>,
    /// Checks made on the way (e.g. the imported sky's energy), for the render log.
    pub notes: Vec<String>,
}

fn resolve(base: &Path, p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    }
}

/// Read the source named by `a` (paths relative to `base`), evaluate it and build the sky on `sky`'s grid.
pub fn scene_atmosphere(
    a: &AtmosphereSection,
    sky: &SkyConfig,
    base: &Path,
) -> Result<SceneAtmosphere> {
    let given: Vec<&str> = [
        ("table", a.table.is_some()),
        ("config", a.config.is_some()),
        ("lut", a.lut.is_some()),
        ("import", a.import.is_some()),
    ]
    .iter()
    .filter(|(_, g)| *g)
    .map(|(n, _)| *n)
    .collect();
    if given.len() != 1 {
        return Err(ChimesError::invalid(
            "atmosphere",
            format!(
                "give exactly one of table, config, lut or import (given: {})",
                if given.is_empty() {
                    "none".to_string()
                } else {
                    given.join(", ")
                }
            ),
        ));
    }
    let mut params = match &a.parameters {
        Some(p) => parameters::read_fit_parameters(&resolve(base, p))?,
        None => Vec::new(),
    };
    params = parameters::merged(params, &a.at);
    let mut column_cloud = None;
    // The source, and the sun it states (zenith, azimuth) where it states one.
    let (source, own_sun): (Box<dyn AtmosphereSource>, (Option<f64>, Option<f64>)) =
        if let Some(c) = &a.config {
            let cfg = AtmosphereConfig::from_file(resolve(base, c))?;
            let src = EmbeddedSource::new(cfg)?;
            let cfg = src.config_with(&params)?;
            column_cloud = ColumnCloud::from_config(&cfg);
            let (z, az) = cfg.solar_angles_deg()?;

            (Box::new(src), (Some(z), Some(az)))
        } else if let Some(l) = &a.lut {
            let src = LutSource::open(&resolve(base, l))?;
            if let Some(axis) = src
                .lut
                .axes
                .iter()
                .find(|x| !params.iter().any(|(k, _)| k == &x.name))
            {
                return Err(ChimesError::invalid(
                    "atmosphere.at",
                    format!(
                        "the LUT {} varies {} ({} … {}): give its value in `at` or `parameters`",
                        l.display(),
                        axis.name,
                        axis.values.first().unwrap_or(&f64::NAN),
                        axis.values.last().unwrap_or(&f64::NAN)
                    ),
                ));
            }
            let az = match src.base_config() {
                Some(cfg) => Some(cfg?.solar_angles_deg()?.1),
                None => None,
            };
            (Box::new(src), (None, az))
        } else if let Some(spec) = &a.import {
            (Box::new(import::import(spec, base)?), (None, None))
        } else if let Some(t) = &a.table {
            let z = a.sun_zenith_deg.ok_or_else(|| {
                ChimesError::invalid(
                    "atmosphere.sun_zenith_deg",
                    "a table needs sun_zenith_deg and sun_azimuth_deg",
                )
            })?;
            let path = resolve(base, t);
            let spectrum = read_atmosphere_table(&path, z.to_radians().cos(), 1.0)?;
            let src = ImportedSource {
                name: format!("table:{}", path.display()),
                spectrum,
                provenance: Provenance {
                    program: "chimes atmosphere quantity table".into(),
                    files: vec![path.display().to_string()],
                    ..Provenance::default()
                },
                sky: None,
            };
            (Box::new(src), (Some(z), None))
        } else {
            return Err(ChimesError::invalid("atmosphere", "no source given"));
        };
    if !params.is_empty() {
        let names = source.parameter_names();
        if let Some((k, _)) = params.iter().find(|(k, _)| !names.contains(k)) {
            return Err(ChimesError::invalid(
                format!("atmosphere.at / parameters: {k}"),
                format!(
                    "not a parameter of {} ({})",
                    source.name(),
                    if names.is_empty() {
                        "a fixed spectrum has none; build a LUT over the parameters to vary them"
                            .to_string()
                    } else {
                        format!("parameters: {}", names.join(", "))
                    }
                ),
            ));
        }
    }
    let spectrum = source.spectrum(&params)?;
    // Sun: the source's own zenith (μs of its spectrum) and azimuth where it has them; a value given in
    // the scene must agree with the source's zenith.
    let z_source = own_sun
        .0
        .unwrap_or_else(|| spectrum.mu_sun.clamp(-1.0, 1.0).acos().to_degrees());
    if let Some(z) = a.sun_zenith_deg
        && (z - z_source).abs() > 0.5
    {
        return Err(ChimesError::invalid(
            "atmosphere.sun_zenith_deg",
            format!(
                "{z}° disagrees with the {z_source:.2}° of the atmosphere source {} (its μs = {:.5})",
                source.name(),
                spectrum.mu_sun
            ),
        ));
    }
    let sun_azimuth_deg = match (a.sun_azimuth_deg, own_sun.1) {
        (Some(v), _) => v,
        (None, Some(v)) => v,
        (None, None) => {
            return Err(ChimesError::invalid(
                "atmosphere.sun_azimuth_deg",
                format!(
                    "needed: the source {} does not state the solar azimuth",
                    source.name()
                ),
            ));
        }
    };
    let mut notes = Vec::new();
    let sky_dome = if sky.model == SkyModel::Isotropic {
        None
    } else {
        let (zen, az) = super::sky::sky_grid(sky)?;
        let found = match &a.sky_file {
            Some(f) => {
                let path = resolve(base, f);
                let (sky, mismatch) = match a.sky_format {
                    SkyFileFormat::Libradtran => {
                        let run = libradtran_sky::import_sky(
                            &path,
                            &SkyRunOptions {
                                phi0_deg: a.sky_phi0_deg,
                                sun_azimuth_deg,
                                unit_factor: a.sky_unit_factor,
                            },
                            SKY_ENERGY_TOLERANCE,
                        )?;
                        let m = libradtran_sky::energy_mismatch(&run);
                        (run.sky, m)
                    }
                    SkyFileFormat::ModtranJson => {
                        let mut sky =
                            crate::sources::modtran::sky::read_sky(&path, sun_azimuth_deg, None)?;
                        for v in sky.radiance_w_m2_sr_um.iter_mut() {
                            *v *= a.sky_unit_factor;
                        }
                        let m = mismatch_with(&sky, &spectrum).ok_or_else(|| {
                            ChimesError::format(
                                &path,
                                "WAVLEN",
                                "no wavelength inside the atmosphere's grid",
                            )
                        })?;
                        if m > SKY_ENERGY_TOLERANCE {
                            return Err(ChimesError::format(
                                &path,
                                "TOTAL_RAD",
                                format!(
                                    "the sky's cosine integral differs from the atmosphere's diffuse irradiance by {:.1} % (more than {:.1} %): check the units and cover zeniths to the horizon and |PARM1| 0…180",
                                    100.0 * m,
                                    100.0 * SKY_ENERGY_TOLERANCE
                                ),
                            ));
                        }
                        (sky, m)
                    }
                };
                notes.push(format!(
                    "sky from {}: cosine integral vs diffuse irradiance within {:.2} %",
                    path.display(),
                    100.0 * mismatch
                ));
                Some(sky.resample(&zen, &az))
            }
            None => source.sky_radiance_on_grid(&params, &zen, &az),
        };
        if super::sky::wants_source_dome(sky, found.is_some())? {
            found.transpose()?
        } else {
            None
        }
    };
    Ok(SceneAtmosphere {
        description: source.describe(),
        source,
        spectrum,
        sun_zenith_deg: a.sun_zenith_deg.unwrap_or(z_source),
        sun_azimuth_deg,
        sky: sky_dome,
        column_cloud,
        parameters: params,
        notes,
    })
}

/// Largest relative difference between the sky's cosine integral and the atmosphere's diffuse ground
/// irradiance (linearly interpolated to the sky's wavelengths inside the atmosphere's grid; None if none).
pub fn mismatch_with(sky: &SkyRadiance, atm: &AtmosphereSpectrum) -> Option<f64> {
    let (wl, e) = (&atm.wavelength_nm, &atm.e_dif_ground_w_m2_um);
    let (lo, hi) = (*wl.first()?, *wl.last()?);
    let dome = sky.diffuse_irradiance_w_m2_um();
    let mut worst: Option<f64> = None;
    for (l, d) in sky.wavelength_nm.iter().zip(&dome) {
        if !(lo..=hi).contains(l) {
            continue;
        }
        let k = wl.partition_point(|x| x <= l).clamp(1, wl.len().max(2) - 1);
        let want = if wl.len() == 1 {
            e[0]
        } else {
            let t = (l - wl[k - 1]) / (wl[k] - wl[k - 1]);
            e[k - 1] + t * (e[k] - e[k - 1])
        };
        if want > 0.0 {
            worst = Some(worst.unwrap_or(0.0).max((d / want - 1.0).abs()));
        }
    }
    worst
}
