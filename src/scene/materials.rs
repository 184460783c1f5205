//! The material library (paper section 4.1): reflectance spectra from a spectrum CSV, convolved to the
//! sensor bands (eq. 26), each with a BRDF, and the material map that assigns them to terrain texels.
use super::config::MaterialsConfig;
use crate::bands::BandSet;
use crate::error::{ChimesError, Result};
use crate::io::spectra_csv::SpectraTable;
use chimes_renderer::Material;
use std::path::Path;

/// Library materials in id order (ids must be 0..n-1) with their band reflectance.
pub fn library_materials(
    cfg: &MaterialsConfig,
    library: &Path,
    bands: &BandSet,
) -> Result<Vec<Material>> {
    if cfg.class.is_empty() {
        return Err(ChimesError::invalid(
            "materials.class",
            "at least one class needed",
        ));
    }
    let table = SpectraTable::read(library)?;
    let mut classes: Vec<_> = cfg.class.iter().collect();
    classes.sort_by_key(|c| c.id);
    let mut out = Vec::with_capacity(classes.len());
    for (i, c) in classes.iter().enumerate() {
        if c.id as usize != i {
            return Err(ChimesError::invalid(
                "materials.class",
                format!(
                    "ids must be 0..{} without gaps; {} is missing",
                    classes.len(),
                    i
                ),
            ));
        }
        let spec = table.spectrum_dropping_gaps(&c.spectrum)?;
        let refl: Vec<f64> = bands
            .convolve(&spec)?
            .into_iter()
            .map(|r| (r * c.scale).clamp(0.0, 1.0))
            .collect();
        c.brdf
            .validate()
            .map_err(|e| ChimesError::invalid(format!("materials.class {} brdf", c.id), e))?;
        out.push(Material {
            name: c.name.clone().unwrap_or_else(|| c.spectrum.clone()),
            reflectance: refl,
            brdf: c.brdf,
        });
    }
    Ok(out)
}

/// A reflectance cube (ENVI, reflectance 0..1 after `scale`) as the terrain texture (section 4.1): each
/// texel carries its own spectrum, taken as is when the cube's wavelengths are the sensor's band centres
/// (within 0.5 nm), else convolved to the bands (eq. 26) from the header's `wavelength` list.
/// Returns (columns, rows, reflectance per texel and band in BIP order).
pub fn reflectance_cube_texture(
    path: &Path,
    bands: &BandSet,
    scale: f64,
) -> Result<(usize, usize, Vec<f32>)> {
    let cube = crate::io::envi::EnviCube::open(path)?;
    let (ny, nx, nc) = cube.shape();
    let nb = bands.len();
    let centres = bands.centres_nm();
    let wl = cube.header.wavelength_nm.clone();
    let same = nc == nb
        && wl
            .as_ref()
            .is_none_or(|w| w.iter().zip(&centres).all(|(a, b)| (a - b).abs() <= 0.5));
    let matrix = if same {
        None
    } else {
        let w = wl.ok_or_else(|| {
            ChimesError::format(
                path,
                "wavelength",
                format!(
                    "the header needs a wavelength list to resample {nc} bands to the sensor's {nb}"
                ),
            )
        })?;
        Some(bands.matrix(&w)?)
    };
    let mut values = Vec::with_capacity(nx * ny * nb);
    let mut px = vec![0.0; nc];
    let mut out = vec![0.0; nb];
    for r in 0..ny {
        for c in 0..nx {
            cube.pixel_spectrum_into(r, c, &mut px)?;
            if let Some(b) = px
                .iter()
                .position(|v| !v.is_finite() || cube.is_ignored(*v))
            {
                return Err(ChimesError::format(
                    path,
                    format!("row {r}, column {c}, band {b}"),
                    "reflectance must be a finite value (no ignore value in a texture)",
                ));
            }
            match &matrix {
                None => out.copy_from_slice(&px),
                Some(m) => m.apply(&px, &mut out)?,
            }
            values.extend(out.iter().map(|v| (v * scale).clamp(0.0, 1.0) as f32));
        }
    }
    Ok((nx, ny, values))
}
