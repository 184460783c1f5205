//! Materials (paper section 4.1): a library of band-resampled reflectance spectra with a BRDF each, and
//! the terrain texture — a material map (class id per texel, the "coded texture") or a reflectance cube —
//! mapped onto the terrain by ground position.
use crate::RenderError;
use crate::brdf::Brdf;

/// One library material.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name (for logs).
    pub name: String,
    /// Diffuse reflectance per band, 0..1.
    pub reflectance: Vec<f64>,
    /// Scattering model.
    pub brdf: Brdf,
}

/// What the terrain texels hold.
#[derive(Debug, Clone, PartialEq)]
pub enum TexelData {
    /// Material id per texel (index into the library).
    MaterialMap(Vec<u32>),
    /// Reflectance per texel and band (band-interleaved by pixel), with one BRDF for all texels.
    Reflectance { values: Vec<f32>, brdf: Brdf },
}

/// A texture on a regular ground grid centred on the scene origin (row 0 north).
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    pub nx: usize,
    pub ny: usize,
    pub gsd_m: f64,
    pub data: TexelData,
}

impl Texture {
    /// Texel index at scene-frame ground position (x, y), clamped to the grid.
    #[inline]
    pub fn texel_at(&self, x: f64, y: f64) -> usize {
        // Clamping first makes the truncating cast equal to floor (and NaN maps to 0 either way).
        let c = (x / self.gsd_m + self.nx as f64 / 2.0).clamp(0.0, (self.nx - 1) as f64) as usize;
        let r = (self.ny as f64 / 2.0 - y / self.gsd_m).clamp(0.0, (self.ny - 1) as f64) as usize;
        r * self.nx + c
    }
    /// Number of texels.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }
    /// True for an empty texture.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The material library with the terrain texture.
#[derive(Debug, Clone, PartialEq)]
pub struct Surfaces {
    pub bands: usize,
    pub materials: Vec<Material>,
    pub texture: Texture,
}

/// Where a vertex's reflectance lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReflectanceRef {
    Material(u32),
    Texel(usize),
}

impl Surfaces {
    /// Check sizes, ids and reflectance ranges.
    pub fn validate(&self) -> Result<(), RenderError> {
        for m in &self.materials {
            if m.reflectance.len() != self.bands {
                return Err(RenderError::invalid(
                    format!("material {}", m.name),
                    format!(
                        "{} reflectance values for {} bands",
                        m.reflectance.len(),
                        self.bands
                    ),
                ));
            }
            if m.reflectance.iter().any(|r| !(0.0..=1.0).contains(r)) {
                return Err(RenderError::invalid(
                    format!("material {}", m.name),
                    "reflectance outside 0..1",
                ));
            }
            m.brdf
                .validate()
                .map_err(|e| RenderError::invalid(format!("material {}", m.name), e))?;
        }
        let t = &self.texture;
        if t.nx == 0 || t.ny == 0 || !(t.gsd_m > 0.0) {
            return Err(RenderError::invalid(
                "texture",
                "needs a positive size and gsd",
            ));
        }
        match &t.data {
            TexelData::MaterialMap(ids) => {
                if ids.len() != t.len() {
                    return Err(RenderError::invalid(
                        "material map",
                        format!("{} ids for {}×{}", ids.len(), t.nx, t.ny),
                    ));
                }
                if let Some(i) = ids
                    .iter()
                    .position(|&id| id as usize >= self.materials.len())
                {
                    return Err(RenderError::invalid(
                        "material map",
                        format!(
                            "id {} at row {}, column {} not in the library of {}",
                            ids[i],
                            i / t.nx,
                            i % t.nx,
                            self.materials.len()
                        ),
                    ));
                }
            }
            TexelData::Reflectance { values, brdf } => {
                if values.len() != t.len() * self.bands {
                    return Err(RenderError::invalid(
                        "reflectance texture",
                        format!(
                            "{} values for {} texels × {} bands",
                            values.len(),
                            t.len(),
                            self.bands
                        ),
                    ));
                }
                if values.iter().any(|v| !v.is_finite()) {
                    return Err(RenderError::invalid(
                        "reflectance texture",
                        "non-finite value",
                    ));
                }
                brdf.validate()
                    .map_err(|e| RenderError::invalid("reflectance texture brdf", e))?;
            }
        }
        Ok(())
    }

    /// The reflectance source and BRDF of a terrain texel.
    #[inline]
    pub fn terrain(&self, texel: usize) -> (ReflectanceRef, Brdf) {
        match &self.texture.data {
            TexelData::MaterialMap(ids) => {
                let id = ids[texel];
                (
                    ReflectanceRef::Material(id),
                    self.materials[id as usize].brdf,
                )
            }
            TexelData::Reflectance { brdf, .. } => (ReflectanceRef::Texel(texel), *brdf),
        }
    }

    /// The reflectance spectrum of a source: borrowed from the library, or converted into `scratch`.
    #[inline]
    pub fn reflectance<'a>(&'a self, r: ReflectanceRef, scratch: &'a mut [f64]) -> &'a [f64] {
        match r {
            ReflectanceRef::Material(id) => &self.materials[id as usize].reflectance,
            ReflectanceRef::Texel(t) => {
                if let TexelData::Reflectance { values, .. } = &self.texture.data {
                    for (s, &v) in scratch
                        .iter_mut()
                        .zip(&values[t * self.bands..(t + 1) * self.bands])
                    {
                        *s = (v as f64).clamp(0.0, 1.0);
                    }
                }
                scratch
            }
        }
    }

    /// Scene-average hemispherical albedo per band over the terrain texture, (1 − k_s) ρ + k_s per texel.
    pub fn mean_albedo(&self) -> Vec<f64> {
        let mut acc = vec![0.0; self.bands];
        let n = self.texture.len() as f64;
        match &self.texture.data {
            TexelData::MaterialMap(ids) => {
                let mut counts = vec![0usize; self.materials.len()];
                for &id in ids {
                    counts[id as usize] += 1;
                }
                for (m, &c) in self.materials.iter().zip(&counts) {
                    let w = m.brdf.albedo_weights();
                    for (a, &r) in acc.iter_mut().zip(&m.reflectance) {
                        *a += c as f64 / n * (w.diffuse * r + w.specular);
                    }
                }
            }
            TexelData::Reflectance { values, brdf } => {
                let w = brdf.albedo_weights();
                for px in values.chunks_exact(self.bands) {
                    for (a, &r) in acc.iter_mut().zip(px) {
                        *a += (w.diffuse * (r as f64).clamp(0.0, 1.0) + w.specular) / n;
                    }
                }
            }
        }
        acc
    }
}
