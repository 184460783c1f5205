//! Phase-function moments of each layer and the delta-M scaling (Wiscombe 1977) of DISORT:
//! truncation fraction `f = chi_nstr`, `chi'_k = (chi_k - f)/(1 - f)` for `k < nstr`,
//! `dtau' = (1 - ssa f) dtau`, `ssa' = ssa (1 - f)/(1 - ssa f)`.
use crate::problem::{Layer, PhaseFunction};

/// Henyey–Greenstein moments are generated until `|g|^k` falls below this when `nmom` is not given.
const HG_MOMENT_FLOOR: f64 = 1e-12;
/// Cap on generated Henyey–Greenstein moments.
const HG_MAX_MOMENTS: usize = 2000;

/// A layer after delta-M scaling, with its unscaled moments kept for the intensity corrections.
#[derive(Debug, Clone, Default)]
pub struct ScaledLayer {
    /// Unscaled optical thickness and single-scattering albedo.
    pub dtau: f64,
    pub ssa: f64,
    /// Unscaled moments `chi_0..chi_nmom` (used by the TMS/IMS corrections).
    pub chi: Vec<f64>,
    /// Delta-M truncation fraction `f = chi_nstr`.
    pub f: f64,
    /// Scaled optical thickness and single-scattering albedo.
    pub dtau_s: f64,
    pub ssa_s: f64,
    /// Scaled moments `chi'_0..chi'_{nstr-1}`.
    pub chi_s: Vec<f64>,
    /// `(2k+1) chi_k` and `(2k+1) chi'_k`: phase function `P = Σ wchi_k P_k(cos Θ)`.
    pub wchi: Vec<f64>,
    pub wchi_s: Vec<f64>,
}

/// Fills `chi` with the moments of `phase`, truncated at `nmom` when given.
pub fn moments(phase: &PhaseFunction, nmom: Option<usize>, chi: &mut Vec<f64>) {
    chi.clear();
    match phase {
        PhaseFunction::Isotropic => chi.push(1.0),
        PhaseFunction::Rayleigh => chi.extend_from_slice(&[1.0, 0.0, 0.1]),
        PhaseFunction::HenyeyGreenstein { g } => {
            let n = match nmom {
                Some(n) => n,
                None if *g == 0.0 => 0,
                None => ((HG_MOMENT_FLOOR.ln() / g.abs().ln()).ceil() as usize).min(HG_MAX_MOMENTS),
            };
            chi.reserve(n + 1);
            let mut p = 1.0;
            chi.extend((0..=n).map(|_| {
                let v = p;
                p *= g;
                v
            }));
        }
        PhaseFunction::Moments(m) => chi.extend_from_slice(m),
    }
    if let Some(n) = nmom {
        chi.resize(n + 1, 0.0);
    }
}

impl ScaledLayer {
    /// Scales `layer` for `nstr` streams (reusing this struct's buffers).
    pub fn set(&mut self, layer: &Layer, nstr: usize, nmom: Option<usize>) {
        moments(&layer.phase, nmom, &mut self.chi);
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
