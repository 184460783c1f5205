//! How well the panels determine the free parameters at the optimum: finite-difference Hessian of the
//! objective, Gauss–Newton (Fisher) covariance of the χ² residuals, correlations, condition number, and
//! the degeneracy of cloud liquid water Cw and thickness R, which enter the cloud optical depth of
//! eq. 25, δ = 3 Cw R / (2 ρ r), almost only as a product. When both are free the fit reports the curve
//! of equivalent solutions Cw·R = const and suggests fitting `cloud.optical_depth` (δ, which the
//! atmosphere sources accept as a dotted parameter, applied after R and r) with R instead of (Cw, R).
use super::problem::FitProblem;
use crate::atmosphere::config::optical_depth_eq25;
use crate::error::{ChimesError, Result};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Dotted name of cloud liquid water density, g m⁻³.
pub const CW: &str = "cloud.liquid_water_g_m3";
/// Dotted name of cloud thickness, km.
pub const THICKNESS: &str = "cloud.thickness_km";
/// Dotted name of droplet effective radius, µm.
pub const REFF: &str = "cloud.effective_radius_um";
/// Dotted name of the virtual parameter cloud optical depth δ (eq. 25), replacing Cw.
pub const OPTICAL_DEPTH: &str = "cloud.optical_depth";

/// Central (one-sided at a bound) finite-difference Jacobian of `f` at `p`, step `h_rel` × range;
/// rows = outputs, columns = parameters.
pub fn fd_jacobian(
    bounds: &[(f64, f64)],
    p: &[f64],
    h_rel: f64,
    f: &mut dyn FnMut(&[f64]) -> Result<Vec<f64>>,
) -> Result<DMatrix<f64>> {
    let n = p.len();
    let mut cols: Vec<Vec<f64>> = Vec::with_capacity(n);
    let mut base: Option<Vec<f64>> = None;
    for j in 0..n {
        let (lo, hi) = bounds[j];
        let h = h_rel * (hi - lo);
        let mut q = p.to_vec();
        let col = if p[j] + h <= hi && p[j] - h >= lo {
            q[j] = p[j] + h;
            let fp = f(&q)?;
            q[j] = p[j] - h;
            let fm = f(&q)?;
            fp.iter()
                .zip(&fm)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect()
        } else {
            if base.is_none() {
                base = Some(f(p)?);
            }
            let f0 = base.as_ref().map(Vec::as_slice).unwrap_or(&[]);
            let s = if p[j] + h <= hi { h } else { -h };
            q[j] = p[j] + s;
            let f1 = f(&q)?;
            f1.iter().zip(f0).map(|(a, b)| (a - b) / s).collect()
        };
        cols.push(col);
    }
    let m = cols.first().map_or(0, Vec::len);
    Ok(DMatrix::from_fn(m, n, |i, j| cols[j][i]))
}

/// Central finite-difference Hessian of the configured objective at `p` (range-relative step `h_rel`;
/// the stencil centre is moved inside the box by 2 steps where `p` is closer to a bound).
pub fn fd_hessian(problem: &FitProblem, p: &[f64], h_rel: f64) -> Result<DMatrix<f64>> {
    let n = p.len();
    let b = problem.bounds();
    let h: Vec<f64> = b.iter().map(|(lo, hi)| h_rel * (hi - lo)).collect();
    let c: Vec<f64> = (0..n)
        .map(|j| p[j].clamp(b[j].0 + 2.0 * h[j], b[j].1 - 2.0 * h[j]))
        .collect();
    let f = |d: &[(usize, f64)]| -> Result<f64> {
        let mut q = c.clone();
        for &(j, s) in d {
            q[j] += s * h[j];
        }
        problem.objective(&q)
    };
    let f0 = f(&[])?;
    let mut hm = DMatrix::zeros(n, n);
    for i in 0..n {
        hm[(i, i)] = (f(&[(i, 1.0)])? - 2.0 * f0 + f(&[(i, -1.0)])?) / (h[i] * h[i]);
        for j in 0..i {
            let v = (f(&[(i, 1.0), (j, 1.0)])?
                - f(&[(i, 1.0), (j, -1.0)])?
                - f(&[(i, -1.0), (j, 1.0)])?
                + f(&[(i, -1.0), (j, -1.0)])?)
                / (4.0 * h[i] * h[j]);
            hm[(i, j)] = v;
            hm[(j, i)] = v;
        }
    }
    Ok(hm)
}

/// One point on the curve of equivalent (Cw, R) solutions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EquivalentPoint {
    /// Cloud thickness R, km.
    pub thickness_km: f64,
    /// Liquid water Cw = Cw*·R*/R, g m⁻³.
    pub liquid_water_g_m3: f64,
    /// Objective there (other parameters at the optimum).
    pub objective: f64,
}

/// The Cw·R = const valley through the optimum.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EquivalentCurve {
    /// The conserved product Cw·R, g m⁻³ km.
    pub product_g_m3_km: f64,
    /// Cloud optical depth δ of eq. 25 along the curve (constant when r is).
    pub optical_depth: f64,
    /// Points along the curve, R across its bounds.
    pub points: Vec<EquivalentPoint>,
}

/// The `identifiability` block of `fit.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Identifiability {
    /// Parameter names (row/column order of the matrices).
    pub names: Vec<String>,
    /// Point of evaluation.
    pub at: Vec<f64>,
    /// FD Hessian of the configured objective, in the parameters' own units.
    pub hessian: Vec<Vec<f64>>,
    /// Condition number of the Hessian with parameters scaled to their bound ranges.
    pub hessian_condition_number: f64,
    /// Gauss–Newton covariance (JᵀJ)⁻¹ of the χ² residuals (pseudo-inverse if singular).
    pub covariance: Vec<Vec<f64>>,
    /// One-sigma uncertainty from `covariance`.
    pub std_error: Vec<f64>,
    /// Parameter correlation matrix.
    pub correlation: Vec<Vec<f64>>,
    /// Condition number of JᵀJ scaled to unit diagonal (1 = independent parameters; ∞ = degenerate).
    pub condition_number: f64,
    /// True when some parameters are (nearly) degenerate.
    pub degenerate: bool,
    /// Plain-language warnings.
    pub warnings: Vec<String>,
    /// Equivalent solutions when Cw and R are both free.
    pub equivalent_curve: Option<EquivalentCurve>,
}

/// Correlation above which two parameters are called degenerate.
pub const DEGENERATE_CORRELATION: f64 = 0.95;
/// Scaled condition number above which the problem is called degenerate.
pub const DEGENERATE_CONDITION: f64 = 1e6;

fn to_rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn condition(m: &DMatrix<f64>) -> f64 {
    let sv = m.clone().svd(false, false).singular_values;
    let (mx, mn) = sv
        .iter()
        .fold((0.0f64, f64::INFINITY), |(a, b), &s| (a.max(s), b.min(s)));
    if mn <= mx * 1e-15 {
        f64::INFINITY
    } else {
        mx / mn
    }
}

/// Analyse the problem at `p` (normally the optimum).
pub fn analyse(problem: &FitProblem, p: &[f64]) -> Result<Identifiability> {
    let n = problem.dim();
    let names = problem.param_names().to_vec();
    let bounds = problem.bounds();
    let hess = fd_hessian(problem, p, 1e-3)?;
    let range: Vec<f64> = bounds.iter().map(|(lo, hi)| hi - lo).collect();
    let hess_scaled = DMatrix::from_fn(n, n, |i, j| hess[(i, j)] * range[i] * range[j]);
    let jac = fd_jacobian(bounds, p, 1e-5, &mut |q| problem.residuals(q))?;
    let jtj = jac.transpose() * &jac;
    let d: Vec<f64> = (0..n).map(|i| jtj[(i, i)].max(0.0).sqrt()).collect();
    let mut warnings = Vec::new();
    for (i, &di) in d.iter().enumerate() {
        if di == 0.0 {
            warnings.push(format!(
                "{} does not change the modelled radiance here: it is not constrained",
                names[i]
            ));
        }
    }
    // Unit-diagonal scaling makes the condition number and the correlations independent of units.
    let scaled = DMatrix::from_fn(n, n, |i, j| {
        if d[i] > 0.0 && d[j] > 0.0 {
            jtj[(i, j)] / (d[i] * d[j])
        } else {
            0.0
        }
    });
    let condition_number = if d.contains(&0.0) {
        f64::INFINITY
    } else {
        condition(&scaled)
    };
    let scaled_inv = scaled
        .clone()
        .pseudo_inverse(1e-13)
        .map_err(|e| ChimesError::Numerical(format!("pseudo-inverse of JᵀJ: {e}")))?;
    let cov = DMatrix::from_fn(n, n, |i, j| {
        if d[i] > 0.0 && d[j] > 0.0 {
            scaled_inv[(i, j)] / (d[i] * d[j])
        } else {
            0.0
        }
    });
    let std_error: Vec<f64> = (0..n)
        .map(|i| {
            if d[i] > 0.0 {
                cov[(i, i)].max(0.0).sqrt()
            } else {
                f64::INFINITY
            }
        })
        .collect();
    let correlation = DMatrix::from_fn(n, n, |i, j| {
        let s = (cov[(i, i)] * cov[(j, j)]).sqrt();
        if i == j {
            1.0
        } else if s > 0.0 {
            cov[(i, j)] / s
        } else {
            0.0
        }
    });
    let mut degenerate = condition_number > DEGENERATE_CONDITION;
    for i in 0..n {
        for j in 0..i {
            let c = correlation[(i, j)];
            if c.abs() > DEGENERATE_CORRELATION {
                degenerate = true;
                let both = [names[i].as_str(), names[j].as_str()];
                let cloud_pair = both.contains(&CW) && both.contains(&THICKNESS);
                warnings.push(if cloud_pair {
                    format!(
                        "{CW} and {THICKNESS} are degenerate (correlation {c:.4}): they enter the cloud optical \
                         depth of eq. 25 almost only as the product Cw·R, so the panels fix Cw·R, not Cw and R \
                         separately. See `equivalent_curve`; fit `{OPTICAL_DEPTH}` and `{THICKNESS}` instead."
                    )
                } else {
                    format!("{} and {} are strongly correlated ({c:.4}): the panels constrain a combination of them", names[i], names[j])
                });
            }
        }
    }
    if degenerate && !warnings.iter().any(|w| w.contains("correlat")) {
        warnings.push(format!(
            "the problem is ill-conditioned (scaled condition number {condition_number:.3e})"
        ));
    }
    let equivalent_curve = equivalent_curve(problem, p)?;
    Ok(Identifiability {
        names,
        at: p.to_vec(),
        hessian: to_rows(&hess),
        hessian_condition_number: condition(&hess_scaled),
        covariance: to_rows(&cov),
        std_error,
        correlation: to_rows(&correlation),
        condition_number,
        degenerate,
        warnings,
        equivalent_curve,
    })
}

/// The curve Cw·R = Cw*·R* through `p`, sampled across R's bounds, when both are free.
fn equivalent_curve(problem: &FitProblem, p: &[f64]) -> Result<Option<EquivalentCurve>> {
    let names = problem.param_names();
    let (Some(iw), Some(ir)) = (
        names.iter().position(|n| n == CW),
        names.iter().position(|n| n == THICKNESS),
    ) else {
        return Ok(None);
    };
    let product = p[iw] * p[ir];
    let reff = match names.iter().position(|n| n == REFF) {
        Some(i) => p[i],
        // the scenario's fixed radius; 8.33 µm (the paper's table 5 cloud) only if the model can't say
        None => problem.model().fixed_param(REFF).unwrap_or(8.33),
    };
    let (rlo, rhi) = problem.bounds()[ir];
    let (wlo, whi) = problem.bounds()[iw];
    let mut points = Vec::new();
    for k in 0..25 {
        let r = rlo + (rhi - rlo) * k as f64 / 24.0;
        if r <= 0.0 {
            continue;
        }
        let w = product / r;
        if w < wlo || w > whi {
            continue;
        }
        let mut q = p.to_vec();
        q[iw] = w;
        q[ir] = r;
        points.push(EquivalentPoint {
            thickness_km: r,
            liquid_water_g_m3: w,
            objective: problem.objective(&q)?,
        });
    }
    Ok(Some(EquivalentCurve {
        product_g_m3_km: product,
        optical_depth: optical_depth_eq25(product, 1.0, reff),
        points,
    }))
}
