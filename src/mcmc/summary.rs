//! Posterior summary (`summary.json`): mean, sd, median and 16/50/84 % quantiles per parameter, the
//! integrated autocorrelation time (or why it is refused), acceptance, burn-in, thinning, samples kept.
//!
//! Default burn-in and thinning follow the emcee documentation: burn-in = 2 × the largest τ, thin = half
//! the smallest τ (τ first estimated on the whole chain); with no usable τ, burn-in is a quarter of the chain.
use super::autocorr::{estimate_tau, integrated_time};
use super::ensemble::Chain;
use serde::Serialize;

/// Sokal window constant and emcee's minimum chain length in units of τ.
pub const TAU_C: f64 = 5.0;
pub const TAU_TOL: f64 = 50.0;

/// Summary of one parameter's marginal posterior.
#[derive(Debug, Clone, Serialize)]
pub struct ParamSummary {
    pub name: String,
    pub mean: f64,
    pub sd: f64,
    pub median: f64,
    pub q16: f64,
    pub q50: f64,
    pub q84: f64,
    /// Integrated autocorrelation time in steps (null when refused, see `tau_status`).
    pub tau: Option<f64>,
    /// Monte Carlo standard error of the mean, `sd √(τ / (walkers × steps))` (null without τ).
    pub mcse_mean: Option<f64>,
    /// The τ estimate even when the chain is too short for it to be trusted (for progress reports; null
    /// when it cannot be computed at all).
    pub tau_estimate: Option<f64>,
}

/// Whole-run summary.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub parameters: Vec<ParamSummary>,
    pub n_walkers: usize,
    pub n_steps: usize,
    pub burn_in: usize,
    pub thin: usize,
    pub samples_kept: usize,
    pub acceptance_mean: f64,
    pub acceptance_per_walker: Vec<f64>,
    /// "ok", or the reason τ is not reported (with how long to run).
    pub tau_status: String,
}

/// Quantile `q` ∈ [0, 1] of sorted data with linear interpolation (numpy's default, as `corner` uses).
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (i, frac) = (h.floor() as usize, h - h.floor());
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] + frac * (sorted[j] - sorted[i])
}

/// Burn-in and thinning to use: the given values, or the emcee-documented defaults.
pub fn default_burn_thin(
    chain: &Chain,
    burn: Option<usize>,
    thin: Option<usize>,
) -> (usize, usize) {
    let n = chain.n_steps();
    let tau0: Vec<f64> = estimate_tau(chain, 0, TAU_C)
        .into_iter()
        .flatten()
        .collect();
    let burn = burn.unwrap_or_else(|| {
        match tau0
            .iter()
            .cloned()
            .fold(None, |m: Option<f64>, t| Some(m.map_or(t, |m| m.max(t))))
        {
            Some(t) if 2.0 * t < n as f64 / 2.0 => (2.0 * t).ceil() as usize,
            _ => n / 4,
        }
    });
    let thin = thin.unwrap_or_else(|| {
        let t_min = tau0.iter().cloned().fold(f64::INFINITY, f64::min);
        if t_min.is_finite() {
            ((0.5 * t_min).floor() as usize).max(1)
        } else {
            1
        }
    });
    (burn.min(n.saturating_sub(1)), thin.max(1))
}

/// Summarise `chain` (parameter `names`) with the given or default burn-in / thinning.
pub fn summarise(
    chain: &Chain,
    names: &[String],
    acceptance: &[f64],
    burn: Option<usize>,
    thin: Option<usize>,
) -> Summary {
    let (burn, thin) = default_burn_thin(chain, burn, thin);
    let (tau, tau_status) = match integrated_time(chain, burn, TAU_C, TAU_TOL, names) {
        Ok(t) => (Some(t), "ok".to_string()),
        Err(e) => (None, e.to_string()),
    };
    let tau_estimate = estimate_tau(chain, burn, TAU_C);
    let samples = chain.flat_samples(burn, thin);
    let n_after = chain.n_steps().saturating_sub(burn);
    let parameters = samples
        .iter()
        .enumerate()
        .map(|(d, col)| {
            let n = col.len().max(1) as f64;
            let mean = col.iter().sum::<f64>() / n;
            let sd =
                (col.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
            let mut sorted = col.clone();
            sorted.sort_by(f64::total_cmp);
            let t = tau.as_ref().map(|t| t[d]);
            ParamSummary {
                name: names.get(d).cloned().unwrap_or_else(|| format!("p{d}")),
                mean,
                sd,
                median: quantile_sorted(&sorted, 0.5),
                q16: quantile_sorted(&sorted, 0.16),
                q50: quantile_sorted(&sorted, 0.5),
                q84: quantile_sorted(&sorted, 0.84),
                tau: t,
                mcse_mean: t.map(|t| sd * (t / (chain.n_walkers * n_after.max(1)) as f64).sqrt()),
                tau_estimate: tau_estimate.get(d).copied().flatten(),
            }
        })
        .collect();
    Summary {
        parameters,
        n_walkers: chain.n_walkers,
        n_steps: chain.n_steps(),
        burn_in: burn,
        thin,
        samples_kept: samples.first().map_or(0, Vec::len),
        acceptance_mean: acceptance.iter().sum::<f64>() / acceptance.len().max(1) as f64,
        acceptance_per_walker: acceptance.to_vec(),
        tau_status,
    }
}
