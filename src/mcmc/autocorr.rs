//! Integrated autocorrelation time, the estimator of emcee 3 (`emcee.autocorr.integrated_time`):
//! the normalised autocorrelation function of each walker's trace (via FFT, zero-padded so it is the
//! plain biased estimator), averaged over walkers, `τ(M) = 2 Σ_{t≤M} ρ(t) − 1`, with Sokal's automatic
//! window: the smallest `M` with `M ≥ c τ(M)` (c = 5).
//!
//! The estimate is refused (`AutocorrError::TooShort`) when the chain is shorter than `tol · τ`
//! (tol = 50, emcee's default), with a message saying how long to run.
use super::ensemble::Chain;

/// Why an autocorrelation time is not reported.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AutocorrError {
    /// The chain is shorter than `tol × τ` for at least one parameter.
    #[error(
        "the chain ({n_steps} steps after burn-in) is shorter than {tol} × the integrated autocorrelation time \
         for {names} (tau ≈ {taus}); these tau values are not reliable yet. Run at least {needed_steps} steps \
         after burn-in ({tol} × the largest tau; short chains underestimate tau, so allow more)"
    )]
    TooShort {
        n_steps: usize,
        tol: f64,
        names: String,
        taus: String,
        needed_steps: usize,
        tau: Vec<f64>,
    },
    /// A parameter never moved, so its autocorrelation is undefined.
    #[error(
        "parameter {name} has the same value at every step of every walker; its autocorrelation is undefined"
    )]
    Constant { name: String },
    /// Nothing to analyse.
    #[error("the chain has {0} steps after burn-in; at least 2 are needed")]
    Empty(usize),
}

/// Smallest power of two ≥ n.
fn next_pow_two(n: usize) -> usize {
    n.max(1).next_power_of_two()
}

/// Normalised autocorrelation function ρ(t), t = 0..n−1, of a series (emcee's `function_1d`):
/// `ρ(t) = Σ_{i<n−t} (x_i − x̄)(x_{i+t} − x̄) / Σ_i (x_i − x̄)²`. `None` when the series is constant.
pub fn autocorr_function(x: &[f64]) -> Option<Vec<f64>> {
    let n = x.len();
    if n < 2 {
        return None;
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let m = 2 * next_pow_two(n);
    // Zero-padded FFT → power spectrum → inverse FFT (Wiener–Khinchin), with rustfft as emcee uses
    // numpy's FFT; the unnormalised inverse is fine because ρ is divided by its lag-0 value.
    use rustfft::num_complex::Complex64;
    let mut planner = rustfft::FftPlanner::<f64>::new();
    let mut buf = vec![Complex64::new(0.0, 0.0); m];
    for (c, &v) in buf.iter_mut().zip(x) {
        c.re = v - mean;
    }
    planner.plan_fft_forward(m).process(&mut buf);
    for c in buf.iter_mut() {
        *c = Complex64::new(c.norm_sqr(), 0.0);
    }
    planner.plan_fft_inverse(m).process(&mut buf);
    let f0 = buf[0].re;
    if !(f0 > 0.0) || !f0.is_finite() {
        return None;
    }
    Some(buf[..n].iter().map(|v| v.re / f0).collect())
}

/// Sokal's automatic window: the first `M` with `M ≥ c τ(M)`, or the last index if none.
fn auto_window(taus: &[f64], c: f64) -> usize {
    taus.iter()
        .enumerate()
        .position(|(m, &t)| (m as f64) >= c * t)
        .unwrap_or(taus.len() - 1)
}

/// τ of one parameter from the traces of all walkers (each the same length), without the length check.
pub fn integrated_time_traces(traces: &[Vec<f64>], c: f64) -> Option<f64> {
    let n = traces.first()?.len();
    let mut f = vec![0.0; n];
    let mut used = 0usize;
    for t in traces {
        // A walker that never moved contributes nothing (emcee would produce NaN here).
        if let Some(acf) = autocorr_function(t) {
            f.iter_mut().zip(&acf).for_each(|(a, b)| *a += b);
            used += 1;
        }
    }
    if used == 0 {
        return None;
    }
    let mut taus = Vec::with_capacity(n);
    let mut acc = 0.0;
    for v in &f {
        acc += v / used as f64;
        taus.push(2.0 * acc - 1.0);
    }
    Some(taus[auto_window(&taus, c)])
}

/// τ per parameter from the chain after `burn` steps, with no reliability check (for progress displays).
pub fn estimate_tau(chain: &Chain, burn: usize, c: f64) -> Vec<Option<f64>> {
    (0..chain.ndim)
        .map(|d| {
            let traces: Vec<Vec<f64>> = (0..chain.n_walkers)
                .map(|w| chain.walker_trace(w, d, burn))
                .collect();
            integrated_time_traces(&traces, c)
        })
        .collect()
}

/// τ per parameter (emcee's `integrated_time(chain[burn:], c, tol)`), refused when the chain after burn-in
/// is shorter than `tol · τ` for any parameter. `names` label the parameters in the error message.
pub fn integrated_time(
    chain: &Chain,
    burn: usize,
    c: f64,
    tol: f64,
    names: &[String],
) -> Result<Vec<f64>, AutocorrError> {
    let n = chain.n_steps().saturating_sub(burn);
    if n < 2 {
        return Err(AutocorrError::Empty(n));
    }
    let name = |d: usize| {
        names
            .get(d)
            .cloned()
            .unwrap_or_else(|| format!("parameter {d}"))
    };
    let tau: Vec<f64> = estimate_tau(chain, burn, c)
        .into_iter()
        .enumerate()
        .map(|(d, t)| t.ok_or_else(|| AutocorrError::Constant { name: name(d) }))
        .collect::<Result<_, _>>()?;
    let short: Vec<usize> = (0..tau.len())
        .filter(|&d| tol * tau[d] > n as f64)
        .collect();
    if short.is_empty() {
        return Ok(tau);
    }
    let tau_max = tau.iter().cloned().fold(0.0, f64::max);
    Err(AutocorrError::TooShort {
        n_steps: n,
        tol,
        names: short
            .iter()
            .map(|&d| name(d))
            .collect::<Vec<_>>()
            .join(", "),
        taus: short
            .iter()
            .map(|&d| format!("{:.1}", tau[d]))
            .collect::<Vec<_>>()
            .join(", "),
        needed_steps: (tol * tau_max).ceil() as usize,
        tau,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fft_autocorrelation_matches_direct_sum() {
        let x: Vec<f64> = (0..37)
            .map(|i| ((i * 7919) % 101) as f64 * 0.1 + (i as f64 * 0.3).sin())
            .collect();
        let acf = autocorr_function(&x).unwrap();
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let c = |t: usize| {
            (0..x.len() - t)
                .map(|i| (x[i] - mean) * (x[i + t] - mean))
                .sum::<f64>()
        };
        for t in 0..x.len() {
            assert!((acf[t] - c(t) / c(0)).abs() < 1e-12, "lag {t}");
        }
    }

    #[test]
    fn constant_series_has_no_autocorrelation() {
        assert!(autocorr_function(&[1.0; 10]).is_none());
    }
}
