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
use crate::dense::{
    ACC_MAX, Dim, accumulate, accumulate_into, avx2_dispatch, axpy, dot, with_streams,
};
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
    /// `G⁺_j(d)` at `gt[d * nn + j]`: direction `d < nn` is `+μ_d` (up), `d >= nn` is `-μ_{d-nn}`
    /// (down). The solution for `-k_j` is the same vector with the hemispheres swapped.
    pub gt: Vec<f64>,
    /// If true, pair 0 is the conservative pair: column "top" is `1`, column "bottom" is `(t - a) ± h`.
    pub conservative: bool,
    /// `h_i` of the conservative pair.
    pub h: Vec<f64>,
    /// Beam particular solution `Z(d)` (multiplies `e^{-τ/μ0}` with τ the scaled depth from the top).
    pub z: Vec<f64>,
    /// `ω'(2l+1)χ'_l` for `l < nstr` (DISORT's `GL`).
    pub gl: Vec<f64>,
    /// `gl_l Λ_l(μ_i)` split by the parity of `l - m` (layout of [`ModeGeometry::lam_par`]).
    pub ya: Vec<f64>,
    /// Number of terms of each parity (even, odd of `l - m`) up to the last non-zero `gl_l`.
    pub nterms: [usize; 2],
    /// Cholesky factor `L` of `A` (row-major lower triangle) and the symmetric `B`.
    la: Vec<f64>,
    lt: Vec<f64>,
    bm: Vec<f64>,
    /// Work: `B L`, then `Lᵀ B L`.
    t: Vec<f64>,
    cmat: Vec<f64>,
    /// Eigen-decomposition of `Lᵀ B L` (eigenvalues `k²` in the order of the eigenvectors).
    eig: SymEigen,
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
    /// `s_i = (c_i / μ_i)^½` and `v_i = (c_i μ_i)^½`.
    pub s: &'a [f64],
    pub v: &'a [f64],
    /// `Λ_l^m(μ_i)` at `lam[i * nstr + l]`.
    pub lam: &'a [f64],
    /// `Λ_l^m(-μ0)` for `l < nstr`.
    pub lam0: &'a [f64],
    /// Terms per parity, `nh = ⌈(nstr - m)/2⌉`.
    pub nh: usize,
    /// `Λ_{m+2r+p}^m(μ_i)` at `lam_par[(2i + p) nh + r]` (`p = 0` even, `1` odd `l - m`; zero padded).
    pub lam_par: &'a [f64],
    /// `Λ_{m+2r+p}^m(-μ0)` at `lam0_par[p nh + r]`.
    pub lam0_par: &'a [f64],
    /// The table of the nodes transposed: `Λ_{m+2r+p}^m(μ_j)` at `lam_par_t[(p nh + r) nn + j]`.
    pub lam_par_t: &'a [f64],
}

/// Writes the transpose of the node table `lam_par` ([`ModeGeometry::lam_par`], `nn` nodes) to
/// `out[(p nh + r) nn + j]` ([`ModeGeometry::lam_par_t`]).
pub fn transpose_parity(lam_par: &[f64], nn: usize, nh: usize, out: &mut Vec<f64>) {
    out.clear();
    out.resize(2 * nh * nn, 0.0);
    for j in 0..nn {
        for p in 0..2 {
            for r in 0..nh {
                out[(p * nh + r) * nn + j] = lam_par[(2 * j + p) * nh + r];
            }
        }
    }
}

/// Writes `lam[m + 2r + p]` (`p = 0, 1`, zero beyond `lam`) to `out[p nh + r]`, the parity-split layout
/// of [`ModeGeometry::lam_par`] for one direction.
pub fn split_parity(lam: &[f64], m: usize, nh: usize, out: &mut [f64]) {
    for p in 0..2 {
        for r in 0..nh {
            out[p * nh + r] = lam.get(m + 2 * r + p).copied().unwrap_or(0.0);
        }
    }
}

fn numerical(message: String) -> RtError {
    RtError::Numerical { message }
}

/// `x = L⁻ᵀ x` in place, with `lt = Lᵀ` row-major (upper triangular).
#[inline(always)]
fn solve_lt(lt: &[f64], n: usize, x: &mut [f64]) {
    for i in (0..n).rev() {
        let row = &lt[i * n..(i + 1) * n];
        let v = x[i] - dot(&row[i + 1..], &x[i + 1..n]);
        x[i] = v / row[i];
    }
}

/// `y = Lᵀ x` with `lt = Lᵀ` row-major, zero below the diagonal: whole rows (a fixed length once
/// inlined with a constant `n`) cost less than the variable-length triangle.
#[inline(always)]
fn mul_lt(lt: &[f64], n: usize, x: &[f64], y: &mut [f64]) {
    for i in 0..n {
        y[i] = dot(&lt[i * n..(i + 1) * n], &x[..n]);
    }
}

/// `y = L x` with `la = L` row-major, zero above the diagonal (whole rows, as [`mul_lt`]).
#[inline(always)]
fn mul_l(la: &[f64], n: usize, x: &[f64], y: &mut [f64]) {
    for i in 0..n {
        y[i] = dot(&la[i * n..(i + 1) * n], &x[..n]);
    }
}

impl LayerMode {
    avx2_dispatch! {
        /// Computes the homogeneous solutions for scaled albedo `ssa_s` and moments `chi_s`, and returns
        /// the smallest `|1 - k μ0|` (beam resonance indicator).
        pub fn homogeneous / homogeneous_avx2 => homogeneous_impl(
            &mut self,
            geo: &ModeGeometry,
            ssa_s: f64,
            chi_s: &[f64],
            umu0: f64,
        ) -> Result<f64, RtError>
    }

    #[inline(always)]
    fn homogeneous_impl(
        &mut self,
        geo: &ModeGeometry,
        ssa_s: f64,
        chi_s: &[f64],
        umu0: f64,
    ) -> Result<f64, RtError> {
        with_streams!(geo.nn, |nd| {
            self.homogeneous_sized(geo, ssa_s, chi_s, nd)?;
            self.decompose(geo)?;
            self.solutions_sized(geo, ssa_s, umu0, nd)
        })
    }

    avx2_dispatch! {
        /// The first part of [`homogeneous`](Self::homogeneous): forms the symmetric eigenproblem
        /// `Lᵀ B L` and leaves its decomposition to [`decompose_pair`](Self::decompose_pair) (two
        /// layers at once) or [`decompose`](Self::decompose), and the solutions to
        /// [`solutions`](Self::solutions).
        pub fn eigenproblem / eigenproblem_avx2 => eigenproblem_impl(
            &mut self,
            geo: &ModeGeometry,
            ssa_s: f64,
            chi_s: &[f64],
        ) -> Result<(), RtError>
    }

    #[inline(always)]
    fn eigenproblem_impl(
        &mut self,
        geo: &ModeGeometry,
        ssa_s: f64,
        chi_s: &[f64],
    ) -> Result<(), RtError> {
        with_streams!(geo.nn, |nd| self.homogeneous_sized(geo, ssa_s, chi_s, nd))
    }

    /// Decomposes the eigenproblem of [`eigenproblem`](Self::eigenproblem).
    pub fn decompose(&mut self, geo: &ModeGeometry) -> Result<(), RtError> {
        let (nn, m) = (geo.nn, geo.m);
        let [ne, no] = self.nterms;
        if ne + no == 0 {
            self.eig.set_diagonal(&self.cmat, nn);
            return Ok(());
        }
        self.eig
            .decompose(&self.cmat, nn)
            .map_err(|_| numerical(format!("mode {m}: eigen-solver did not converge")))
    }

    /// [`decompose`](Self::decompose) for two layers, with the two eigen-solutions interleaved
    /// ([`SymEigen::decompose_pair`], the same results): their serial chains of square roots and
    /// divisions overlap.
    pub fn decompose_pair(
        &mut self,
        other: &mut LayerMode,
        geo: &ModeGeometry,
    ) -> Result<(), RtError> {
        let (nn, m) = (geo.nn, geo.m);
        if self.nterms == [0, 0] || other.nterms == [0, 0] {
            self.decompose(geo)?;
            return other.decompose(geo);
        }
        self.eig
            .decompose_pair(&mut other.eig, &self.cmat, &other.cmat, nn)
            .map_err(|_| numerical(format!("mode {m}: eigen-solver did not converge")))
    }

    avx2_dispatch! {
        /// The last part of [`homogeneous`](Self::homogeneous), after [`eigenproblem`](Self::eigenproblem)
        /// and [`decompose`](Self::decompose): the solutions; returns the smallest `|1 - k μ0|`.
        pub fn solutions / solutions_avx2 => solutions_impl(
            &mut self,
            geo: &ModeGeometry,
            ssa_s: f64,
            umu0: f64,
        ) -> Result<f64, RtError>
    }

    #[inline(always)]
    fn solutions_impl(
        &mut self,
        geo: &ModeGeometry,
        ssa_s: f64,
        umu0: f64,
    ) -> Result<f64, RtError> {
        with_streams!(geo.nn, |nd| self.solutions_sized(geo, ssa_s, umu0, nd))
    }

    #[inline(always)]
    fn homogeneous_sized<D: Dim>(
        &mut self,
        geo: &ModeGeometry,
        ssa_s: f64,
        chi_s: &[f64],
        nd: D,
    ) -> Result<(), RtError> {
        let (nn, nstr, m, nh) = (nd.get(), geo.nstr, geo.m, geo.nh);
        debug_assert_eq!(nn, geo.nn);
        self.gl.clear();
        self.gl
            .extend((0..nstr).map(|l| ssa_s * (2 * l + 1) as f64 * chi_s[l]));
        // terms of each parity of l - m up to its last non-zero gl_l (Rayleigh in mode 0: l = 0, 2)
        let nt = |p: usize| {
            (0..nh)
                .rev()
                .find(|&r| m + 2 * r + p < nstr && self.gl[m + 2 * r + p] != 0.0)
                .map_or(0, |r| r + 1)
        };
        self.nterms = [nt(0), nt(1)];
        let [ne, no] = self.nterms;
        // gl split by parity like the Legendre rows, so that each row of `ya` is one contiguous product
        let glp = &mut self.w2;
        glp.clear();
        glp.resize(2 * nh, 0.0);
        for (p, cnt) in [(0, ne), (1, no)] {
            for (r, g) in glp[p * nh..p * nh + cnt].iter_mut().enumerate() {
                *g = self.gl[m + 2 * r + p];
            }
        }
        self.ya.resize(2 * nn * nh, 0.0);
        for i in 0..nn {
            for (p, cnt) in [(0, ne), (1, no)] {
                let o = (2 * i + p) * nh;
                for ((y, g), l) in self.ya[o..o + cnt]
                    .iter_mut()
                    .zip(&glp[p * nh..p * nh + cnt])
                    .zip(&geo.lam_par[o..o + cnt])
                {
                    *y = g * l;
                }
            }
        }
        // the symmetric A (odd parity of l + m) and B (even parity) as products with the transposed
        // Legendre table `lam_par_t` (rows of fixed length nn);
        // the lower triangles are kept and mirrored, so both are exactly symmetric
        let ltab = geo.lam_par_t;
        let la = &mut self.la;
        let bm = &mut self.bm;
        // every entry is written below (no zeroing needed)
        la.resize(nn * nn, 0.0);
        bm.resize(nn * nn, 0.0);
        // (rows as `chunks_exact`: their length is then the constant `nn` for the compiler)
        let rows = la[..nn * nn]
            .chunks_exact_mut(nn)
            .zip(bm[..nn * nn].chunks_exact_mut(nn));
        for (i, (ai, bi)) in rows.enumerate() {
            let (ye, yo) = (
                &self.ya[2 * i * nh..2 * i * nh + ne],
                &self.ya[(2 * i + 1) * nh..(2 * i + 1) * nh + no],
            );
            accumulate_into(
                ai,
                yo.iter()
                    .zip(ltab.chunks_exact(nn).skip(nh))
                    .map(|(&y, r)| (y, r)),
            );
            accumulate_into(
                bi,
                ye.iter().zip(ltab.chunks_exact(nn)).map(|(&y, r)| (y, r)),
            );
            let si = geo.s[i];
            for j in 0..nn {
                let ss = si * geo.s[j];
                ai[j] = -ss * ai[j];
                bi[j] = -ss * bi[j];
            }
            let d = 1.0 / geo.mu[i];
            ai[i] += d;
            bi[i] += d;
        }
        for i in 0..nn {
            for j in 0..i {
                bm[j * nn + i] = bm[i * nn + j];
            }
        }
        // A is diagonal when no odd-parity moment scatters (Rayleigh or isotropic in mode 0): then
        // L = A^½ and C = L B L need no factorisation, and with no scattering at all C is diagonal.
        let diag_a = no == 0;
        if diag_a {
            for i in 0..nn {
                la[i * nn + i] = la[i * nn + i].sqrt();
            }
        } else {
            // Cholesky A = L Lᵀ in place (lower triangle of `la`, row-major)
            for j in 0..nn {
                let (head, tail) = la.split_at_mut((j + 1) * nn);
                let rj = &mut head[j * nn..];
                let d = rj[j] - dot(&rj[..j], &rj[..j]);
                if !(d > 0.0) {
                    return Err(numerical(format!(
                        "mode {m}: odd-parity matrix not positive definite (phase moments |chi_k| >= 1?)"
                    )));
                }
                let d = d.sqrt();
                rj[j] = d;
                for v in rj[j + 1..].iter_mut() {
                    *v = 0.0;
                }
                let rj = &*rj;
                let inv = 1.0 / d;
                for ri in tail.chunks_exact_mut(nn) {
                    ri[j] = (ri[j] - dot(&ri[..j], &rj[..j])) * inv;
                }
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
        let cmat = &mut self.cmat;
        cmat.resize(nn * nn, 0.0);
        if diag_a {
            let dg = &mut self.w1;
            dg.clear();
            dg.extend((0..nn).map(|i| la[i * nn + i]));
            for i in 0..nn {
                let di = dg[i];
                for ((c, b), dj) in cmat[i * nn..(i + 1) * nn]
                    .iter_mut()
                    .zip(&bm[i * nn..(i + 1) * nn])
                    .zip(&dg[..nn])
                {
                    *c = di * b * dj;
                }
            }
        } else {
            // C = Lᵀ B L: `t = B L` and `C_i = Σ_{k ≥ i} L_ki t_k` row by row (axpy form over rows of
            // fixed length, the zeros above the diagonal of L included), then mirrored
            let t = &mut self.t;
            t.resize(nn * nn, 0.0);
            let lrows = || la[..nn * nn].chunks_exact(nn);
            for (ti, bi) in t[..nn * nn]
                .chunks_exact_mut(nn)
                .zip(bm[..nn * nn].chunks_exact(nn))
            {
                accumulate_into(ti, bi.iter().zip(lrows()).map(|(&b, r)| (b, r)));
            }
            for (i, ci) in cmat[..nn * nn].chunks_exact_mut(nn).enumerate() {
                let terms = (t[..nn * nn].chunks_exact(nn).zip(lrows()))
                    .skip(i)
                    .map(|(tk, lk)| (lk[i], tk));
                accumulate_into(ci, terms);
            }
            for i in 0..nn {
                for j in 0..i {
                    cmat[i * nn + j] = cmat[j * nn + i];
                }
            }
        }
        Ok(())
    }

    #[inline(always)]
    fn solutions_sized<D: Dim>(
        &mut self,
        geo: &ModeGeometry,
        ssa_s: f64,
        umu0: f64,
        nd: D,
    ) -> Result<f64, RtError> {
        let (nn, m) = (nd.get(), geo.m);
        let (la, lt) = (&self.la, &self.lt);
        let diag_a = self.nterms[1] == 0;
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
        let n2 = 2 * nn;
        // with `Uc[k][j] = u_j[k]`: `Y = L Uc` and `X = L⁻ᵀ Uc` row by row (axpy form, vectorisable)
        let uc = &mut self.w1;
        uc.resize(nn * nn, 0.0);
        for j in 0..nn {
            for k in 0..nn {
                uc[k * nn + j] = u[j * nn + k];
            }
        }
        let (ym, xm) = (&mut self.cmat, &mut self.t);
        ym.resize(nn * nn, 0.0);
        xm.resize(nn * nn, 0.0);
        if diag_a {
            for i in 0..nn {
                let d = la[i * nn + i];
                for (c, (y, x)) in uc[i * nn..(i + 1) * nn].iter().zip(
                    ym[i * nn..(i + 1) * nn]
                        .iter_mut()
                        .zip(&mut xm[i * nn..(i + 1) * nn]),
                ) {
                    *y = c * d;
                    *x = c / d;
                }
            }
        } else {
            let urows = || uc[..nn * nn].chunks_exact(nn);
            for (i, (yi, li)) in ym[..nn * nn]
                .chunks_exact_mut(nn)
                .zip(la[..nn * nn].chunks_exact(nn))
                .enumerate()
            {
                accumulate_into(yi, li[..=i].iter().zip(urows()).map(|(&l, u)| (l, u)));
            }
            for i in (0..nn).rev() {
                let (head, tail) = xm.split_at_mut((i + 1) * nn);
                let xi = &mut head[i * nn..][..nn];
                xi.copy_from_slice(&uc[i * nn..(i + 1) * nn]);
                accumulate(
                    xi,
                    (tail.chunks_exact(nn).enumerate())
                        .map(|(k, xk)| (-lt[i * nn + i + 1 + k], xk)),
                );
                let inv = 1.0 / lt[i * nn + i];
                for v in xi.iter_mut() {
                    *v *= inv;
                }
            }
        }
        self.gt.resize(n2 * nn, 0.0);
        {
            // rows formed in local arrays, then stored (see `dense::accumulate`)
            let (gus, gds) = self.gt[..n2 * nn].split_at_mut(nn * nn);
            let kk = &self.k[..nn];
            let rows = (gus.chunks_exact_mut(nn).zip(gds.chunks_exact_mut(nn))).zip(
                ym[..nn * nn]
                    .chunks_exact(nn)
                    .zip(xm[..nn * nn].chunks_exact(nn)),
            );
            for (i, ((gu, gd), (yi, xi))) in rows.enumerate() {
                let vi = 1.0 / geo.v[i];
                if nn <= ACC_MAX {
                    let mut bu = [0.0f64; ACC_MAX];
                    let mut bd = [0.0f64; ACC_MAX];
                    for j in 0..nn {
                        let s = yi[j] * vi;
                        let d = -kk[j] * xi[j] * vi;
                        bu[j] = 0.5 * (s + d);
                        bd[j] = 0.5 * (s - d);
                    }
                    gu.copy_from_slice(&bu[..nn]);
                    gd.copy_from_slice(&bd[..nn]);
                } else {
                    for j in 0..nn {
                        let s = yi[j] * vi;
                        let d = -kk[j] * xi[j] * vi;
                        gu[j] = 0.5 * (s + d);
                        gd[j] = 0.5 * (s - d);
                    }
                }
            }
        }

        if self.conservative {
            // put the conservative pair first
            if jmin != 0 {
                self.k.swap(0, jmin);
                for d in 0..n2 {
                    self.gt.swap(d * nn, d * nn + jmin);
                }
            }
            self.k[0] = 0.0;
            for d in 0..n2 {
                self.gt[d * nn] = 1.0;
            }
            // h = (A⁻¹ r)_i / sqrt(c_i μ_i), r_i = sqrt(c_i μ_i)
            let y = &mut self.w2;
            y.clear();
            y.extend_from_slice(geo.v);
            for i in 0..nn {
                let row = &la[i * nn..(i + 1) * nn];
                y[i] = (y[i] - dot(&row[..i], &y[..i])) / row[i];
            }
            solve_lt(lt, nn, y);
            self.h.clear();
            self.h.extend((0..nn).map(|i| y[i] / geo.v[i]));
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
        self.particular_dispatch(geo, fbeam, umu0)
    }

    avx2_dispatch! {
        fn particular_dispatch / particular_avx2 => particular_impl(
            &mut self,
            geo: &ModeGeometry,
            fbeam: f64,
            umu0: f64,
        ) -> Result<(), RtError>
    }

    #[inline(always)]
    fn particular_impl(
        &mut self,
        geo: &ModeGeometry,
        fbeam: f64,
        umu0: f64,
    ) -> Result<(), RtError> {
        with_streams!(geo.nn, |nd| self.particular_sized(geo, fbeam, umu0, nd))
    }

    #[inline(always)]
    fn particular_sized<D: Dim>(
        &mut self,
        geo: &ModeGeometry,
        fbeam: f64,
        umu0: f64,
        nd: D,
    ) -> Result<(), RtError> {
        let (nn, m, nh) = (nd.get(), geo.m, geo.nh);
        debug_assert_eq!(nn, geo.nn);
        let [ne, no] = self.nterms;
        self.z.clear();
        self.z.resize(2 * nn, 0.0);
        if fbeam == 0.0 || ne + no == 0 {
            return Ok(());
        }
        let fac = fbeam / (4.0 * std::f64::consts::PI) * if m == 0 { 1.0 } else { 2.0 };
        // p = s_i (X⁺ + X⁻)_i (even parity), q = s_i (X⁺ - X⁻)_i (odd), s_i = sqrt(c_i / μ_i)
        let (p, q) = (&mut self.w1, &mut self.w2);
        p.clear();
        q.clear();
        let (l0e, l0o) = (&geo.lam0_par[..ne], &geo.lam0_par[nh..nh + no]);
        for i in 0..nn {
            let even = dot(&self.ya[2 * i * nh..2 * i * nh + ne], l0e);
            let odd = dot(&self.ya[(2 * i + 1) * nh..(2 * i + 1) * nh + no], l0o);
            let s = geo.s[i];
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
        w.resize(nn, 0.0);
        if nn <= ACC_MAX {
            // the coefficients first, then one accumulation over the rows of U (same sums)
            let mut a = [0.0f64; ACC_MAX];
            let urows = || u[..nn * nn].chunks_exact(nn);
            for ((aj, uj), &k2j) in a.iter_mut().zip(urows()).zip(&k2[..nn]) {
                *aj = dot(uj, yl) / (1.0 - umu0 * umu0 * k2j);
            }
            accumulate_into(&mut w[..nn], a[..nn].iter().copied().zip(urows()));
        } else {
            w.fill(0.0);
            for j in 0..nn {
                let uj = &u[j * nn..(j + 1) * nn];
                let a = dot(uj, yl) / (1.0 - umu0 * umu0 * k2[j]);
                axpy(w, a, uj);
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
            let s = umu0 * (q[i] - yr[i]) / geo.v[i];
            let d = w[i] / geo.v[i];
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
        let nh = (nstr - m).div_ceil(2);
        let mut lam_par = vec![0.0; 2 * nh * nn];
        for i in 0..nn {
            split_parity(
                &lam[i * nstr..(i + 1) * nstr],
                m,
                nh,
                &mut lam_par[2 * i * nh..2 * (i + 1) * nh],
            );
        }
        let mut lam0_par = vec![0.0; 2 * nh];
        split_parity(&lam0, m, nh, &mut lam0_par);
        let mut lam_par_t = Vec::new();
        transpose_parity(&lam_par, nn, nh, &mut lam_par_t);
        let s: Vec<f64> = (0..nn).map(|i| (c[i] / mu[i]).sqrt()).collect();
        let v: Vec<f64> = (0..nn).map(|i| (c[i] * mu[i]).sqrt()).collect();
        let geo = ModeGeometry {
            m,
            nn,
            nstr,
            mu: &mu,
            c: &c,
            s: &s,
            v: &v,
            lam: &lam,
            lam0: &lam0,
            nh,
            lam_par: &lam_par,
            lam0_par: &lam0_par,
            lam_par_t: &lam_par_t,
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
