//! Band-vector arithmetic. A spectrum is a plain `[f64]` with one value per sensor band; geometry never
//! depends on wavelength, so a path carries the whole vector and every vertex costs one pass over it.
//!
//! The hot kernels are contiguous f64 loops the compiler vectorises; on x86-64 each is also compiled for
//! AVX2 (4 doubles per instruction instead of SSE2's 2) and picked at run time. Only separate multiplies
//! and adds are used (no FMA), so both versions give bit-identical results.

use crate::dispatch::dispatch;

dispatch!(mul_assign, mul_assign_generic, ["avx2"], (dst: &mut [f64], a: &[f64]));
dispatch!(add_scaled, add_scaled_generic, ["avx2"], (acc: &mut [f64], w: f64, a: &[f64]));
dispatch!(add_reflected, add_reflected_generic, ["avx2"],
    (
        acc: &mut [f64],
        throughput: Option<&[f64]>,
        rho: &[f64],
        lobe: LobeWeights,
        emitted: &[f64],
        w: f64
    )
);
dispatch!(add_reflected_pair, add_reflected_pair_generic, ["avx2"],
    (
        acc: &mut [f64],
        throughput: Option<&[f64]>,
        rho: &[f64],
        a: LobeWeights,
        ea: &[f64],
        b: LobeWeights,
        eb: &[f64]
    )
);
dispatch!(update_throughput, update_throughput_generic, ["avx2"],
    (t: &mut [f64], first: bool, rho: &[f64], lobe: LobeWeights)
);

dispatch!(ground_to_sensor, ground_to_sensor_generic, ["avx2"],
    (
        pixel: &mut [f64],
        path_radiance: &[f64],
        t_direct: &[f64],
        t_diffuse: &[f64],
        surface: &[f64]
    )
);

/// `L[b] = Lp[b] + τdir[b]·Ls[b] + τdif[b]·Ls[b]`: the at-sensor radiance of a pixel without adjacency
/// (eq. 11 in the renderer's form: the surface-leaving radiance reaches the sensor directly and diffusely).
#[inline(always)]
fn ground_to_sensor_generic(
    pixel: &mut [f64],
    path_radiance: &[f64],
    t_direct: &[f64],
    t_diffuse: &[f64],
    surface: &[f64],
) {
    for ((((p, &lp), &td), &tf), &ls) in pixel
        .iter_mut()
        .zip(path_radiance)
        .zip(t_direct)
        .zip(t_diffuse)
        .zip(surface)
    {
        *p = lp + td * ls + tf * ls;
    }
}

/// `dst[b] *= a[b]`.
#[inline(always)]
fn mul_assign_generic(dst: &mut [f64], a: &[f64]) {
    for (d, &x) in dst.iter_mut().zip(a) {
        *d *= x;
    }
}

/// `acc[b] += w · a[b]`.
#[inline(always)]
fn add_scaled_generic(acc: &mut [f64], w: f64, a: &[f64]) {
    for (s, &x) in acc.iter_mut().zip(a) {
        *s += w * x;
    }
}

/// Band-mean of a spectrum (0 for an empty one).
pub fn mean(a: &[f64]) -> f64 {
    if a.is_empty() {
        0.0
    } else {
        a.iter().sum::<f64>() / a.len() as f64
    }
}

/// Largest value of a spectrum (0 for an empty one).
pub fn max(a: &[f64]) -> f64 {
    a.iter().copied().fold(0.0, f64::max)
}

/// The reflectance factor of a BRDF lobe pair at one vertex: f(λ) = d·ρ(λ) + s
/// (a diffuse part scaled by the material's spectral reflectance plus a spectrally flat specular part).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LobeWeights {
    /// Multiplier of the material reflectance ρ(λ).
    pub diffuse: f64,
    /// Spectrally flat part.
    pub specular: f64,
}

impl LobeWeights {
    /// No reflection.
    pub const ZERO: Self = Self {
        diffuse: 0.0,
        specular: 0.0,
    };
    /// Scale both parts.
    pub fn scaled(self, k: f64) -> Self {
        Self {
            diffuse: self.diffuse * k,
            specular: self.specular * k,
        }
    }
    /// True when the vertex reflects nothing.
    pub fn is_zero(self) -> bool {
        self.diffuse == 0.0 && self.specular == 0.0
    }
}

/// `acc[b] += w · T[b] · (d ρ[b] + s) · e[b]`, with T = 1 when `throughput` is `None`.
#[inline(always)]
fn add_reflected_generic(
    acc: &mut [f64],
    throughput: Option<&[f64]>,
    rho: &[f64],
    lobe: LobeWeights,
    emitted: &[f64],
    w: f64,
) {
    let (d, s) = (lobe.diffuse * w, lobe.specular * w);
    match throughput {
        None => {
            for ((a, &r), &e) in acc.iter_mut().zip(rho).zip(emitted) {
                *a += (d * r + s) * e;
            }
        }
        Some(t) => {
            for (((a, &r), &e), &tt) in acc.iter_mut().zip(rho).zip(emitted).zip(t) {
                *a += tt * (d * r + s) * e;
            }
        }
    }
}

/// `acc[b] += T[b] · ((a_d ρ[b] + a_s) ea[b] + (b_d ρ[b] + b_s) eb[b])`, with T = 1 when `throughput` is
/// `None`: two emitters seen from one vertex in one pass over the bands.
#[inline(always)]
fn add_reflected_pair_generic(
    acc: &mut [f64],
    throughput: Option<&[f64]>,
    rho: &[f64],
    a: LobeWeights,
    ea: &[f64],
    b: LobeWeights,
    eb: &[f64],
) {
    let term = |r: f64, x: f64, y: f64| {
        (a.diffuse * r + a.specular) * x + (b.diffuse * r + b.specular) * y
    };
    match throughput {
        None => {
            for (((s, &r), &x), &y) in acc.iter_mut().zip(rho).zip(ea).zip(eb) {
                *s += term(r, x, y);
            }
        }
        Some(t) => {
            for ((((s, &r), &x), &y), &tt) in acc.iter_mut().zip(rho).zip(ea).zip(eb).zip(t) {
                *s += tt * term(r, x, y);
            }
        }
    }
}

/// `T[b] ← T[b] · (d ρ[b] + s)`, starting from T = 1 when `first` is true.
#[inline(always)]
fn update_throughput_generic(t: &mut [f64], first: bool, rho: &[f64], lobe: LobeWeights) {
    let (d, s) = (lobe.diffuse, lobe.specular);
    if first {
        for (tt, &r) in t.iter_mut().zip(rho) {
            *tt = d * r + s;
        }
    } else {
        for (tt, &r) in t.iter_mut().zip(rho) {
            *tt *= d * r + s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflected_matches_hand_product() {
        let mut acc = vec![1.0, 2.0];
        let lobe = LobeWeights {
            diffuse: 0.5,
            specular: 0.1,
        };
        add_reflected(
            &mut acc,
            Some(&[2.0, 3.0]),
            &[0.2, 0.4],
            lobe,
            &[10.0, 20.0],
            2.0,
        );
        assert!((acc[0] - (1.0 + 2.0 * 2.0 * (0.5 * 0.2 + 0.1) * 10.0)).abs() < 1e-12);
        assert!((acc[1] - (2.0 + 2.0 * 3.0 * (0.5 * 0.4 + 0.1) * 20.0)).abs() < 1e-12);
    }

    #[test]
    fn reflected_pair_matches_two_single_passes() {
        let (rho, ea, eb, t) = (
            [0.2, 0.4, 0.7],
            [10.0, 20.0, 5.0],
            [1.0, 3.0, 9.0],
            [2.0, 0.5, 1.5],
        );
        let (a, b) = (
            LobeWeights {
                diffuse: 0.5,
                specular: 0.1,
            },
            LobeWeights {
                diffuse: 0.25,
                specular: 0.3,
            },
        );
        for throughput in [None, Some(&t[..])] {
            let mut want = vec![1.0, 2.0, 3.0];
            add_reflected(&mut want, throughput, &rho, a, &ea, 1.0);
            add_reflected(&mut want, throughput, &rho, b, &eb, 1.0);
            let mut got = vec![1.0, 2.0, 3.0];
            add_reflected_pair(&mut got, throughput, &rho, a, &ea, b, &eb);
            for (g, w) in got.iter().zip(&want) {
                assert!((g - w).abs() < 1e-12 * w.abs(), "{g} vs {w}");
            }
        }
    }
}

/// `acc[b] += w · a[b] · e[b]`, with a = 1 when `a` is `None`.
#[inline]
pub fn add_product(acc: &mut [f64], a: Option<&[f64]>, e: &[f64], w: f64) {
    match a {
        None => add_scaled(acc, w, e),
        Some(a) => {
            for ((s, &x), &y) in acc.iter_mut().zip(a).zip(e) {
                *s += w * x * y;
            }
        }
    }
}
