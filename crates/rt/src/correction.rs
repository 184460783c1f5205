//! Nakajima–Tanaka (1988) intensity corrections as in DISORT 2.0 (STWL section 3.6):
//!
//! * **TMS**: the delta-M single-scattered radiance (truncated phase function, scaled albedo) is
//!   replaced by the single-scattered radiance of the exact phase function divided by `1 - f ω`,
//!   both along the scaled optical depth (STWL eq. 68).
//! * **IMS**: in the aureole (within 10° of the forward direction, downward radiance) the error of the
//!   delta-M secondary scattering is removed with the layer-averaged `ω̄`, `f̄` of STWL eqs. A.7–A.15.
use crate::integrate::{Term, down, up};
use crate::phase::ScaledLayer;

/// Single-scattered radiance (per unit `fbeam/4π`) at scaled depth `tau_s` in layer `q`, direction `umu`,
/// for a beam of cosine `umu0` and layer weights `weight[lc]` (albedo times phase value; a difference
/// of two such products gives the difference of two single-scattered radiances in one pass).
pub fn single_scatter(
    weight: &[f64],
    taucp: &[f64],
    q: usize,
    tau_s: f64,
    umu: f64,
    umu0: f64,
) -> f64 {
    let nl = weight.len();
    let beam = Term::Beam(umu0);
    let mut acc = 0.0;
    if umu > 0.0 {
        for lc in q..nl {
            let (a, b) = (taucp[lc], taucp[lc + 1]);
            let s = a.max(tau_s);
            let w = weight[lc];
            if w != 0.0 {
                acc += w * (-(s - tau_s) / umu).exp() * up(beam, a, b, s, b, umu);
            }
        }
    } else {
        let nu = -umu;
        for lc in 0..=q {
            let (a, b) = (taucp[lc], taucp[lc + 1]);
            let e = b.min(tau_s);
            let w = weight[lc];
            if w != 0.0 {
                acc += w * (-(tau_s - e) / nu).exp() * down(beam, a, b, a, e, nu);
            }
        }
    }
    acc
}

/// `(e^{-z} - 1 + z)/z²`, accurate for small `z`.
fn phi2(z: f64) -> f64 {
    if z.abs() < 0.05 {
        // 1/2 - z/6 + z²/24 - z³/120 + z⁴/720
        0.5 - z / 6.0 + z * z / 24.0 - z * z * z / 120.0 + z * z * z * z / 720.0
    } else {
        ((-z).exp_m1() + z) / (z * z)
    }
}

/// Xi function of STWL eq. (72) with `umu2 == umu3`.
fn xi(umu1: f64, umu2: f64, tau: f64) -> f64 {
    let x = 1.0 / umu1 - 1.0 / umu2;
    (-tau / umu2).exp() * tau * tau * phi2(x * tau) / (umu1 * umu2)
}

/// IMS correction (to subtract from the radiance, per unit `fbeam/4π`) at unscaled depth `utau` in
/// layer `q` for a downward direction `nu = -umu > 0`; `pl[k] = P_k(cos Θ)` for `k <= nmom`.
pub fn ims(
    layers: &[ScaledLayer],
    tauc: &[f64],
    q: usize,
    utau: f64,
    nu: f64,
    umu0: f64,
    nstr: usize,
    pl: &[f64],
) -> f64 {
    const TINY: f64 = 1e-4;
    let part = |lc: usize| {
        if lc == q {
            utau - tauc[q]
        } else {
            layers[lc].dtau
        }
    };
    let (mut wbar, mut fbar, mut stau) = (0.0, 0.0, 0.0);
    for (lc, l) in layers.iter().enumerate().take(q + 1) {
        let dt = part(lc);
        wbar += l.ssa * dt;
        fbar += l.ssa * dt * l.f;
        stau += dt;
    }
    if wbar <= TINY || fbar <= TINY || stau <= TINY {
        return 0.0;
    }
    fbar /= wbar;
    wbar /= stau;
    let fw = fbar * wbar;
    let nmom = layers[..=q].iter().map(|l| l.chi.len()).max().unwrap_or(1) - 1;
    let mut pspike = 1.0;
    for (k, &p) in pl.iter().enumerate().take(nstr).skip(1) {
        pspike += (2 * k + 1) as f64 * p;
    }
    let norm = fw * stau;
    for (k, &p) in pl.iter().enumerate().take(nmom + 1).skip(nstr) {
        let mut g = 0.0;
        for (lc, l) in layers.iter().enumerate().take(q + 1) {
            g += l.chi.get(k).copied().unwrap_or(0.0) * l.ssa * part(lc);
        }
        let g = if norm <= TINY { 0.0 } else { g / norm };
        pspike += g * (2.0 - g) * (2 * k + 1) as f64 * p;
    }
    let umu0p = umu0 / (1.0 - fw);
    fw * fw / (1.0 - fw) * pspike * xi(nu, umu0p, utau)
}
