//! Double-Gauss quadrature (Sykes 1951): Gauss–Legendre on each hemisphere `[0, 1]`, as in DISORT.
//! Double-Gauss integrates half-range moments exactly, which is what the hemispheric fluxes and
//! the Lambertian boundary condition need, and it keeps the nodes dense near the horizon.

/// Gauss–Legendre nodes and weights on `[-1, 1]` (Newton iteration on `P_n`, nodes ascending).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        // Initial guess (Tricomi), then Newton on P_n.
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 1.0;
        // Newton converges quadratically from Tricomi's guess (4–6 steps); stop at the rounding level
        // (|dz| below a few ulps: asking for 1e-16 made large n run all 100 iterations near z = ±1).
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * z * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 {
                1.0
            } else if n == 1 {
                z
            } else {
                p1
            };
            let pnm1 = if n == 1 { 1.0 } else { p0 };
            dp = nf * (z * pn - pnm1) / (z * z - 1.0);
            let dz = pn / dp;
            z -= dz;
            if dz.abs() <= 4.0 * f64::EPSILON * z.abs().max(1e-3) {
                break;
            }
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        let wi = 2.0 / ((1.0 - z * z) * dp * dp);
        w[i] = wi;
        w[n - 1 - i] = wi;
    }
    (x, w)
}

/// Double-Gauss nodes `mu_i` in `(0, 1)` (ascending) and weights `c_i` with `Σ c_i = 1`, `nn` per hemisphere.
pub fn double_gauss(nn: usize) -> (Vec<f64>, Vec<f64>) {
    let (x, w) = gauss_legendre(nn);
    let mu = x.iter().map(|&xi| 0.5 * (xi + 1.0)).collect();
    let c = w.iter().map(|&wi| 0.5 * wi).collect();
    (mu, c)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn integrates_polynomials_exactly() {
        for nn in [1usize, 2, 5, 8, 16, 32] {
            let (mu, c) = double_gauss(nn);
            // int_0^1 mu^k = 1/(k+1) exactly for k <= 2nn-1
            for k in 0..2 * nn {
                let s: f64 = mu.iter().zip(&c).map(|(m, w)| w * m.powi(k as i32)).sum();
                assert!(
                    (s - 1.0 / (k as f64 + 1.0)).abs() < 1e-13,
                    "nn={nn} k={k} s={s}"
                );
            }
        }
    }
}
