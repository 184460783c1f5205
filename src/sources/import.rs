//! One entry to the importers: a format, its files and the options the files do not state (as given to
//! `chimes lut import` or in a scene's `[atmosphere.import]` table), giving an [`ImportedSource`].
use super::ImportedSource;
use super::libradtran::{self, UvspecOptions};
use super::modtran::{self, ModtranOptions};
use super::sixs;
use crate::error::{ChimesError, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Program whose output is imported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum ImportFormat {
    /// 6S text outputs (files or directories), one per wavelength.
    Sixs,
    /// MODTRAN tape7/.7sc/.json/.csv/.acd/.chn files of one scenario.
    Modtran,
    /// libRadtran uvspec outputs: the albedo-0 run, then the albedo-1 run.
    Libradtran,
}

/// What to import.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImportSpec {
    pub format: ImportFormat,
    /// Input files (relative paths are resolved against the directory of the file that names them).
    pub files: Vec<PathBuf>,
    /// Solar zenith angle, degrees (MODTRAN without JSON geometry; libRadtran).
    #[serde(default)]
    pub solar_zenith_deg: Option<f64>,
    /// View zenith angle, degrees.
    #[serde(default)]
    pub view_zenith_deg: Option<f64>,
    /// Surface albedo of each MODTRAN radiance run, in file order.
    #[serde(default)]
    pub albedos: Option<Vec<f64>>,
    /// libRadtran: factor from the output unit to W m⁻² µm⁻¹ (1 for mW m⁻² nm⁻¹).
    #[serde(default = "one")]
    pub unit_factor: f64,
}

fn one() -> f64 {
    1.0
}

/// Read the files of `spec` (relative to `base`) into a fixed-spectrum source.
pub fn import(spec: &ImportSpec, base: &Path) -> Result<ImportedSource> {
    if spec.files.is_empty() {
        return Err(ChimesError::invalid("import.files", "no input files"));
    }
    let files: Vec<PathBuf> = spec
        .files
        .iter()
        .map(|f| {
            if f.is_absolute() {
                f.clone()
            } else {
                base.join(f)
            }
        })
        .collect();
    match spec.format {
        ImportFormat::Sixs => sixs::import(&files),
        ImportFormat::Modtran => modtran::import(
            &files,
            &ModtranOptions {
                albedos: spec.albedos.clone(),
                solar_zenith_deg: spec.solar_zenith_deg,
                view_zenith_deg: spec.view_zenith_deg,
                unit: None,
            },
        ),
        ImportFormat::Libradtran => {
            let [a0, a1] = files.as_slice() else {
                return Err(ChimesError::invalid(
                    "import.files",
                    format!(
                        "libradtran: give the albedo-0 output and the albedo-1 output ({} files given)",
                        files.len()
                    ),
                ));
            };
            let sza = spec.solar_zenith_deg.ok_or_else(|| {
                ChimesError::invalid(
                    "import.solar_zenith_deg",
                    "libradtran: the solar zenith angle (sza of the runs) is required",
                )
            })?;
            let o = UvspecOptions {
                solar_zenith_deg: sza,
                view_zenith_deg: spec.view_zenith_deg.unwrap_or(0.0),
                unit_factor: spec.unit_factor,
                ..UvspecOptions::default()
            };
            libradtran::import(a0, a1, &o)
        }
    }
}
