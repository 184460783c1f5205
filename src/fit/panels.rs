//! Measured panel data and panel surfaces for the fit: measured at-sensor radiance from a spectrum CSV
//! (a `wavelength_nm` or `band` column plus a named radiance column), panel and background reflectance
//! (a number or a spectrum CSV) resampled onto the atmosphere grid, and the band mask.
use crate::error::{ChimesError, Result};
use crate::io::spectra_csv::{CsvTable, SpectraTable};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A reflectance given as one number or a spectrum CSV (path relative to the scenario file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ReflectanceSpec {
    /// Spectrally flat reflectance.
    Value(f64),
    /// Spectrum CSV (`wavelength_nm` + one value column, or the column named by `*_column`).
    File(PathBuf),
}

impl ReflectanceSpec {
    /// The keyword `"scene mean"` (a background only): the scene's mean reflectance, see
    /// [`super::background`].
    pub fn is_scene_mean(&self) -> bool {
        matches!(self, Self::File(p) if p.as_os_str() == "scene mean")
    }
}

/// Measured band radiance of one panel as read (before masking).
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredSpectrum {
    /// File it came from.
    pub path: PathBuf,
    /// Wavelength of each row, nm (`None` when the file has a band-index column instead).
    pub wavelength_nm: Option<Vec<f64>>,
    /// Radiance per band (None = empty cell or NaN).
    pub radiance_w_m2_sr_um: Vec<Option<f64>>,
    /// Per-band standard deviation, when the source provides one (ENVI ROI).
    pub std_w_m2_sr_um: Option<Vec<f64>>,
}

/// Resolve `p` against the scenario directory.
pub fn resolve(base: &Path, p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    }
}

/// Read a measured radiance CSV: a wavelength column (`wavelength_nm`/`_um`) or a `band` column (1-based
/// band numbers in order), and the radiance column `column` (or the only value column).
pub fn read_measured_csv(path: &Path, column: Option<&str>) -> Result<MeasuredSpectrum> {
    let table = CsvTable::read(path)?;
    let band_col = table.find_column(&["band", "band_index"]);
    let (wavelength_nm, table) =
        if band_col.is_some() && SpectraTable::from_table(table.clone()).is_err() {
            (None, table)
        } else {
            let st = SpectraTable::from_table(table)?;
            (Some(st.wavelength_nm.clone()), st.table)
        };
    let value_cols: Vec<usize> = (0..table.headers.len())
        .filter(|&i| {
            Some(i) != band_col
                && crate::io::spectra_csv::wavelength_unit_factor(&table.headers[i]).is_none()
        })
        .collect();
    let idx = match column {
        Some(c) => table.column_index(c)?,
        None => match value_cols.as_slice() {
            [one] => *one,
            _ => {
                let names: Vec<&str> = value_cols
                    .iter()
                    .map(|&i| table.headers[i].as_str())
                    .collect();
                return Err(ChimesError::format(
                    path,
                    format!("line {} (header)", table.header_line),
                    format!(
                        "several radiance columns ({}): name one with `column = …`",
                        names.join(", ")
                    ),
                ));
            }
        },
    };
    if let Some(b) = band_col.filter(|_| wavelength_nm.is_none()) {
        let bands = table.f64_column(b)?;
        if let Some(i) = bands
            .iter()
            .enumerate()
            .position(|(i, &v)| v != (i + 1) as f64)
        {
            return Err(ChimesError::format(
                path,
                format!(
                    "line {} column \"{}\"",
                    table.line_of_row(i),
                    table.headers[b]
                ),
                format!(
                    "band numbers must be 1, 2, 3, … in order (found {})",
                    bands[i]
                ),
            ));
        }
    }
    Ok(MeasuredSpectrum {
        path: path.to_path_buf(),
        wavelength_nm,
        radiance_w_m2_sr_um: table.f64_column_with_gaps(idx)?,
        std_w_m2_sr_um: None,
    })
}

/// A reflectance on the atmosphere grid `grid_nm`, from a number or a spectrum CSV (linear interpolation;
/// the file must cover the grid).
pub fn reflectance_on_grid(
    spec: &ReflectanceSpec,
    column: Option<&str>,
    base: &Path,
    grid_nm: &[f64],
    field: &str,
) -> Result<Vec<f64>> {
    let v = match spec {
        ReflectanceSpec::Value(r) => vec![*r; grid_nm.len()],
        ReflectanceSpec::File(p) => {
            let path = resolve(base, p);
            let t = SpectraTable::read(&path)?;
            let col = match column {
                Some(c) => c.to_string(),
                None => t.only_column()?.to_string(),
            };
            t.spectrum(&col)?.interp_linear(grid_nm).map_err(|e| {
                ChimesError::format(&path, format!("column \"{col}\""), e.to_string())
            })?
        }
    };
    if let Some(i) = v
        .iter()
        .position(|r| !(r.is_finite() && (0.0..=1.0).contains(r)))
    {
        return Err(ChimesError::invalid(
            field,
            format!("reflectance {} at {} nm is not in [0, 1]", v[i], grid_nm[i]),
        ));
    }
    Ok(v)
}

/// Check the measured rows against the sensor bands: same count, and wavelengths (when present) within
/// `tolerance_nm[i]` of the band centres.
pub fn check_against_bands(
    m: &MeasuredSpectrum,
    centres_nm: &[f64],
    tolerance_nm: &[f64],
) -> Result<()> {
    let n = centres_nm.len();
    if m.radiance_w_m2_sr_um.len() != n {
        return Err(ChimesError::format(
            &m.path,
            "rows",
            format!(
                "{} measured bands, but the sensor band table has {n}: the band table does not match the file",
                m.radiance_w_m2_sr_um.len()
            ),
        ));
    }
    if let Some(w) = &m.wavelength_nm {
        for i in 0..n {
            if (w[i] - centres_nm[i]).abs() > tolerance_nm[i] {
                return Err(ChimesError::format(
                    &m.path,
                    format!("row {}", i + 1),
                    format!(
                        "measured wavelength {} nm does not match band {} centre {} nm (tolerance {} nm): the band table does not match the file",
                        w[i],
                        i + 1,
                        centres_nm[i],
                        tolerance_nm[i]
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Bands used in the fit: outside every `[lo, hi]` of `exclude_nm`, and with a finite, non-negative
/// measurement. An unusable measurement is an error unless `mask_invalid`.
pub fn used_bands(
    m: &MeasuredSpectrum,
    centres_nm: &[f64],
    exclude_nm: &[[f64; 2]],
    mask_invalid: bool,
    panel: &str,
) -> Result<Vec<usize>> {
    let mut used = Vec::new();
    for (i, &c) in centres_nm.iter().enumerate() {
        if exclude_nm
            .iter()
            .any(|r| c >= r[0].min(r[1]) && c <= r[0].max(r[1]))
        {
            continue;
        }
        match m.radiance_w_m2_sr_um[i] {
            Some(v) if v >= 0.0 => used.push(i),
            bad => {
                if !mask_invalid {
                    let what = bad.map_or("missing/NaN".to_string(), |v| format!("negative ({v})"));
                    return Err(ChimesError::format(
                        &m.path,
                        format!("band {} ({c} nm)", i + 1),
                        format!(
                            "panel {panel:?}: measured radiance is {what}; set `mask_invalid = true` on the panel to skip such bands, or list them in `bands_exclude`"
                        ),
                    ));
                }
            }
        }
    }
    Ok(used)
}

/// Mean and standard deviation of the pixels of an ENVI radiance cube inside `roi` = `[row_start, row_end,
/// col_start, col_end]` (half-open); pixels holding the header's `data ignore value` are skipped. The header's
/// `wavelength` list (nm) is used to check the sensor bands.
pub fn read_measured_cube(path: &Path, roi: [usize; 4]) -> Result<MeasuredSpectrum> {
    roi_mean(&crate::io::envi::EnviCube::open(path)?, path, roi)
}

/// Mean radiance of every valid pixel of an ENVI cube (the scene mean of `background = "scene mean"`);
/// bands marked bad in the header's `bbl` are `None`.
pub fn read_cube_scene_mean(path: &Path) -> Result<MeasuredSpectrum> {
    let cube = crate::io::envi::EnviCube::open(path)?;
    let (rows, cols, _) = cube.shape();
    let mut m = roi_mean(&cube, path, [0, rows, 0, cols])?;
    if let Some(bbl) = &cube.header.bbl {
        for (v, good) in m.radiance_w_m2_sr_um.iter_mut().zip(bbl) {
            if !good {
                *v = None;
            }
        }
    }
    Ok(m)
}

fn roi_mean(
    cube: &crate::io::envi::EnviCube,
    path: &Path,
    roi: [usize; 4],
) -> Result<MeasuredSpectrum> {
    let (rows, cols, bands) = cube.shape();
    let [r0, r1, c0, c1] = roi;
    if !(r0 < r1 && r1 <= rows && c0 < c1 && c1 <= cols) {
        return Err(ChimesError::format(
            path,
            "roi",
            format!(
                "ROI rows {r0}..{r1}, cols {c0}..{c1} is empty or outside the {rows} × {cols} cube"
            ),
        ));
    }
    let mut pixels = Vec::new();
    let mut px = vec![0.0; bands];
    for r in r0..r1 {
        for c in c0..c1 {
            cube.pixel_spectrum_into(r, c, &mut px)?;
            if !px.iter().any(|v| cube.is_ignored(*v) || !v.is_finite()) {
                pixels.push(px.clone());
            }
        }
    }
    if pixels.is_empty() {
        return Err(ChimesError::format(
            path,
            "roi",
            "every ROI pixel is a no-data pixel",
        ));
    }
    let stats = crate::metrics::roi_mean_spectrum(pixels.iter().map(Vec::as_slice))?;
    // With one pixel there is no spread to take σ from: let the noise model decide.
    let std = (stats.count > 1).then_some(stats.std);
    Ok(MeasuredSpectrum {
        path: path.to_path_buf(),
        wavelength_nm: cube.header.wavelength_nm.clone(),
        radiance_w_m2_sr_um: stats.mean.into_iter().map(Some).collect(),
        std_w_m2_sr_um: std,
    })
}
