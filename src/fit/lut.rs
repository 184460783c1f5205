//! A look-up table of panel band radiance over the free parameters, built once from the direct forward
//! model and interpolated (tensor-product cubic Hermite with fourth-order slopes, C¹, O(h⁴)) on a
//! uniform grid of physics-led coordinates ([`super::lut_axes`]: ln δ of eq. 25 and R within the box
//! for a free (Cw, R) pair).
//!
//! Node counts come from a measured criterion ([`NodeRule::Adaptive`]): the direct model is evaluated at
//! the midpoints between neighbouring nodes along each axis, and an axis whose largest relative error
//! there exceeds the tolerance is refined by halving its spacing — the midpoints just evaluated become
//! its new nodes, so no evaluation is wasted. Nodes are solved in parallel (rayon). The interpolation
//! error is also measured against the direct model at seeded random points on every load, and reported.
//! Tables are cached on disk under a key that hashes every input (see [`LutModel::build_or_load`]).
use super::forward::PanelForwardModel;
use super::lut_axes::LutCoords;
use crate::error::{ChimesError, Result};
use crate::io::atomic::write_atomic;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::HashMap;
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

/// How the node counts are chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NodeRule {
    /// These counts per axis (`[forward] lut_nodes`).
    Fixed(Vec<usize>),
    /// Start from `start` nodes per axis and halve the spacing of every axis whose predicted error exceeds
    /// `tolerance`, up to `max_nodes` per axis. The largest relative error at the midpoints between nodes
    /// is measured against the direct model; the finished table takes those midpoints as nodes, so its
    /// error is predicted from the measured one and the convergence order observed between the last two
    /// levels of that axis (e_fine ≈ e_mid / 2^p, p between 1 and 4; 2 before a second level exists).
    Adaptive {
        start: Vec<usize>,
        tolerance: f64,
        max_nodes: usize,
    },
}

/// How a LUT came to be (for the report).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LutInfo {
    /// Nodes per axis.
    pub nodes: Vec<usize>,
    /// What each axis holds (`ln δ (eq. 25)`, `cloud.thickness_km within the box at δ`, …).
    #[serde(default)]
    pub axes: Vec<String>,
    /// Midpoint tolerance of an adaptive table.
    #[serde(default)]
    pub tolerance: Option<f64>,
    /// Largest relative error against the direct model at the midpoints between neighbouring nodes along
    /// each axis (the refinement criterion), measured when the table was built, over the bands the
    /// objective uses.
    #[serde(default)]
    pub midpoint_error: Vec<f64>,
    /// Nodes of the grid whose midpoint error that is, when the table then took those midpoints as
    /// nodes (so its own error is below it).
    #[serde(default)]
    pub verified_nodes: Option<Vec<usize>>,
    /// Predicted largest relative error of the finished table per axis (see [`NodeRule::Adaptive`]).
    #[serde(default)]
    pub predicted_error: Vec<f64>,
    /// Direct-model evaluations the build took (nodes and midpoints).
    #[serde(default)]
    pub evaluations: usize,
    /// Hex SHA-256 cache key.
    pub key: String,
    /// Cache file, if any.
    pub path: Option<PathBuf>,
    /// True when read from the cache instead of built.
    pub from_cache: bool,
    /// Build time, s (of the original build when read from the cache).
    pub build_time_s: f64,
    /// Interpolation error at random points, measured against the direct model on this load.
    pub error: Option<LutError>,
}

/// The LUT forward model.
pub struct LutModel {
    names: Vec<String>,
    coords: LutCoords,
    nodes: Vec<usize>,
    n_panels: usize,
    n_bands: usize,
    values: Vec<f64>,
    /// Outputs the errors are measured over (all when empty).
    used: Vec<bool>,
    info: LutInfo,
    /// Fixed (not free) parameters of the direct model the table was made from, as
    /// [`PanelForwardModel::fixed_param`] reports them.
    fixed: Vec<(String, f64)>,
}

/// Fixed parameters a LUT remembers from its direct model (used by the identifiability report).
const REMEMBERED_FIXED: [&str; 1] = [super::identifiability::REFF];

const MAGIC: &[u8; 10] = b"CHIMESLUT2";
const MAX_DIM: usize = 6;
/// Halvings of an axis spacing at most (the refinement lattice's resolution).
const MAX_LEVEL: u32 = 8;

/// Nodes one axis weight touches at most.
const STENCIL: usize = 6;

/// Weights of the nodes around unit coordinate `u` ∈ [0, 1] on `n` nodes: cubic Hermite on the cell
/// [i, i+1] with node slopes from the fourth-order five-point difference
/// m_j = (f_{j−2} − 8 f_{j−1} + 8 f_{j+1} − f_{j+2}) / 12. The interpolant is C¹ and exact for cubics, and
/// its error is O(h⁴) everywhere with the leading term largest at the cell midpoint — so the midpoint
/// criterion of [`NodeRule::Adaptive`] measures the worst case (Catmull–Rom's 3-point slopes leave an
/// O(h³) term that vanishes at midpoints and was blind to it). Nodes beyond an edge are the cubic
/// (quadratic, linear for fewer nodes) Lagrange extrapolation of the nearest four.
/// Returns (node, weight) pairs over at most [`STENCIL`] distinct nodes.
fn axis_weights(u: f64, n: usize) -> [(usize, f64); STENCIL] {
    let u = (u * (n - 1) as f64).clamp(0.0, (n - 1) as f64);
    let i = (u.floor() as usize).min(n - 2);
    let t = u - i as f64;
    let (t2, t3) = (t * t, t * t * t);
    let (h00, h10) = (2.0 * t3 - 3.0 * t2 + 1.0, t3 - 2.0 * t2 + t);
    let (h01, h11) = (-2.0 * t3 + 3.0 * t2, t3 - t2);
    // weights on the virtual nodes i−2 ..= i+3
    let d = [1.0 / 12.0, -8.0 / 12.0, 0.0, 8.0 / 12.0, -1.0 / 12.0];
    let mut v = [0.0; 6];
    v[2] += h00;
    v[3] += h01;
    for k in 0..5 {
        v[k] += h10 * d[k]; // slope at node i: nodes i−2..=i+2
        v[k + 1] += h11 * d[k]; // slope at node i+1: nodes i−1..=i+3
    }
    let m = n.min(4);
    // Lagrange weight of node j among 0..m at position x (node units)
    let lagrange = |j: usize, x: f64| -> f64 {
        (0..m)
            .filter(|&k| k != j)
            .map(|k| (x - k as f64) / (j as f64 - k as f64))
            .product()
    };
    let mut out = [(i, 0.0); STENCIL];
    let mut used = 0;
    let mut add = |node: usize, w: f64| {
        if let Some(e) = out[..used].iter_mut().find(|e| e.0 == node) {
            e.1 += w;
        } else {
            out[used] = (node, w);
            used += 1;
        }
    };
    for (k, &w) in v.iter().enumerate() {
        let x = i as isize - 2 + k as isize;
        if w == 0.0 {
            continue;
        }
        if x < 0 {
            for j in 0..m {
                add(j, w * lagrange(j, x as f64));
            }
        } else if x as usize >= n {
            let mirrored = (n - 1) as f64 - x as f64;
            for j in 0..m {
                add(n - 1 - j, w * lagrange(j, mirrored));
            }
        } else {
            add(x as usize, w);
        }
    }
    out
}

/// Tensor-product interpolation of node rows `values` (`n_out` each, row-major over `nodes`) at `u`.
fn interpolate(nodes: &[usize], values: &[f64], n_out: usize, u: &[f64], out: &mut [f64]) {
    let d = nodes.len();
    let mut w = [[(0usize, 0.0f64); STENCIL]; MAX_DIM];
    for j in 0..d {
        w[j] = axis_weights(u[j], nodes[j]);
    }
    out[..n_out].fill(0.0);
    for c in 0..STENCIL.pow(d as u32) {
        let (mut idx, mut weight, mut cc) = (0usize, 1.0f64, c);
        for j in 0..d {
            let (node, wj) = w[j][cc % STENCIL];
            cc /= STENCIL;
            weight *= wj;
            idx = idx * nodes[j] + node;
        }
        if weight == 0.0 {
            continue;
        }
        let row = &values[idx * n_out..(idx + 1) * n_out];
        for (o, v) in out[..n_out].iter_mut().zip(row) {
            *o += weight * v;
        }
    }
}

/// Running comparison of LUT against direct radiance.
#[derive(Default)]
struct Discrepancy {
    max_rel: f64,
    sum2: f64,
    count: usize,
    max_abs: f64,
}

impl Discrepancy {
    fn to_error(&self, test_points: usize) -> LutError {
        LutError {
            test_points,
            max_relative: self.max_rel,
            rms_relative: (self.sum2 / self.count.max(1) as f64).sqrt(),
            max_abs_w_m2_sr_um: self.max_abs,
        }
    }

    /// Accumulate the outputs `used` marks (all when empty).
    fn add(&mut self, direct: &[f64], lut: &[f64], used: &[bool]) {
        for (k, (a, b)) in direct.iter().zip(lut).enumerate() {
            if !used.is_empty() && !used[k] {
                continue;
            }
            let e = (b - a).abs();
            self.max_abs = self.max_abs.max(e);
            if a.abs() > 1e-6 {
                let r = e / a.abs();
                self.max_rel = self.max_rel.max(r);
                self.sum2 += r * r;
                self.count += 1;
            }
        }
    }
}

/// A point of the refinement lattice: per axis an index at the finest resolution
/// (`(start − 1)·2^MAX_LEVEL` intervals).
type Key = [u32; MAX_DIM];

/// Direct-model rows at lattice points, evaluated in parallel as needed.
struct Evaluated<'a> {
    inner: &'a dyn PanelForwardModel,
    coords: &'a LutCoords,
    start: Vec<usize>,
    rows: HashMap<Key, Vec<f64>>,
}

impl Evaluated<'_> {
    fn unit(&self, k: &Key) -> Vec<f64> {
        (0..self.start.len())
            .map(|j| k[j] as f64 / (((self.start[j] - 1) as u64) << MAX_LEVEL) as f64)
            .collect()
    }

    /// Evaluate every key not yet known (in parallel; deterministic whatever the thread count).
    fn ensure(&mut self, keys: &[Key]) -> Result<()> {
        let mut todo: Vec<Key> = keys
            .iter()
            .filter(|k| !self.rows.contains_key(*k))
            .copied()
            .collect();
        todo.sort_unstable();
        todo.dedup();
        let n_out = self.inner.n_panels() * self.inner.n_bands();
        let rows = todo
            .par_iter()
            .map_init(
                || vec![0.0; self.inner.scratch_len()],
                |scratch, k| {
                    let p = self.coords.from_unit(&self.unit(k));
                    let mut out = vec![0.0; n_out];
                    self.inner.band_radiance_into(&p, scratch, &mut out)?;
                    if out.iter().any(|v| !v.is_finite()) {
                        return Err(ChimesError::Numerical(format!(
                            "LUT node {p:?} gave a non-finite radiance"
                        )));
                    }
                    Ok(out)
                },
            )
            .collect::<Result<Vec<_>>>()?;
        self.rows.extend(todo.into_iter().zip(rows));
        Ok(())
    }

    /// Keys of the grid with `levels`, row-major.
    fn grid_keys(&self, levels: &[u32]) -> Vec<Key> {
        let d = self.start.len();
        let n: Vec<usize> = (0..d).map(|j| nodes_at(self.start[j], levels[j])).collect();
        let total: usize = n.iter().product();
        (0..total)
            .map(|mut c| {
                let mut k = [0u32; MAX_DIM];
                for j in (0..d).rev() {
                    k[j] = ((c % n[j]) as u32) << (MAX_LEVEL - levels[j]);
                    c /= n[j];
                }
                k
            })
            .collect()
    }

    /// Midpoints between neighbouring nodes along axis `j` of the grid with `levels`.
    fn midpoint_keys(&self, levels: &[u32], j: usize) -> Vec<Key> {
        let step = 1u32 << (MAX_LEVEL - levels[j]);
        self.grid_keys(levels)
            .into_iter()
            .filter(|k| k[j] / step + 1 < nodes_at(self.start[j], levels[j]) as u32)
            .map(|mut k| {
                k[j] += step / 2;
                k
            })
            .collect()
    }

    fn table(&self, levels: &[u32]) -> Vec<f64> {
        self.grid_keys(levels)
            .iter()
            .flat_map(|k| self.rows[k].iter().copied())
            .collect()
    }
}

/// Seed of the random check points.
const CHECK_SEED: u64 = 0x1;

/// `n` seeded uniform points in the box.
fn random_points(bounds: &[(f64, f64)], n: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            bounds
                .iter()
                .map(|&(lo, hi)| rng.random_range(lo..hi))
                .collect()
        })
        .collect()
}

/// Direct-model rows at `points` (in parallel).
fn direct_rows(inner: &dyn PanelForwardModel, points: &[Vec<f64>]) -> Result<Vec<Vec<f64>>> {
    let n_out = inner.n_panels() * inner.n_bands();
    points
        .par_iter()
        .map_init(
            || vec![0.0; inner.scratch_len()],
            |scratch, p| {
                let mut out = vec![0.0; n_out];
                inner.band_radiance_into(p, scratch, &mut out)?;
                Ok(out)
            },
        )
        .collect()
}

/// Nodes of an axis that starts with `start` nodes after `level` halvings of its spacing.
fn nodes_at(start: usize, level: u32) -> usize {
    ((start - 1) << level) + 1
}

impl LutModel {
    /// Build by evaluating `inner` at the nodes chosen by `rule` on the axes `coords` (in parallel).
    ///
    /// `used` marks the outputs (panel-major, `p * n_bands + b`) the objective uses; the errors are
    /// measured over those (all outputs when empty): a band left out of the fit (a saturated absorption
    /// band with near-zero radiance) must not drive the node count.
    /// `test_points` seeded random points check the finished table against the direct model (and
    /// steer the refinement of an adaptive one); their error is in [`LutInfo::error`].
    pub fn build(
        inner: &dyn PanelForwardModel,
        coords: &LutCoords,
        rule: &NodeRule,
        used: &[bool],
        test_points: usize,
    ) -> Result<Self> {
        let d = inner.param_names().len();
        let start = match rule {
            NodeRule::Fixed(n) => n.clone(),
            NodeRule::Adaptive { start, .. } => start.clone(),
        };
        if d == 0 || d > MAX_DIM || coords.dim() != d || start.len() != d {
            return Err(ChimesError::invalid(
                "forward.lut_nodes",
                format!(
                    "a LUT needs 1–{MAX_DIM} parameters with bounds and a node count each (got {d})"
                ),
            ));
        }
        if let Some(i) = start.iter().position(|&n| !(2..=1 << 16).contains(&n)) {
            return Err(ChimesError::invalid(
                "forward.lut_nodes",
                format!("parameter {} needs 2 to 65536 nodes", i + 1),
            ));
        }
        let t0 = Instant::now();
        let mut ev = Evaluated {
            inner,
            coords,
            start: start.clone(),
            rows: HashMap::new(),
        };
        let mut levels = vec![0u32; d];
        let mut midpoint_error = Vec::new();
        let mut tolerance = None;
        let mut verified_nodes: Option<Vec<usize>> = None;
        let mut checked: Option<LutError> = None;
        let mut predicted_error = Vec::new();
        // midpoint error of each axis at its previous level (for the observed convergence order)
        let mut previous: Vec<Option<f64>> = vec![None; d];
        let n_out = inner.n_panels() * inner.n_bands();
        if let NodeRule::Adaptive {
            tolerance: tol,
            max_nodes,
            ..
        } = rule
        {
            tolerance = Some(*tol);
            // the finished table is also checked at seeded random points before it is accepted: where
            // the predicted error was optimistic, the axis with the largest one is refined further
            let checks = random_points(&coords.bounds, test_points, CHECK_SEED);
            let check_rows = direct_rows(inner, &checks)?;
            loop {
                loop {
                    let nodes: Vec<usize> = (0..d).map(|j| nodes_at(start[j], levels[j])).collect();
                    let mut keys = ev.grid_keys(&levels);
                    let mids: Vec<Vec<Key>> =
                        (0..d).map(|j| ev.midpoint_keys(&levels, j)).collect();
                    keys.extend(mids.iter().flatten());
                    ev.ensure(&keys)?;
                    let values = ev.table(&levels);
                    let mut lut = vec![0.0; n_out];
                    midpoint_error = mids
                        .iter()
                        .map(|m| {
                            let mut e = Discrepancy::default();
                            for k in m {
                                interpolate(&nodes, &values, n_out, &ev.unit(k), &mut lut);
                                e.add(&ev.rows[k], &lut, used);
                            }
                            e.max_rel
                        })
                        .collect();
                    predicted_error = (0..d)
                        .map(|j| {
                            let e = midpoint_error[j];
                            let order = match previous[j] {
                                Some(p) if p > 0.0 && e > 0.0 => (p / e).log2().clamp(1.0, 4.0),
                                _ => 2.0,
                            };
                            e / 2f64.powf(order)
                        })
                        .collect();
                    let mut refined = false;
                    for j in 0..d {
                        if predicted_error[j] > *tol
                            && levels[j] < MAX_LEVEL
                            && nodes_at(start[j], levels[j] + 1) <= *max_nodes
                        {
                            previous[j] = Some(midpoint_error[j]);
                            levels[j] += 1;
                            refined = true;
                        }
                    }
                    if !refined {
                        break;
                    }
                }
                let verified = levels.clone();
                // The verified midpoints are direct-model values: an axis whose midpoints exist at every
                // node of the others becomes twice as fine at no cost (its error then well below the
                // verified bound, O(h⁴)); the reported midpoint error stays that of the verified grid.
                for j in 0..d {
                    let mut finer = levels.clone();
                    finer[j] += 1;
                    if levels[j] < MAX_LEVEL
                        && ev.grid_keys(&finer).iter().all(|k| ev.rows.contains_key(k))
                    {
                        levels = finer;
                    }
                }
                let nodes: Vec<usize> = (0..d).map(|j| nodes_at(start[j], levels[j])).collect();
                let values = ev.table(&levels);
                let mut e = Discrepancy::default();
                let (mut lut, mut u) = (vec![0.0; n_out], [0.0; MAX_DIM]);
                for (p, row) in checks.iter().zip(&check_rows) {
                    coords.to_unit(p, &mut u);
                    interpolate(&nodes, &values, n_out, &u[..d], &mut lut);
                    e.add(row, &lut, used);
                }
                let refinable = |j: usize| {
                    verified[j] < MAX_LEVEL && nodes_at(start[j], verified[j] + 1) <= *max_nodes
                };
                let worst = (0..d)
                    .filter(|&j| refinable(j))
                    .max_by(|&a, &b| predicted_error[a].total_cmp(&predicted_error[b]));
                match worst {
                    Some(j) if e.max_rel > *tol => {
                        previous[j] = Some(midpoint_error[j]);
                        levels = verified;
                        levels[j] += 1;
                    }
                    _ => {
                        checked = Some(e.to_error(checks.len()));
                        if levels != verified {
                            verified_nodes =
                                Some((0..d).map(|k| nodes_at(start[k], verified[k])).collect());
                        }
                        break;
                    }
                }
            }
        } else {
            ev.ensure(&ev.grid_keys(&levels))?;
        }
        let nodes: Vec<usize> = (0..d).map(|j| nodes_at(start[j], levels[j])).collect();
        let mut lut = Self {
            names: inner.param_names().to_vec(),
            coords: coords.clone(),
            values: ev.table(&levels),
            used: used.to_vec(),
            n_panels: inner.n_panels(),
            n_bands: inner.n_bands(),
            fixed: Vec::new(),
            info: LutInfo {
                axes: coords.axis_names(inner.param_names()),
                tolerance,
                midpoint_error,
                verified_nodes,
                predicted_error,
                evaluations: ev.rows.len(),
                nodes: nodes.clone(),
                key: String::new(),
                path: None,
                from_cache: false,
                build_time_s: t0.elapsed().as_secs_f64(),
                error: None,
            },
            nodes,
        };
        match checked {
            Some(e) => lut.info.error = Some(e),
            None => {
                lut.measure_error(inner, test_points, CHECK_SEED)?;
            }
        }
        Ok(lut)
    }

    /// Report information (nodes, key, cache, build time, measured error).
    pub fn info(&self) -> &LutInfo {
        &self.info
    }

    /// Measure the interpolation error against `inner` at `n` seeded random points inside the box (the
    /// direct evaluations run in parallel; the points do not depend on the thread count).
    pub fn measure_error(
        &mut self,
        inner: &dyn PanelForwardModel,
        n: usize,
        seed: u64,
    ) -> Result<LutError> {
        let points = random_points(&self.coords.bounds, n, seed);
        let n_out = self.n_panels * self.n_bands;
        let pairs = points
            .par_iter()
            .map_init(
                || vec![0.0; inner.scratch_len().max(self.scratch_len())],
                |scratch, p| -> Result<(Vec<f64>, Vec<f64>)> {
                    let (mut direct, mut lut) = (vec![0.0; n_out], vec![0.0; n_out]);
                    inner.band_radiance_into(p, scratch, &mut direct)?;
                    self.band_radiance_into(p, scratch, &mut lut)?;
                    Ok((direct, lut))
                },
            )
            .collect::<Result<Vec<_>>>()?;
        let mut e = Discrepancy::default();
        for (direct, lut) in &pairs {
            e.add(direct, lut, &self.used);
        }
        let err = e.to_error(n);
        self.info.error = Some(err.clone());
        Ok(err)
    }

    /// SHA-256 key over every input of the table: `key_material` (the serialised atmosphere, panels and
    /// sensor), the model description, names, axes, node rule and the chimes version.
    pub fn cache_key(
        inner: &dyn PanelForwardModel,
        coords: &LutCoords,
        rule: &NodeRule,
        key_material: &str,
        used: &[bool],
    ) -> String {
        let mut h = Sha256::new();
        h.update(env!("CARGO_PKG_VERSION").as_bytes());
        h.update(MAGIC);
        h.update(key_material.as_bytes());
        h.update(inner.describe().as_bytes());
        for n in inner.param_names() {
            h.update(n.as_bytes());
            h.update(b"\0");
        }
        h.update(serde_json::to_string(coords).unwrap_or_default().as_bytes());
        h.update(serde_json::to_string(rule).unwrap_or_default().as_bytes());
        // the used bands decide the node counts of an adaptive table
        if matches!(rule, NodeRule::Adaptive { .. }) {
            h.update(
                used.iter()
                    .map(|&u| if u { b'1' } else { b'0' })
                    .collect::<Vec<u8>>(),
            );
        }
        h.finalize().iter().map(|b| format!("{b:02x}")).collect()
    }

    /// Load the table for this key from `cache_dir` or build (and store) it; the error at `test_points`
    /// random points is measured against `inner` in both cases.
    pub fn build_or_load(
        inner: &dyn PanelForwardModel,
        coords: &LutCoords,
        rule: &NodeRule,
        cache_dir: Option<&Path>,
        key_material: &str,
        test_points: usize,
        used: &[bool],
    ) -> Result<Self> {
        let key = Self::cache_key(inner, coords, rule, key_material, used);
        let path = cache_dir.map(|d| d.join(format!("lut-{}.bin", &key[..16])));
        let mut lut = match path.as_deref().filter(|p| p.exists()) {
            Some(p) => match Self::load(p, &key, inner, coords) {
                Ok(l) => l,
                // stale or foreign file: rebuild
                Err(_) => Self::build(inner, coords, rule, used, test_points)?,
            },
            None => Self::build(inner, coords, rule, used, test_points)?,
        };
        lut.used = used.to_vec();
        lut.info.key = key;
        lut.info.path = path.clone();
        lut.fixed = REMEMBERED_FIXED
            .iter()
            .filter_map(|n| inner.fixed_param(n).map(|v| (n.to_string(), v)))
            .collect();
        if let (Some(p), false) = (&path, lut.info.from_cache) {
            lut.save(p)?;
        }
        if lut.info.from_cache {
            lut.measure_error(inner, test_points, CHECK_SEED)?;
        }
        Ok(lut)
    }

    /// Write the table (atomically): magic, key, the build record as JSON, the node rows.
    pub fn save(&self, path: &Path) -> Result<()> {
        let record = serde_json::to_vec(&Stored::of(self))
            .map_err(|e| ChimesError::Numerical(format!("LUT record: {e}")))?;
        let mut b = Vec::with_capacity(self.values.len() * 8 + record.len() + 128);
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(self.info.key.as_bytes());
        b.extend_from_slice(&(record.len() as u64).to_le_bytes());
        b.extend_from_slice(&record);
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
        coords: &LutCoords,
    ) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| ChimesError::io(path, e))?;
        let bad = |m: &str| ChimesError::format(path, "header", m.to_string());
        let head = MAGIC.len() + key.len();
        if bytes.len() < head + 8
            || &bytes[..MAGIC.len()] != MAGIC
            || &bytes[MAGIC.len()..head] != key.as_bytes()
        {
            return Err(bad("not a LUT for these inputs"));
        }
        let mut len = [0u8; 8];
        len.copy_from_slice(&bytes[head..head + 8]);
        let len = u64::from_le_bytes(len) as usize;
        let start = head + 8 + len;
        let record: Stored = bytes
            .get(head + 8..start)
            .and_then(|r| serde_json::from_slice(r).ok())
            .ok_or_else(|| bad("unreadable build record"))?;
        let d = inner.param_names().len();
        if record.nodes.len() != d
            || coords.dim() != d
            || record.n_panels != inner.n_panels()
            || record.n_bands != inner.n_bands()
        {
            return Err(bad("shape differs from the model"));
        }
        let total: usize =
            record.nodes.iter().product::<usize>() * record.n_panels * record.n_bands;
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
            coords: coords.clone(),
            nodes: record.nodes.clone(),
            n_panels: record.n_panels,
            n_bands: record.n_bands,
            values,
            used: Vec::new(),
            fixed: Vec::new(),
            info: LutInfo {
                axes: coords.axis_names(inner.param_names()),
                tolerance: record.tolerance,
                midpoint_error: record.midpoint_error,
                verified_nodes: record.verified_nodes,
                predicted_error: record.predicted_error,
                evaluations: record.evaluations,
                nodes: record.nodes,
                key: key.into(),
                path: Some(path.into()),
                from_cache: true,
                build_time_s: record.build_time_s,
                error: None,
            },
        })
    }
}

/// The build record stored with the node rows.
#[derive(Serialize, Deserialize)]
struct Stored {
    nodes: Vec<usize>,
    n_panels: usize,
    n_bands: usize,
    tolerance: Option<f64>,
    midpoint_error: Vec<f64>,
    verified_nodes: Option<Vec<usize>>,
    predicted_error: Vec<f64>,
    evaluations: usize,
    build_time_s: f64,
}

impl Stored {
    fn of(l: &LutModel) -> Self {
        Self {
            nodes: l.nodes.clone(),
            n_panels: l.n_panels,
            n_bands: l.n_bands,
            tolerance: l.info.tolerance,
            midpoint_error: l.info.midpoint_error.clone(),
            verified_nodes: l.info.verified_nodes.clone(),
            predicted_error: l.info.predicted_error.clone(),
            evaluations: l.info.evaluations,
            build_time_s: l.info.build_time_s,
        }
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
        for j in 0..d {
            let (lo, hi) = self.coords.bounds[j];
            let tol = 1e-9 * (hi - lo);
            if !(params[j] >= lo - tol && params[j] <= hi + tol) {
                return Err(ChimesError::invalid(
                    self.names[j].as_str(),
                    format!("{} is outside the LUT range [{lo}, {hi}]", params[j]),
                ));
            }
        }
        let mut u = [0.0; MAX_DIM];
        self.coords.to_unit(params, &mut u);
        interpolate(
            &self.nodes,
            &self.values,
            self.n_panels * self.n_bands,
            &u[..d],
            out,
        );
        Ok(())
    }
    fn describe(&self) -> String {
        format!(
            "LUT {:?} nodes over {}",
            self.nodes,
            self.info.axes.join(" × ")
        )
    }
}

#[cfg(test)]
mod tests {
    use super::axis_weights;

    /// Weights reproduce cubics exactly on ≥ 4 nodes (edge cells included: the ghost nodes are
    /// extrapolated, not linear), quadratics on 3, lines on 2, and sum to 1.
    #[test]
    fn weights_are_exact_for_low_order_polynomials() {
        for n in [2usize, 3, 4, 5, 9] {
            let cubic = |x: f64| 0.5 + 1.5 * x - 2.5 * x * x + 3.5 * x * x * x;
            for c in 0..n - 1 {
                let u = (c as f64 + 0.5) / (n - 1) as f64;
                let v: f64 = axis_weights(u, n)
                    .iter()
                    .map(|&(j, w)| w * cubic(j as f64 / (n - 1) as f64))
                    .sum();
                if n >= 4 {
                    assert!((v - cubic(u)).abs() < 1e-12, "midpoint n {n} u {u}");
                }
            }
            let degree = (n.min(4) - 1) as i32;
            let f = |x: f64| {
                (0..=degree)
                    .map(|k| (k as f64 + 0.5) * x.powi(k))
                    .sum::<f64>()
            };
            for s in 0..=40 {
                let u = s as f64 / 40.0;
                let w = axis_weights(u, n);
                let sum: f64 = w.iter().map(|p| p.1).sum();
                let v: f64 = w
                    .iter()
                    .map(|&(j, c)| c * f(j as f64 / (n - 1) as f64))
                    .sum();
                assert!((sum - 1.0).abs() < 1e-12, "n {n} u {u}");
                assert!((v - f(u)).abs() < 1e-12, "n {n} u {u}: {v} vs {}", f(u));
                assert!(w.iter().all(|p| p.0 < n));
            }
        }
    }
}
