//! Lorenz–Mie scattering by a homogeneous sphere (Bohren & Huffman 1983, "Absorption and Scattering of Light
//! by Small Particles", appendix A, BHMIE: logarithmic-derivative downward recurrence, Riccati–Bessel upward
//! recurrence), and averages over particle size distributions (lognormal, modified gamma).
use nalgebra::Complex;
use std::f64::consts::PI;

/// Efficiencies and asymmetry parameter of one sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MieEfficiencies {
    pub qext: f64,
    pub qsca: f64,
    pub qback: f64,
    /// Asymmetry parameter ⟨cos Θ⟩.
    pub g: f64,
}

/// Mie coefficients a_n, b_n (n = 1..=nstop) for size parameter x and relative refractive index m = n + ik
/// (k ≥ 0 absorbing).
pub fn mie_coefficients(x: f64, m: Complex<f64>) -> (Vec<Complex<f64>>, Vec<Complex<f64>>) {
    let nstop = (x + 4.0 * x.cbrt() + 2.0).ceil() as usize;
    let y = m * x;
    let nmx = ((nstop as f64).max(y.norm()) * 1.5).ceil() as usize + 50;
    let mut d = vec![Complex::new(0.0, 0.0); nmx + 1];
    for n in (1..=nmx).rev() {
        let rn = Complex::new(n as f64, 0.0) / y;
        d[n - 1] = rn - Complex::new(1.0, 0.0) / (d[n] + rn);
    }
    let (mut psi0, mut psi1) = (x.cos(), x.sin());
    let (mut chi0, mut chi1) = (-x.sin(), x.cos());
    let mut xi1 = Complex::new(psi1, -chi1);
    let mut a = Vec::with_capacity(nstop);
    let mut b = Vec::with_capacity(nstop);
    for n in 1..=nstop {
        let fn_ = n as f64;
        let psi = (2.0 * fn_ - 1.0) * psi1 / x - psi0;
        let chi = (2.0 * fn_ - 1.0) * chi1 / x - chi0;
        let xi = Complex::new(psi, -chi);
        let da = d[n] / m + fn_ / x;
        let db = d[n] * m + fn_ / x;
        a.push((da * psi - psi1) / (da * xi - xi1));
        b.push((db * psi - psi1) / (db * xi - xi1));
        psi0 = psi1;
        psi1 = psi;
        chi0 = chi1;
        chi1 = chi;
        xi1 = Complex::new(psi1, -chi1);
    }
    (a, b)
}

/// Extinction, scattering and backscattering efficiencies and g (Bohren & Huffman eqs. 4.61, 4.62, 4.74).
pub fn mie_sphere(x: f64, m: Complex<f64>) -> MieEfficiencies {
    let (a, b) = mie_coefficients(x, m);
    let n = a.len();
    let (mut qext, mut qsca, mut gq) = (0.0, 0.0, 0.0);
    let mut back = Complex::new(0.0, 0.0);
    for i in 0..n {
        let f = (i + 1) as f64;
        let w = 2.0 * f + 1.0;
        qext += w * (a[i] + b[i]).re;
        qsca += w * (a[i].norm_sqr() + b[i].norm_sqr());
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        back += (a[i] - b[i]) * (w * sign);
        if i + 1 < n {
            gq += f * (f + 2.0) / (f + 1.0) * (a[i] * a[i + 1].conj() + b[i] * b[i + 1].conj()).re;
        }
        gq += w / (f * (f + 1.0)) * (a[i] * b[i].conj()).re;
    }
    let x2 = x * x;
    let qsca = 2.0 / x2 * qsca;
    MieEfficiencies {
        qext: 2.0 / x2 * qext,
        qsca,
        qback: back.norm_sqr() / x2,
        g: if qsca > 0.0 {
            4.0 / x2 * gq / qsca
        } else {
            0.0
        },
    }
}

/// Size-averaged optics of a particle population (per particle): cross-sections in µm², g scattering-weighted.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BulkOptics {
    pub cext_um2: f64,
    pub csca_um2: f64,
    /// Asymmetry parameter.
    pub g: f64,
}

impl BulkOptics {
    /// Single-scattering albedo.
    pub fn ssa(&self) -> f64 {
        if self.cext_um2 > 0.0 {
            self.csca_um2 / self.cext_um2
        } else {
            0.0
        }
    }
    /// Number-weighted mixture Σ w_i · self_i.
    pub fn mix(parts: &[(f64, BulkOptics)]) -> BulkOptics {
        let (mut e, mut s, mut gs) = (0.0, 0.0, 0.0);
        for (w, o) in parts {
            e += w * o.cext_um2;
            s += w * o.csca_um2;
            gs += w * o.csca_um2 * o.g;
        }
        BulkOptics {
            cext_um2: e,
            csca_um2: s,
            g: if s > 0.0 { gs / s } else { 0.0 },
        }
    }
}

/// Average over a number distribution given as (radius µm, weight) quadrature nodes (weights need not be
/// normalised; the result is per particle).
pub fn average(nodes: &[(f64, f64)], lambda_um: f64, m: Complex<f64>) -> BulkOptics {
    let (mut wsum, mut e, mut s, mut gs) = (0.0, 0.0, 0.0, 0.0);
    for &(r, w) in nodes {
        let x = 2.0 * PI * r / lambda_um;
        let q = mie_sphere(x, m);
        let area = PI * r * r;
        wsum += w;
        e += w * area * q.qext;
        s += w * area * q.qsca;
        gs += w * area * q.qsca * q.g;
    }
    BulkOptics {
        cext_um2: e / wsum,
        csca_um2: s / wsum,
        g: if s > 0.0 { gs / s } else { 0.0 },
    }
}

/// Quadrature nodes of a lognormal number distribution dN/dln r ∝ exp(−(ln r − ln rm)²/(2 ln²σ)) on
/// [r_min, r_max] µm, `n` points uniform in ln r.
pub fn lognormal_nodes(
    rm_um: f64,
    sigma: f64,
    r_min_um: f64,
    r_max_um: f64,
    n: usize,
) -> Vec<(f64, f64)> {
    let (a, b) = (r_min_um.ln(), r_max_um.ln());
    let ls = sigma.ln();
    (0..n)
        .map(|i| {
            let lr = a + (b - a) * (i as f64 + 0.5) / n as f64;
            (
                lr.exp(),
                (-(lr - rm_um.ln()).powi(2) / (2.0 * ls * ls)).exp(),
            )
        })
        .collect()
}

/// Quadrature nodes of the modified-gamma distribution of Hansen (1971) with effective radius a and effective
/// variance v: n(r) ∝ r^((1−3v)/v) exp(−r/(a v)), uniform in r over [0.02 a, 4 a].
pub fn gamma_nodes(reff_um: f64, veff: f64, n: usize) -> Vec<(f64, f64)> {
    let (lo, hi) = (0.02 * reff_um, 4.0 * reff_um);
    let p = (1.0 - 3.0 * veff) / veff;
    (0..n)
        .map(|i| {
            let r = lo + (hi - lo) * (i as f64 + 0.5) / n as f64;
            (
                r,
                (p * (r / reff_um).ln() - (r - reff_um) / (reff_um * veff)).exp(),
            )
        })
        .collect()
}

/// Unpolarised phase matrix element S11 = (|S1|² + |S2|²)/2 of one sphere at the scattering-angle cosines
/// `mus` (Bohren & Huffman eqs. 4.74, angular functions π_n, τ_n by upward recurrence).
pub fn s11(x: f64, m: Complex<f64>, mus: &[f64]) -> Vec<f64> {
    let (a, b) = mie_coefficients(x, m);
    let n = a.len();
    let coef: Vec<f64> = (1..=n)
        .map(|k| (2 * k + 1) as f64 / (k * (k + 1)) as f64)
        .collect();
    mus.iter()
        .map(|&mu| {
            let (mut pi0, mut pi1) = (0.0, 1.0);
            let mut s1 = Complex::new(0.0, 0.0);
            let mut s2 = Complex::new(0.0, 0.0);
            for k in 1..=n {
                let fk = k as f64;
                let tau = fk * mu * pi1 - (fk + 1.0) * pi0;
                s1 += (a[k - 1] * pi1 + b[k - 1] * tau) * coef[k - 1];
                s2 += (a[k - 1] * tau + b[k - 1] * pi1) * coef[k - 1];
                let pi2 = ((2.0 * fk + 1.0) * mu * pi1 - (fk + 1.0) * pi0) / fk;
                pi0 = pi1;
                pi1 = pi2;
            }
            0.5 * (s1.norm_sqr() + s2.norm_sqr())
        })
        .collect()
}

/// Gauss–Legendre nodes and weights on [−1, 1] (the discrete-ordinate solver's, nodes ascending).
pub use chimes_rt::quadrature::gauss_legendre;

/// Size-averaged optics plus the scattering-weighted S11/k² (µm² sr⁻¹ per particle) at `mus`.
/// Above `x_cap` the phase-function shape of a sphere of size parameter `x_cap` is used (the large-particle
/// shape hardly depends on size apart from the diffraction peak, which [`legendre_moments`] treats as a
/// forward delta); cross-sections always use the true size.
pub fn average_with_phase(
    nodes: &[(f64, f64)],
    lambda_um: f64,
    m: Complex<f64>,
    mus: &[f64],
    x_cap: f64,
) -> (BulkOptics, Vec<f64>) {
    let k = 2.0 * PI / lambda_um;
    let (mut wsum, mut e, mut s, mut gs) = (0.0, 0.0, 0.0, 0.0);
    let mut ph = vec![0.0; mus.len()];
    for &(r, w) in nodes {
        let x = k * r;
        let q = mie_sphere(x, m);
        let area = PI * r * r;
        let csca = area * q.qsca;
        wsum += w;
        e += w * area * q.qext;
        s += w * csca;
        gs += w * csca * q.g;
        let xs = x.min(x_cap);
        let sh = s11(xs, m, mus);
        // S11/k² integrates to Csca over 4π; rescale the capped shape to the true Csca
        let kk = xs / r;
        let csca_s = PI * r * r * mie_sphere(xs, m).qsca;
        let f = if xs < x { csca / csca_s } else { 1.0 };
        for (p, v) in ph.iter_mut().zip(&sh) {
            *p += w * f * v / (kk * kk);
        }
    }
    for p in &mut ph {
        *p /= wsum;
    }
    (
        BulkOptics {
            cext_um2: e / wsum,
            csca_um2: s / wsum,
            g: if s > 0.0 { gs / s } else { 0.0 },
        },
        ph,
    )
}

/// Legendre moments χ0..=χ_nmom (P = Σ (2k+1) χ_k P_k, χ0 = 1) of a phase function given as S11/k² at
/// Gauss–Legendre nodes with total scattering cross-section `csca` (P = 4π S11/(k² Csca)). The part of the
/// normalisation the quadrature misses (an unresolved diffraction peak) is added as a forward delta
/// (contributing equally to every χ_k).
pub fn legendre_moments(
    s11_over_k2: &[f64],
    mus: &[f64],
    wts: &[f64],
    csca: f64,
    nmom: usize,
) -> Vec<f64> {
    // ½ w P(μ) per node; the recurrence P_k = ((2k−1) μ P_{k−1} − (k−1) P_{k−2})/k runs over all nodes
    // at once for each k (independent lanes instead of one dependent chain per node)
    let n = s11_over_k2.len().min(mus.len()).min(wts.len());
    let q: Vec<f64> = (0..n)
        .map(|i| 0.5 * wts[i] * 4.0 * PI * s11_over_k2[i] / csca)
        .collect();
    let mus = &mus[..n];
    let mut chi = vec![0.0; nmom + 1];
    let mut p0 = vec![1.0; n];
    let mut p1 = mus.to_vec();
    chi[0] = dot(&q, &p0);
    if nmom >= 1 {
        chi[1] = dot(&q, &p1);
    }
    for (k, c) in chi.iter_mut().enumerate().skip(2) {
        let a = (2 * k - 1) as f64 / k as f64;
        let b = (k - 1) as f64 / k as f64;
        for ((x0, x1), &mu) in p0.iter_mut().zip(p1.iter_mut()).zip(mus) {
            let p2 = a * mu * *x1 - b * *x0;
            *x0 = *x1;
            *x1 = p2;
        }
        *c = dot(&q, &p1);
    }
    let deficit = (1.0 - chi[0]).max(0.0);
    let norm = chi[0] + deficit;
    chi.iter().map(|c| (c + deficit) / norm).collect()
}

/// Σ a_i b_i with four interleaved partial sums.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut s = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for j in 0..4 {
            s[j] += x[j] * y[j];
        }
    }
    (s[0] + s[1]) + (s[2] + s[3]) + tail
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bohren & Huffman (1983) appendix A sample output: m = 1.55, x = 2π·0.525/0.6328 →
    /// Qsca = Qext = 3.10543, Qback = 2.92534.
    #[test]
    fn bohren_huffman_example() {
        let x = 2.0 * PI * 0.525 / 0.6328;
        let q = mie_sphere(x, Complex::new(1.55, 0.0));
        assert!((q.qext - 3.10543).abs() < 2e-5, "{q:?}");
        assert!((q.qsca - 3.10543).abs() < 2e-5, "{q:?}");
        assert!((q.qback - 2.92534).abs() < 2e-5, "{q:?}");
    }

    /// Wiscombe (1979, NCAR/TN-140+STR) test case m = 1.33 + 1e-5 i, x = 100: Qext = 2.10132, Qsca = 2.09659;
    /// g = 0.868959 and the x = 300 values from miepython 3.3.0 (an independent implementation).
    #[test]
    fn wiscombe_weakly_absorbing_large_x() {
        let q = mie_sphere(100.0, Complex::new(1.33, 1e-5));
        assert!((q.qext - 2.10132).abs() < 5e-6, "{q:?}");
        assert!((q.qsca - 2.09659).abs() < 5e-6, "{q:?}");
        assert!((q.g - 0.868959).abs() < 1e-6, "{q:?}");
        let q = mie_sphere(300.0, Complex::new(1.33, 1e-5));
        assert!(
            (q.qext - 2.0454827).abs() < 1e-6 && (q.qsca - 2.0348083).abs() < 1e-6,
            "{q:?}"
        );
        let q = mie_sphere(10.0, Complex::new(1.5, 0.1));
        assert!(
            (q.qext - 2.4597905).abs() < 1e-6 && (q.g - 0.9223496).abs() < 1e-6,
            "{q:?}"
        );
    }

    /// HG-free check of the moment machinery: the asymmetry parameter equals χ1 of the Mie phase function.
    #[test]
    fn first_moment_is_asymmetry() {
        let (mus, wts) = gauss_legendre(256);
        let nodes = lognormal_nodes(0.3, 1.8, 0.01, 5.0, 60);
        let (b, ph) = average_with_phase(&nodes, 0.55, Complex::new(1.45, 0.001), &mus, 1e9);
        let chi = legendre_moments(&ph, &mus, &wts, b.csca_um2, 8);
        assert!((chi[1] - b.g).abs() < 2e-3, "{} {}", chi[1], b.g);
        assert!(chi[0] == 1.0);
    }

    /// Rayleigh limit: Qsca = 8/3 x⁴ |(m²−1)/(m²+2)|², g → 0.
    #[test]
    fn small_particle_limit() {
        let m = Complex::new(1.5, 0.0);
        let x = 0.01;
        let q = mie_sphere(x, m);
        let k = ((m * m - 1.0) / (m * m + 2.0)).norm_sqr();
        assert!((q.qsca / (8.0 / 3.0 * x.powi(4) * k) - 1.0).abs() < 1e-3);
        assert!(q.g.abs() < 1e-3);
    }
}
