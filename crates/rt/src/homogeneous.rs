//! Homogeneous and beam particular solutions of the discrete-ordinate equations of one layer for
//! one azimuthal Fourier mode (Stamnes & Swanson 1981; Stamnes et al. 1988, STWJ eqs. 7–12).
//!
//! With `I± = I(τ, ±μ_i)` the mode-`m` equations are `±M dI±/dτ = (1 - D⁺W) I± - D⁻W I∓ - X± e^{-τ/μ0}`,
//! `D⁺_ij = D(μ_i, μ_j)`, `D⁻_ij = D(μ_i, -μ_j)`, `D(μ, μ') = ½ ω' Σ_l (2l+1) χ'_l Λ_l^m(μ) Λ_l^m(μ')`.
//! Solutions `G e^{∓kτ}` reduce to the `nn × nn` problem `(α-β)(α+β) S = k² S` for `S = G⁺ + G⁻`.
//! Instead of DISORT's non-symmetric `ASYMTX`, the two factors are made symmetric by the similarity
//! `V = (MW)^½`: `-V(α∓β)V⁻¹ = A, B` with `A_ij = δ_ij/μ_i - s_i s_j D_odd,ij`,
//! `B_ij = δ_ij/μ_i - s_i s_j D_even,ij`, `s_i = (c_i/μ_i)^½`, both symmetric positive (semi)definite.
//! With the Cholesky factor `A = L Lᵀ` the eigenvalues `k²` are those of the symmetric `Lᵀ B L`
//! (eigenvector `u`), and `V S = L u`, `V D = -k L⁻ᵀ u` with `D = G⁺ - G⁻`, which stays accurate as
//! `k → 0`. Symmetric eigen-solvers are robust and always return real eigenvalues.
//!
//! The beam particular solution `Z e^{-τ/μ0}` reduces the same way to
//! `(I - μ0² B A) V D_Z = μ0 (p - μ0 B q)` (with `p`, `q` the sum and difference of the weighted beam
//! sources), and `B A = L⁻ᵀ U Λ Uᵀ Lᵀ` turns its solution into products with the factors already at hand:
//! `O(nn²)` per layer instead of the `O(nstr³)` LU of the full `nstr × nstr` system; the factor
//! `1/(1 - μ0² k_j²)` shows the beam resonance explicitly.
//!
//! Conservative scattering (`k² ≈ 0` in mode 0) makes the pair `e^{±kτ}` degenerate; it is replaced
//! by the exact pair `I = 1` and `I(±μ_i) = τ ± h_i` with `(1 - D_odd W) h = μ` (error `O(k² τ²)`).
use crate::RtError;
use crate::symeig::SymEigen;

/// Below this `k²` the smallest mode-0 pair is treated as conservative (`O(k²τ²) ≤ 4e-10` for τ ≤ 200).
pub const CONSERVATIVE_K2: f64 = 1e-14;
/// ... or below this many ε of the largest `k²` (the round-off level of the eigen-solver).
const K2_NOISE_EPS: f64 = 32.0;

/// Solution of one layer for one Fourier mode, with the work space that produced it.
#[derive(Debug, Clone, Default)]
pub struct LayerMode {
    /// Eigenvalues `k_j >= 0`.
    pub k: Vec<f64>,
    /// `G⁺_j(d)` at `g[j * 2nn + d]`: direction `d < nn` is `+μ_d` (up), `d >= nn` is `-μ_{d-nn}` (down).
    /// The solution for `-k_j` is the same vector with the hemispheres swapped.
    pub g: Vec<f64>,
    /// If true, pair 0 is the conservative pair: column "top" is `1`, column "bottom" is `(t - a) ± h`.
    pub conservative: bool,
    /// `h_i` of the conservative pair.
    pub h: Vec<f64>,
    /// Beam particular solution `Z(d)` (multiplies `e^{-τ/μ0}` with τ the scaled depth from the top).
    pub z: Vec<f64>,
    /// `ω'(2l+1)χ'_l` for `l < nstr` (DISORT's `GL`).
    pub gl: Vec<f64>,
    /// Cholesky factor `L` of `A` (row-major lower triangle) and the symmetric `B`.
    la: Vec<f64>,
    lt: Vec<f64>,
    bm: Vec<f64>,
    /// Work: `B L`, then `Lᵀ B L`.
    t: Vec<f64>,
    cmat: Vec<f64>,
    /// Eigen-decomposition of `Lᵀ B L` (eigenvalues `k²` in the order of the eigenvectors).
    eig: SymEigen,
    /// `V = sqrt(μ_i c_i)`.
    v: Vec<f64>,
    w1: Vec<f64>,
    w2: Vec<f64>,
}

/// Quadrature and Legendre data of one Fourier mode, shared by all layers.
pub struct ModeGeometry<'a> {
    pub m: usize,
    pub nn: usize,
    pub nstr: usize,
    pub mu: &'a [f64],
    pub c: &'a [f64],
    /// `Λ_l^m(μ_i)` at `lam[i * nstr + l]`.
    pub lam: &'a [f64],
    /// `Λ_l^m(-μ0)` for `l < nstr`.
    pub lam0: &'a [f64],
}

fn numerical(message: String) -> RtError {
    RtError::Numerical { message }
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `x = L⁻ᵀ x` in place, with `lt = Lᵀ` row-major (upper triangular).
fn solve_lt(lt: &[f64], n: usize, x: &mut [f64]) {
    for i in (0..n).rev() {
        let row = &lt[i * n..(i + 1) * n];
        let v = x[i] - dot(&row[i + 1..], &x[i + 1..n]);
        x[i] = v / row[i];
    }
}

/// `y = Lᵀ x` with `lt = Lᵀ` row-major.
fn mul_lt(lt: &[f64], n: usize, x: &[f64], y: &mut [f64]) {
    for i in 0..n {
        y[i] = dot(&lt[i * n + i..(i + 1) * n], &x[i..n]);
    }
}

/// `y = L x` with `la = L` row-major (lower triangular).
fn mul_l(la: &[f64], n: usize, x: &[f64], y: &mut [f64]) {
    for i in 0..n {
        y[i] = dot(&la[i * n..i * n + i + 1], &x[..=i]);
    }
}

impl LayerMode {
    /// Computes the homogeneous solutions for scaled albedo `ssa_s` and moments `chi_s`, and returns
    /// the smallest `|1 - k μ0|` (beam resonance indicator).
    pub fn homogeneous(
        &mut self,
        geo: &ModeGeometry,
        ssa_s: f64,
        chi_s: &[f64],
        umu0: f64,
    ) -> Result<f64, RtError> {
        let (nn, nstr, m) = (geo.nn, geo.nstr, geo.m);
        self.gl.clear();
        self.gl
            .extend((0..nstr).map(|l| ssa_s * (2 * l + 1) as f64 * chi_s[l]));
        // the symmetric A (odd parity of l + m) and B (even parity)
        let la = &mut self.la;
        let bm = &mut self.bm;
        la.clear();
        la.resize(nn * nn, 0.0);
        bm.clear();
        bm.resize(nn * nn, 0.0);
        let gl = &self.gl[m..];
        for i in 0..nn {
            let li = &geo.lam[i * nstr + m..(i + 1) * nstr];
            for j in 0..=i {
                let lj = &geo.lam[j * nstr + m..(j + 1) * nstr];
                // l - m even at even offsets, odd at odd offsets
                let (mut even, mut odd) = (0.0, 0.0);
                let mut it = gl
                    .chunks_exact(2)
                    .zip(li.chunks_exact(2).zip(lj.chunks_exact(2)));
                for (g2, (a2, b2)) in &mut it {
                    even += g2[0] * a2[0] * b2[0];
                    odd += g2[1] * a2[1] * b2[1];
                }
                if gl.len() % 2 == 1 {
                    let r = gl.len() - 1;
                    even += gl[r] * li[r] * lj[r];
                }
                let ss = (geo.c[i] * geo.c[j] / (geo.mu[i] * geo.mu[j])).sqrt();
                let d = if i == j { 1.0 / geo.mu[i] } else { 0.0 };
                la[i * nn + j] = d - ss * odd;
                bm[i * nn + j] = d - ss * even;
                bm[j * nn + i] = bm[i * nn + j];
            }
        }
        // Cholesky A = L Lᵀ in place (lower triangle of `la`, row-major)
        for j in 0..nn {
            let mut d = la[j * nn + j];
            for k in 0..j {
                d -= la[j * nn + k] * la[j * nn + k];
            }
            if !(d > 0.0) {
                return Err(numerical(format!(
                    "mode {m}: odd-parity matrix not positive definite (phase moments |chi_k| >= 1?)"
                )));
            }
            let d = d.sqrt();
            la[j * nn + j] = d;
            for i in j + 1..nn {
                let mut v = la[i * nn + j];
                for k in 0..j {
                    v -= la[i * nn + k] * la[j * nn + k];
                }
                la[i * nn + j] = v / d;
            }
            for i in 0..j {
                la[i * nn + j] = 0.0;
            }
        }
        let lt = &mut self.lt;
        lt.clear();
        lt.resize(nn * nn, 0.0);
        for i in 0..nn {
            for j in 0..=i {
                lt[j * nn + i] = la[i * nn + j];
            }
        }
        // C = Lᵀ B L (symmetric): with `t = (B L)ᵀ = Lᵀ B`, `C_ij = Σ_k Lᵀ_ik t_jk`
        let t = &mut self.t;
        t.clear();
        t.resize(nn * nn, 0.0);
        for i in 0..nn {
            let bi = &bm[i * nn..(i + 1) * nn];
            for j in 0..nn {
                t[j * nn + i] = dot(&bi[j..], &lt[j * nn + j..(j + 1) * nn]);
            }
        }
        let cmat = &mut self.cmat;
        cmat.clear();
        cmat.resize(nn * nn, 0.0);
        for i in 0..nn {
            for j in 0..=i {
                let v = dot(&lt[i * nn + i..(i + 1) * nn], &t[j * nn + i..(j + 1) * nn]);
                cmat[i * nn + j] = v;
                cmat[j * nn + i] = v;
            }
        }
        self.eig
            .decompose(cmat, nn)
            .map_err(|_| numerical(format!("mode {m}: eigen-solver did not converge")))?;
        let (k2, u) = (&self.eig.values, &self.eig.vectors);
        self.k.clear();
        self.k.extend(k2.iter().map(|&v| v.max(0.0).sqrt()));
        // conservative pair: the smallest eigenvalue of mode 0
        let (jmin, k2min) =
            k2.iter()
                .copied()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |acc, (j, v)| if v < acc.1 { (j, v) } else { acc },
                );
        // The eigenvalues carry an absolute error of order ε·max k²; below that level `k²` is noise and
        // the exponential pair would make the boundary system nearly singular. Exactly conservative
        // layers (ω' = 1) have k = 0 in mode 0 whatever the round-off.
        let k2max = k2.iter().fold(0.0f64, |a, &v| a.max(v));
        let k2_noise = CONSERVATIVE_K2.max(K2_NOISE_EPS * f64::EPSILON * k2max);
        self.conservative = m == 0 && (ssa_s >= 1.0 || k2min < k2_noise);
        self.v.clear();
        self.v
            .extend((0..nn).map(|i| (geo.mu[i] * geo.c[i]).sqrt()));
        let n2 = 2 * nn;
        self.g.clear();
        self.g.resize(n2 * nn, 0.0);
        let (x, lu) = (&mut self.w1, &mut self.w2);
        lu.clear();
        lu.resize(nn, 0.0);
        for j in 0..nn {
            let uj = &u[j * nn..(j + 1) * nn];
            // x = L⁻ᵀ u_j, lu = L u_j
            x.clear();
            x.extend_from_slice(uj);
            solve_lt(lt, nn, x);
            mul_l(la, nn, uj, lu);
            for i in 0..nn {
                let v = self.v[i];
                let s = lu[i] / v;
                let d = -self.k[j] * x[i] / v;
                self.g[j * n2 + i] = 0.5 * (s + d);
                self.g[j * n2 + nn + i] = 0.5 * (s - d);
            }
        }
        if self.conservative {
            // put the conservative pair first
            if jmin != 0 {
                self.k.swap(0, jmin);
                for d in 0..n2 {
                    self.g.swap(d, jmin * n2 + d);
                }
            }
            self.k[0] = 0.0;
            for d in 0..n2 {
                self.g[d] = 1.0;
            }
            // h = (A⁻¹ r)_i / sqrt(c_i μ_i), r_i = sqrt(c_i μ_i)
            let y = &mut self.w2;
            y.clear();
            y.extend_from_slice(&self.v);
            for i in 0..nn {
                let row = &la[i * nn..(i + 1) * nn];
                y[i] = (y[i] - dot(&row[..i], &y[..i])) / row[i];
            }
            solve_lt(lt, nn, y);
            self.h.clear();
            self.h.extend((0..nn).map(|i| y[i] / self.v[i]));
        }
        let mut res = f64::INFINITY;
        for &k in &self.k {
            res = res.min((1.0 - k * umu0).abs());
        }
        Ok(res)
    }

    /// Solves for the beam particular solution `Z` with beam irradiance `fbeam` (normal to the beam),
    /// from the factors of the last [`homogeneous`](Self::homogeneous) call (see the module docs).
    pub fn particular(&mut self, geo: &ModeGeometry, fbeam: f64, umu0: f64) -> Result<(), RtError> {
        let (nn, nstr, m) = (geo.nn, geo.nstr, geo.m);
        let n2 = 2 * nn;
        self.z.clear();
        self.z.resize(n2, 0.0);
        if fbeam == 0.0 || self.gl.iter().all(|&v| v == 0.0) {
            return Ok(());
        }
        let fac = fbeam / (4.0 * std::f64::consts::PI) * if m == 0 { 1.0 } else { 2.0 };
        // p = s_i (X⁺ + X⁻)_i (even parity), q = s_i (X⁺ - X⁻)_i (odd), s_i = sqrt(c_i / μ_i)
        let (p, q) = (&mut self.w1, &mut self.w2);
        p.clear();
        q.clear();
        let gl = &self.gl[m..];
        let l0 = &geo.lam0[m..nstr];
        for i in 0..nn {
            let li = &geo.lam[i * nstr + m..(i + 1) * nstr];
            let (mut even, mut odd) = (0.0, 0.0);
            for (r, ((g, a), b)) in gl.iter().zip(li).zip(l0).enumerate() {
                if r % 2 == 0 {
                    even += g * a * b;
                } else {
                    odd += g * a * b;
                }
            }
            let s = (geo.c[i] / geo.mu[i]).sqrt();
            p.push(2.0 * fac * even * s);
            q.push(2.0 * fac * odd * s);
        }
        let (la, lt, bm) = (&self.la, &self.lt, &self.bm);
        let (u, k2) = (&self.eig.vectors, &self.eig.values);
        // r = p - μ0 B q into `t[nn..]`, then y = Lᵀ r into `t[..nn]`
        let y = &mut self.t;
        y.clear();
        y.resize(2 * nn, 0.0);
        let (yl, yr) = y.split_at_mut(nn);
        for i in 0..nn {
            yr[i] = p[i] - umu0 * dot(&bm[i * nn..(i + 1) * nn], q);
        }
        mul_lt(lt, nn, yr, yl);
        // w = U diag(1/(1 - μ0² k²)) Uᵀ y
        let w = &mut self.cmat;
        w.clear();
        w.resize(nn, 0.0);
        for j in 0..nn {
            let uj = &u[j * nn..(j + 1) * nn];
            let a = dot(uj, yl) / (1.0 - umu0 * umu0 * k2[j]);
            for (wi, x) in w.iter_mut().zip(uj) {
                *wi += a * x;
            }
        }
        // D~ = μ0 L⁻ᵀ w, S~ = μ0 (q - L Lᵀ D~)
        solve_lt(lt, nn, w);
        for wi in w.iter_mut() {
            *wi *= umu0;
        }
        mul_lt(lt, nn, w, yl);
        mul_l(la, nn, yl, yr);
        for i in 0..nn {
            let s = umu0 * (q[i] - yr[i]) / self.v[i];
            let d = w[i] / self.v[i];
            self.z[i] = 0.5 * (s + d);
            self.z[nn + i] = 0.5 * (s - d);
        }
        if self.z.iter().any(|v| !v.is_finite()) {
            return Err(numerical(format!(
                "mode {m}: singular beam particular-solution system"
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::legendre::assoc_legendre;
    use crate::quadrature::double_gauss;

    /// Residual of the full `2nn` beam system (the form DISORT solves by LU) for the reduced solution.
    fn residual(nstr: usize, m: usize, ssa: f64, chi: &[f64], umu0: f64) -> f64 {
        let nn = nstr / 2;
        let (mu, c) = double_gauss(nn);
        let mut lam = vec![0.0; nn * nstr];
        for i in 0..nn {
            assoc_legendre(m, nstr - 1, mu[i], &mut lam[i * nstr..(i + 1) * nstr]);
        }
        let mut lam0 = vec![0.0; nstr];
        assoc_legendre(m, nstr - 1, -umu0, &mut lam0);
        let geo = ModeGeometry {
            m,
            nn,
            nstr,
            mu: &mu,
            c: &c,
            lam: &lam,
            lam0: &lam0,
        };
        let mut lm = LayerMode::default();
        lm.homogeneous(&geo, ssa, chi, umu0).unwrap();
        lm.particular(&geo, 1.0, umu0).unwrap();
        let fac = 1.0 / (4.0 * std::f64::consts::PI) * if m == 0 { 1.0 } else { 2.0 };
        let d = |i: usize, j: usize, sj: f64| -> f64 {
            (m..nstr)
                .map(|l| {
                    let p = if (l + m) % 2 == 0 { 1.0 } else { sj };
                    0.5 * lm.gl[l] * lam[i * nstr + l] * lam[j * nstr + l] * p
                })
                .sum()
        };
        let mut worst: f64 = 0.0;
        let zmax = lm.z.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for (sgn, off) in [(1.0, 0), (-1.0, nn)] {
            for i in 0..nn {
                // row for direction sgn*μ_i
                let x: f64 = (m..nstr)
                    .map(|l| {
                        let p = if (l + m) % 2 == 0 { 1.0 } else { sgn };
                        lm.gl[l] * lam[i * nstr + l] * lam0[l] * p
                    })
                    .sum();
                let mut v = (1.0 + sgn * mu[i] / umu0) * lm.z[off + i] - fac * x;
                for j in 0..nn {
                    // D(sgn μ_i, μ_j) and D(sgn μ_i, -μ_j)
                    let (dp, dm) = (d(i, j, sgn), d(i, j, -sgn));
                    v -= c[j] * (dp * lm.z[j] + dm * lm.z[nn + j]);
                }
                worst = worst.max(v.abs() / zmax.max(1e-300));
            }
        }
        worst
    }

    #[test]
    fn reduced_particular_solution_solves_the_full_system() {
        let hg: Vec<f64> = (0..64).map(|k| 0.8f64.powi(k)).collect();
        let iso = {
            let mut v = vec![0.0; 64];
            v[0] = 1.0;
            v
        };
        for &(nstr, m, ssa, umu0) in &[
            (16usize, 0usize, 1.0, 0.1),
            (16, 0, 0.9, 0.5),
            (16, 3, 0.9, 0.5),
            (32, 0, 0.999999, 0.8),
            (4, 1, 0.5, 0.3),
        ] {
            for chi in [&hg, &iso] {
                let r = residual(nstr, m, ssa, &chi[..nstr], umu0);
                assert!(
                    r < 1e-12,
                    "nstr={nstr} m={m} ssa={ssa} umu0={umu0}: residual {r:e}"
                );
            }
        }
    }
}
