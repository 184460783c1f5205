//! A look-up table of panel band radiance over the free parameters, built once from the direct forward
//! model and interpolated (tensor-product Catmull–Rom cubic, C¹, linear ghost nodes at the edges).
//! Its interpolation error is measured against the direct model at seeded random points and reported.
//! Tables are cached on disk under a key that hashes every input of the model (see [`LutModel::build_or_load`]).
use super::forward::PanelForwardModel;
use crate::error::{ChimesError, Result};
use crate::io::atomic::write_atomic;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Interpolation error of a LUT against the direct model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LutError {
    /// Number of random test points.
    pub test_points: usize,
    /// Largest |LUT − direct| / direct over all panels, bands and points.
    pub max_relative: f64,
    /// RMS of the relative error.
    pub rms_relative: f64,
    /// Largest absolute error, W m⁻² sr⁻¹ µm⁻¹.
    pub max_abs_w_m2_sr_um: f64,
}

/// How a LUT came to be (for the report).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LutInfo {
    /// Nodes per parameter.
    pub nodes: Vec<usize>,
    /// Hex SHA-256 cache key.
    pub key: String,
    /// Cache file, if any.
    pub path: Option<PathBuf>,
    /// True when read from the cache instead of built.
    pub from_cache: bool,
    /// Build time, s (0 when from the cache).
    pub build_time_s: f64,
    /// Measured interpolation error.
    pub error: Option<LutError>,
}

/// The LUT forward model.
pub struct LutModel {
    names: Vec<String>,
    bounds: Vec<(f64, f64)>,
    nodes: Vec<usize>,
    n_panels: usize,
    n_bands: usize,
    values: Vec<f64>,
    info: LutInfo,
    /// Fixed (not free) parameters of the direct model the table was made from, as
    /// [`PanelForwardModel::fixed_param`] reports them.
    fixed: Vec<(String, f64)>,
}

/// Fixed parameters a LUT remembers from its direct model (used by the identifiability report).
const REMEMBERED_FIXED: [&str; 1] = [super::identifiability::REFF];

const MAGIC: &[u8; 10] = b"CHIMESLUT1";
const MAX_DIM: usize = 6;

/// Catmull–Rom weights of the 4 nodes i−1..i+2 around `t` ∈ [0, 1], with ghost nodes −1 and n folded
/// into their neighbours by linear extrapolation (f₋₁ = 2f₀ − f₁). Returns (node, weight) pairs.
fn axis_weights(x: f64, lo: f64, hi: f64, n: usize) -> [(usize, f64); 4] {
    let u = ((x - lo) / (hi - lo) * (n - 1) as f64).clamp(0.0, (n - 1) as f64);
    let i = (u.floor() as usize).min(n - 2);
    let t = u - i as f64;
    let (t2, t3) = (t * t, t * t * t);
    let w = [
        0.5 * (-t3 + 2.0 * t2 - t),
        0.5 * (3.0 * t3 - 5.0 * t2 + 2.0),
        0.5 * (-3.0 * t3 + 4.0 * t2 + t),
        0.5 * (t3 - t2),
    ];
    let mut out = [(i, w[1]), (i + 1, w[2]), (i, 0.0), (i + 1, 0.0)];
    // node i−1
    if i >= 1 {
        out[2] = (i - 1, w[0]);
    } else {
        out[0].1 += 2.0 * w[0];
        out[1].1 -= w[0];
    }
    // node i+2
    if i + 2 < n {
        out[3] = (i + 2, w[3]);
    } else {
        out[1].1 += 2.0 * w[3];
        out[0].1 -= w[3];
    }
    out
}

impl LutModel {
    /// Build by evaluating `inner` at every node (in parallel). `nodes[i] ≥ 2` per parameter.
    pub fn build(
        inner: &dyn PanelForwardModel,
        bounds: &[(f64, f64)],
        nodes: &[usize],
    ) -> Result<Self> {
        let d = inner.param_names().len();
        if d == 0 || d > MAX_DIM || bounds.len() != d || nodes.len() != d {
            return Err(ChimesError::invalid(
                "forward.lut_nodes",
                format!(
                    "a LUT needs 1–{MAX_DIM} parameters with bounds and a node count each (got {d})"
                ),
            ));
        }
        if let Some(i) = nodes.iter().position(|&n| n < 2) {
            return Err(ChimesError::invalid(
                "forward.lut_nodes",
                format!("parameter {} needs ≥ 2 nodes", i + 1),
            ));
        }
        let t0 = Instant::now();
        let n_out = inner.n_panels() * inner.n_bands();
        let total: usize = nodes.iter().product();
        let mut values = vec![0.0; total * n_out];
        let node_point = |mut k: usize| -> Vec<f64> {
            let mut p = vec![0.0; d];
            for j in (0..d).rev() {
                let n = nodes[j];
                let (lo, hi) = bounds[j];
                p[j] = lo + (hi - lo) * (k % n) as f64 / (n - 1) as f64;
                k /= n;
            }
            p
        };
        values
            .par_chunks_mut(n_out)
            .enumerate()
            .try_for_each(|(k, out)| {
                let mut scratch = vec![0.0; inner.scratch_len()];
                inner.band_radiance_into(&node_point(k), &mut scratch, out)
            })?;
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(ChimesError::Numerical(format!(
                "LUT node {:?} gave a non-finite radiance",
                node_point(i / n_out)
            )));
        }
        Ok(Self {
            names: inner.param_names().to_vec(),
            bounds: bounds.to_vec(),
            nodes: nodes.to_vec(),
            n_panels: inner.n_panels(),
            n_bands: inner.n_bands(),
            values,
            fixed: Vec::new(),
            info: LutInfo {
                nodes: nodes.to_vec(),
                key: String::new(),
                path: None,
                from_cache: false,
                build_time_s: t0.elapsed().as_secs_f64(),
                error: None,
            },
        })
    }

    /// Report information (nodes, key, cache, build time, measured error).
    pub fn info(&self) -> &LutInfo {
        &self.info
    }

    /// Measure the interpolation error against `inner` at `n` seeded random points inside the box.
    pub fn measure_error(
        &mut self,
        inner: &dyn PanelForwardModel,
        n: usize,
        seed: u64,
    ) -> Result<LutError> {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
        let n_out = self.n_panels * self.n_bands;
        let (mut direct, mut lut) = (vec![0.0; n_out], vec![0.0; n_out]);
        let mut scratch = vec![0.0; inner.scratch_len().max(self.scratch_len())];
        let (mut max_rel, mut sum2, mut count, mut max_abs) = (0.0f64, 0.0, 0usize, 0.0f64);
        for _ in 0..n {
            let p: Vec<f64> = self
                .bounds
                .iter()
                .map(|&(lo, hi)| rng.random_range(lo..hi))
                .collect();
            inner.band_radiance_into(&p, &mut scratch, &mut direct)?;
            self.band_radiance_into(&p, &mut scratch, &mut lut)?;
            for (a, b) in direct.iter().zip(&lut) {
                let e = (b - a).abs();
                max_abs = max_abs.max(e);
                if a.abs() > 1e-6 {
                    let r = e / a.abs();
                    max_rel = max_rel.max(r);
                    sum2 += r * r;
                    count += 1;
                }
            }
        }
        let err = LutError {
            test_points: n,
            max_relative: max_rel,
            rms_relative: (sum2 / count.max(1) as f64).sqrt(),
            max_abs_w_m2_sr_um: max_abs,
        };
        self.info.error = Some(err.clone());
        Ok(err)
    }

    /// SHA-256 key over every input of the table: `key_material` (the serialised atmosphere, panels and
    /// sensor), the model description, names, bounds, nodes and the chimes version.
    pub fn cache_key(
        inner: &dyn PanelForwardModel,
        bounds: &[(f64, f64)],
        nodes: &[usize],
        key_material: &str,
    ) -> String {
        let mut h = Sha256::new();
        h.update(env!("CARGO_PKG_VERSION").as_bytes());
        h.update(key_material.as_bytes());
        h.update(inner.describe().as_bytes());
        for n in inner.param_names() {
            h.update(n.as_bytes());
            h.update(b"\0");
        }
        for (lo, hi) in bounds {
            h.update(lo.to_le_bytes());
            h.update(hi.to_le_bytes());
        }
        for n in nodes {
            h.update((*n as u64).to_le_bytes());
        }
        h.finalize().iter().map(|b| format!("{b:02x}")).collect()
    }

    /// Load the table for this key from `cache_dir` or build (and store) it; the error is measured in both
    /// cases at `test_points` random points.
    pub fn build_or_load(
        inner: &dyn PanelForwardModel,
        bounds: &[(f64, f64)],
        nodes: &[usize],
        cache_dir: Option<&Path>,
        key_material: &str,
        test_points: usize,
    ) -> Result<Self> {
        let key = Self::cache_key(inner, bounds, nodes, key_material);
        let path = cache_dir.map(|d| d.join(format!("lut-{}.bin", &key[..16])));
        let mut lut = match path.as_deref().filter(|p| p.exists()) {
            Some(p) => match Self::load(p, &key, inner, bounds) {
                Ok(l) => l,
                Err(_) => Self::build(inner, bounds, nodes)?, // stale or foreign file: rebuild
            },
            None => Self::build(inner, bounds, nodes)?,
        };
        lut.info.key = key;
        lut.info.path = path.clone();
        lut.fixed = REMEMBERED_FIXED
            .iter()
            .filter_map(|n| inner.fixed_param(n).map(|v| (n.to_string(), v)))
            .collect();
        if let (Some(p), false) = (&path, lut.info.from_cache) {
            lut.save(p)?;
        }
        lut.measure_error(inner, test_points, 0x1u64)?;
        Ok(lut)
    }

    /// Write the table (atomically).
    pub fn save(&self, path: &Path) -> Result<()> {
        let mut b = Vec::with_capacity(self.values.len() * 8 + 256);
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(self.info.key.as_bytes());
        for v in [self.nodes.len(), self.n_panels, self.n_bands] {
            b.extend_from_slice(&(v as u64).to_le_bytes());
        }
        for &n in &self.nodes {
            b.extend_from_slice(&(n as u64).to_le_bytes());
        }
        for v in &self.values {
            b.extend_from_slice(&v.to_le_bytes());
        }
        write_atomic(path, &b).map(|_| ())
    }

    /// Read a table written by [`LutModel::save`] whose key is `key`.
    fn load(
        path: &Path,
        key: &str,
        inner: &dyn PanelForwardModel,
        bounds: &[(f64, f64)],
    ) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| ChimesError::io(path, e))?;
        let bad = |m: &str| ChimesError::format(path, "header", m.to_string());
        let head = MAGIC.len() + key.len();
        if bytes.len() < head + 24
            || &bytes[..MAGIC.len()] != MAGIC
            || &bytes[MAGIC.len()..head] != key.as_bytes()
        {
            return Err(bad("not a LUT for these inputs"));
        }
        let mut words = bytes[head..].chunks_exact(8).map(|c| {
            let mut a = [0u8; 8];
            a.copy_from_slice(c);
            a
        });
        let mut next_u = || {
            words
                .next()
                .map(|a| u64::from_le_bytes(a) as usize)
                .ok_or_else(|| bad("truncated"))
        };
        let (d, n_panels, n_bands) = (next_u()?, next_u()?, next_u()?);
        if d != inner.param_names().len()
            || d != bounds.len()
            || n_panels != inner.n_panels()
            || n_bands != inner.n_bands()
        {
            return Err(bad("shape differs from the model"));
        }
        let nodes = (0..d).map(|_| next_u()).collect::<Result<Vec<_>>>()?;
        let total: usize = nodes.iter().product::<usize>() * n_panels * n_bands;
        let start = head + 8 * (3 + d);
        if bytes.len() != start + 8 * total {
            return Err(bad("truncated"));
        }
        let values = bytes[start..]
            .chunks_exact(8)
            .map(|c| {
                let mut a = [0u8; 8];
                a.copy_from_slice(c);
                f64::from_le_bytes(a)
            })
            .collect();
        Ok(Self {
            names: inner.param_names().to_vec(),
            bounds: bounds.to_vec(),
            nodes: nodes.clone(),
            n_panels,
            n_bands,
            values,
            fixed: Vec::new(),
            info: LutInfo {
                nodes,
                key: key.into(),
                path: Some(path.into()),
                from_cache: true,
                build_time_s: 0.0,
                error: None,
            },
        })
    }
}

impl PanelForwardModel for LutModel {
    fn param_names(&self) -> &[String] {
        &self.names
    }
    fn fixed_param(&self, name: &str) -> Option<f64> {
        self.fixed.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
    }
    fn n_panels(&self) -> usize {
        self.n_panels
    }
    fn n_bands(&self) -> usize {
        self.n_bands
    }
    fn band_radiance_into(
        &self,
        params: &[f64],
        _scratch: &mut [f64],
        out: &mut [f64],
    ) -> Result<()> {
        let d = self.nodes.len();
        let mut w = [[(0usize, 0.0f64); 4]; MAX_DIM];
        for j in 0..d {
            let (lo, hi) = self.bounds[j];
            let tol = 1e-9 * (hi - lo);
            if !(params[j] >= lo - tol && params[j] <= hi + tol) {
                return Err(ChimesError::invalid(
                    self.names[j].as_str(),
                    format!("{} is outside the LUT range [{lo}, {hi}]", params[j]),
                ));
            }
            w[j] = axis_weights(params[j], lo, hi, self.nodes[j]);
        }
        let n_out = self.n_panels * self.n_bands;
        out[..n_out].fill(0.0);
        let combos = 4usize.pow(d as u32);
        for c in 0..combos {
            let (mut idx, mut weight, mut cc) = (0usize, 1.0f64, c);
            for j in 0..d {
                let (node, wj) = w[j][cc % 4];
                cc /= 4;
                weight *= wj;
                idx = idx * self.nodes[j] + node;
            }
            if weight == 0.0 {
                continue;
            }
            let row = &self.values[idx * n_out..(idx + 1) * n_out];
            for (o, v) in out[..n_out].iter_mut().zip(row) {
                *o += weight * v;
            }
        }
        Ok(())
    }
    fn describe(&self) -> String {
        format!("LUT {:?} nodes over {}", self.nodes, self.names.join(", "))
    }
}
