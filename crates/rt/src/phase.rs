//! Phase-function moments of each layer and the delta-M scaling (Wiscombe 1977) of DISORT:
//! truncation fraction `f = chi_nstr`, `chi'_k = (chi_k - f)/(1 - f)` for `k < nstr`,
//! `dtau' = (1 - ssa f) dtau`, `ssa' = ssa (1 - f)/(1 - ssa f)`.
//!
//! Only what the solver needs is generated: the moments `chi_0..chi_nstr` for the delta-M scaling
//! and the discrete ordinates, the full series (up to `nmom`) only when a correction needs it
//! ([`ScaledLayer::ensure_moments`]). A Henyey–Greenstein layer whose moment series is converged to
//! round-off at `nmom` (or has no `nmom`) gives the single-scattering correction its phase function
//! in closed form ([`ScaledLayer::exact_phase`]) instead of a Legendre series.
use crate::problem::{Layer, PhaseFunction};

/// Henyey–Greenstein moments are generated until `|g|^k` falls below this when `nmom` is not given.
const HG_MOMENT_FLOOR: f64 = 1e-12;
/// Cap on generated Henyey–Greenstein moments.
const HG_MAX_MOMENTS: usize = 2000;
/// The closed-form Henyey–Greenstein function replaces its series truncated at `nmom` when the
/// omitted tail is below this fraction of the smallest value of the function (far below any
/// accuracy the solver claims).
const HG_TAIL_REL: f64 = 1e-12;

/// A layer after delta-M scaling, with its unscaled moments kept for the intensity corrections.
#[derive(Debug, Clone, Default)]
pub struct ScaledLayer {
    /// Unscaled optical thickness and single-scattering albedo.
    pub dtau: f64,
    pub ssa: f64,
    /// Unscaled moments `chi_0..` (used by the TMS/IMS corrections), trailing zeros dropped. For a
    /// Henyey–Greenstein layer only `chi_0..chi_nstr` until [`ensure_moments`](Self::ensure_moments).
    pub chi: Vec<f64>,
    /// Delta-M truncation fraction `f = chi_nstr`.
    pub f: f64,
    /// Scaled optical thickness and single-scattering albedo.
    pub dtau_s: f64,
    pub ssa_s: f64,
    /// Scaled moments `chi'_0..chi'_{nstr-1}`.
    pub chi_s: Vec<f64>,
    /// `(2k+1) chi_k` (same length as `chi`) and `(2k+1) chi'_k`: `P = Σ wchi_k P_k(cos Θ)`.
    pub wchi: Vec<f64>,
    pub wchi_s: Vec<f64>,
    /// Henyey–Greenstein `g` and the number of moments `nmom` of the full series.
    hg: Option<(f64, usize)>,
    /// True if `chi`/`wchi` hold every moment.
    complete: bool,
    /// Closed-form Henyey–Greenstein `g` when it equals the truncated series to round-off.
    exact_hg: Option<f64>,
}

/// Number of Henyey–Greenstein moments used for `nmom` (all until `|g|^k < 1e-12` when `None`).
fn hg_moment_count(g: f64, nmom: Option<usize>) -> usize {
    match nmom {
        Some(n) => n,
        None if g == 0.0 => 0,
        None => ((HG_MOMENT_FLOOR.ln() / g.abs().ln()).ceil() as usize).min(HG_MAX_MOMENTS),
    }
}

/// True if `Σ_{k>n} (2k+1) |g|^k`, the largest possible error of the series truncated after `chi_n`,
/// is below `HG_TAIL_REL` times the minimum `(1-|g|)/(1+|g|)²` of the function.
fn hg_series_converged(g: f64, n: usize) -> bool {
    let a = g.abs();
    if a == 0.0 {
        return true;
    }
    let q = 1.0 - a;
    let tail = a.powi((n + 1) as i32) * ((2 * n + 3) as f64 / q + 2.0 * a / (q * q));
    tail <= HG_TAIL_REL * q / ((1.0 + a) * (1.0 + a))
}

/// `(1 - g²) / (1 + g² - 2 g x)^{3/2}`.
#[inline]
pub fn henyey_greenstein(g: f64, x: f64) -> f64 {
    let d = 1.0 + g * g - 2.0 * g * x;
    (1.0 - g * g) / (d * d.sqrt())
}

/// Fills `chi` with the moments of `phase`, truncated at `nmom` when given.
pub fn moments(phase: &PhaseFunction, nmom: Option<usize>, chi: &mut Vec<f64>) {
    chi.clear();
    match phase {
        PhaseFunction::Isotropic => chi.push(1.0),
        PhaseFunction::Rayleigh => chi.extend_from_slice(&[1.0, 0.0, 0.1]),
        PhaseFunction::HenyeyGreenstein { g } => hg_powers(*g, hg_moment_count(*g, nmom) + 1, chi),
        PhaseFunction::Moments(m) => chi.extend_from_slice(m),
    }
    if let Some(n) = nmom {
        chi.resize(n + 1, 0.0);
    }
}

/// Appends `g^0..g^{n-1}` to `chi`.
fn hg_powers(g: f64, n: usize, chi: &mut Vec<f64>) {
    chi.reserve(n);
    let mut p = 1.0;
    chi.extend((0..n).map(|_| {
        let v = p;
        p *= g;
        v
    }));
}

impl ScaledLayer {
    /// Scales `layer` for `nstr` streams (reusing this struct's buffers).
    pub fn set(&mut self, layer: &Layer, nstr: usize, nmom: Option<usize>) {
        self.chi.clear();
        self.hg = None;
        self.exact_hg = None;
        match &layer.phase {
            PhaseFunction::HenyeyGreenstein { g } => {
                let n = hg_moment_count(*g, nmom);
                self.hg = Some((*g, n));
                if nmom.is_none() || hg_series_converged(*g, n) {
                    self.exact_hg = Some(*g);
                }
                hg_powers(*g, n.min(nstr) + 1, &mut self.chi);
                self.complete = n <= nstr;
            }
            PhaseFunction::Isotropic => {
                self.chi.push(1.0);
                self.complete = true;
            }
            PhaseFunction::Rayleigh => {
                self.chi.extend_from_slice(&[1.0, 0.0, 0.1]);
                self.complete = true;
            }
            PhaseFunction::Moments(m) => {
                self.chi.extend_from_slice(m);
                self.complete = true;
            }
        }
        if let Some(n) = nmom {
            self.chi.truncate(n + 1);
        }
        while self.chi.len() > 1 && self.chi.last() == Some(&0.0) {
            self.chi.pop();
        }
        self.dtau = layer.dtau;
        self.ssa = layer.ssa;
        self.f = self.chi.get(nstr).copied().unwrap_or(0.0);
        let f = self.f;
        let wf = 1.0 - self.ssa * f;
        self.dtau_s = layer.dtau * wf;
        self.ssa_s = if wf > 0.0 {
            self.ssa * (1.0 - f) / wf
        } else {
            0.0
        };
        self.chi_s.clear();
        for k in 0..nstr {
            let c = self.chi.get(k).copied().unwrap_or(0.0);
            self.chi_s
                .push(if f < 1.0 { (c - f) / (1.0 - f) } else { 0.0 });
        }
        weighted(&self.chi, &mut self.wchi);
        weighted(&self.chi_s, &mut self.wchi_s);
    }

    /// Makes `chi` and `wchi` hold every moment (generates the Henyey–Greenstein tail).
    pub fn ensure_moments(&mut self) {
        if self.complete {
            return;
        }
        if let Some((g, n)) = self.hg {
            hg_powers(g, n + 1, &mut self.chi);
            self.chi.drain(..self.chi.len() - (n + 1));
            while self.chi.len() > 1 && self.chi.last() == Some(&0.0) {
                self.chi.pop();
            }
            weighted(&self.chi, &mut self.wchi);
        }
        self.complete = true;
    }

    /// True if the layer's phase function has a closed form that equals its moment series to
    /// round-off (Henyey–Greenstein); otherwise the corrections sum `wchi` (after
    /// [`ensure_moments`](Self::ensure_moments)).
    #[inline]
    pub fn has_closed_form(&self) -> bool {
        self.exact_hg.is_some()
    }

    /// The phase function at `cos Θ = x` in closed form, if [`has_closed_form`](Self::has_closed_form).
    #[inline]
    pub fn exact_phase(&self, x: f64) -> Option<f64> {
        self.exact_hg.map(|g| henyey_greenstein(g, x))
    }
}

/// `out_k = (2k + 1) chi_k`.
fn weighted(chi: &[f64], out: &mut Vec<f64>) {
    out.clear();
    let mut w = -1.0;
    out.extend(chi.iter().map(|c| {
        w += 2.0;
        w * c
    }));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::legendre::legendre_series;

    #[test]
    fn closed_form_hg_equals_its_converged_series() {
        for &(g, n) in &[(0.7, 256usize), (0.85, 256), (-0.5, 100), (0.95, 1000)] {
            assert!(hg_series_converged(g, n), "g={g} n={n}");
            let mut chi = Vec::new();
            moments(&PhaseFunction::HenyeyGreenstein { g }, Some(n), &mut chi);
            let mut pl = vec![0.0; n + 1];
            for &x in &[-1.0, -0.3, 0.2, 0.9, 1.0] {
                legendre_series(x, &mut pl);
                let s: f64 = (0..=n).map(|k| (2 * k + 1) as f64 * chi[k] * pl[k]).sum();
                let e = henyey_greenstein(g, x);
                assert!((s - e).abs() <= 1e-11 * e, "g={g} x={x}: {s} vs {e}");
            }
        }
        // not converged: 0.95^257 ≈ 2e-6
        assert!(!hg_series_converged(0.95, 256));
    }

    #[test]
    fn lazy_moments_equal_the_full_series() {
        let layer = Layer {
            dtau: 1.0,
            ssa: 0.9,
            phase: PhaseFunction::HenyeyGreenstein { g: 0.8 },
        };
        let mut sl = ScaledLayer::default();
        sl.set(&layer, 8, Some(40));
        assert_eq!(sl.chi.len(), 9);
        sl.ensure_moments();
        let mut chi = Vec::new();
        moments(&layer.phase, Some(40), &mut chi);
        assert_eq!(sl.chi, chi);
        assert_eq!(sl.wchi.len(), 41);
        assert!((sl.wchi[40] - 81.0 * 0.8f64.powi(40)).abs() < 1e-15);
    }
}
