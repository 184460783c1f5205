//! Eigen-decomposition of a small dense real symmetric matrix: Householder reduction to tridiagonal
//! form (Golub & Van Loan, Algorithm 8.3.1, on the full matrix so that every inner loop runs along
//! a row, from a column that is a multiple of 4 so that the loops run over whole 4-element groups) and the implicit-shift QL
//! iteration with the rotations applied to the accumulated `Q` (EISPACK `tql2`, as in JAMA), on
//! flat row-major buffers that the caller keeps between calls, so the solver's hot path does not
//! allocate. [`SymEigen::decompose_pair`] decomposes two matrices at once (the solver's two layers
//! of a mode), interleaving the two reductions and the two QL iterations step by step with the
//! same operations, so the results are those of two single calls bit for bit.
//!
//! # Why this form (measured)
//!
//! The cost is latency, not arithmetic. For the `nstr/2 = 16` matrices of 32 streams one
//! decomposition took ≈ 7.6 µs (`examples/symeig_loop`, minimum wall time), of which the QL sweeps
//! were ≈ 60 %: they never split on the solver's graded matrices (every sweep runs from the last
//! row up to `l`, ≈ 260 rotations for `n = 16`), and each rotation waits for a square root and a
//! division of the one before. The rotations of the vectors run beside that chain and cost little
//! time. Hence:
//!
//! * **Pairs**: two independent chains overlap. Minimum wall time per decomposition, alone → in
//!   pairs: `n = 4` 472 → 299 ns, `n = 8` 1.69 → 1.17 µs, `n = 16` 6.5 → 4.8 µs (the
//!   reductions are throughput-bound and gain nothing; the QL sweeps ≈ 40 %).
//! * **Eigenvalues first, vectors by inverse iteration** (root-free Pal–Walker–Kahan QL or `tql1`,
//!   LAPACK `dstein` on the tridiagonal with pivoted LU, back-transformation by the stored
//!   reflectors) was implemented and measured *slower*: at `n = 16` 96k instructions and 15.3 µs
//!   per decomposition against 79k and 7.9 µs (32-stream solve 63 against 49 µs). The eigenvalue-only
//!   QL has the same serial chain as `tql2`, so nothing is saved there, and inverse iteration adds a
//!   divided LU per vector plus Gram–Schmidt: the graded matrices (`k²` from ≈ 1 to
//!   `1/μ_min² ≈ 4·10⁴`) put 13 of 16 eigenvalues within `10⁻³ ‖T‖` of each other, so the vectors
//!   must be reorthogonalised in one large cluster (their gaps, ≈ `10⁻⁶ ‖T‖`, leave inverse
//!   iteration alone at `10⁻¹⁰` orthogonality).
//! * Throughput: the reduction and the accumulation of `Q` start each row at the multiple of 4 at
//!   or below the first non-zero column (7.1 → 6.5 µs alone, 5.6 → 4.8 µs in pairs at `n = 16`);
//!   `vᵀv` of the reflector from its norm and the next QL `p` with the division last (one square
//!   root and one division on the chain) gave ≈ 3 %.

use crate::dense::{ACC_MAX, Dim, accumulate_into, avx2_dispatch, axpy, dot, with_streams};

/// Reusable work space and result of [`SymEigen::decompose`].
#[derive(Debug, Clone, Default)]
pub struct SymEigen {
    n: usize,
    /// Eigenvalues (unsorted).
    pub values: Vec<f64>,
    /// Eigenvectors as rows: component `k` of eigenvector `j` at `vectors[j * n + k]` (orthonormal).
    pub vectors: Vec<f64>,
    v: Vec<f64>,
    e: Vec<f64>,
    beta: Vec<f64>,
    p: Vec<f64>,
    /// Zero-padded Householder vector and `w` of the current step.
    vf: Vec<f64>,
    wf: Vec<f64>,
}

/// The QL iteration did not converge (cannot happen for finite symmetric input).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NoConvergence;

/// QL iterations allowed per eigenvalue (two or three are typical).
const MAX_ITER: usize = 60;

impl SymEigen {
    avx2_dispatch! {
        /// Decomposes the symmetric `n × n` matrix `a` (row-major; only symmetry is assumed, both
        /// triangles are read).
        pub fn decompose / decompose_avx2 => decompose_impl(
            &mut self,
            a: &[f64],
            n: usize,
        ) -> Result<(), NoConvergence>
    }

    /// `[[a, b], [b, c]]` by one Jacobi rotation (Golub & Van Loan, Algorithm 8.5.1), accurate to
    /// round-off.
    fn decompose_2x2(&mut self, a: f64, b: f64, c: f64) {
        self.n = 2;
        let (cs, sn, t) = if b == 0.0 {
            (1.0, 0.0, 0.0)
        } else {
            let tau = (c - a) / (2.0 * b);
            let t = tau.signum() / (tau.abs() + (1.0 + tau * tau).sqrt());
            let cs = 1.0 / (1.0 + t * t).sqrt();
            (cs, t * cs, t)
        };
        self.values.clear();
        self.values.extend([a - t * b, c + t * b]);
        self.vectors.clear();
        self.vectors.extend([cs, -sn, sn, cs]);
    }

    /// The decomposition of a diagonal matrix (`a` row-major, only its diagonal is read): eigenvalues
    /// the diagonal, eigenvectors the unit vectors.
    pub fn set_diagonal(&mut self, a: &[f64], n: usize) {
        self.n = n;
        self.values.clear();
        self.values.extend((0..n).map(|i| a[i * n + i]));
        self.vectors.clear();
        self.vectors.resize(n * n, 0.0);
        for i in 0..n {
            self.vectors[i * n + i] = 1.0;
        }
    }

    #[inline(always)]
    fn decompose_impl(&mut self, a: &[f64], n: usize) -> Result<(), NoConvergence> {
        with_streams!(n, |nd| self.decompose_sized(a, nd))
    }

    avx2_dispatch! {
        /// Decomposes the symmetric `n × n` matrices `a` (into `self`) and `b` (into `other`) with
        /// the two reductions and QL iterations interleaved step by step, so that the latency-bound
        /// chains of one (square roots and divisions of the rotations) overlap the other's; the
        /// results are those of two [`decompose`](Self::decompose) calls, bit for bit.
        pub fn decompose_pair / decompose_pair_avx2 => decompose_pair_impl(
            &mut self,
            other: &mut SymEigen,
            a: &[f64],
            b: &[f64],
            n: usize,
        ) -> Result<(), NoConvergence>
    }

    #[inline(always)]
    fn decompose_pair_impl(
        &mut self,
        other: &mut SymEigen,
        a: &[f64],
        b: &[f64],
        n: usize,
    ) -> Result<(), NoConvergence> {
        with_streams!(n, |nd| self.decompose_pair_sized(other, a, b, nd))
    }

    #[inline(always)]
    fn decompose_sized<D: Dim>(&mut self, a: &[f64], nd: D) -> Result<(), NoConvergence> {
        if !self.start(a, nd) {
            return Ok(());
        }
        let n = nd.get();
        for k in 0..n - 2 {
            self.householder_step(k, nd);
        }
        self.tridiagonal_done(nd);
        for k in (0..n - 2).rev() {
            self.accumulate_step(k, nd);
        }
        self.transpose_q(nd);
        let mut ql = Ql::new(self, nd);
        while !ql.step(self, nd)? {}
        self.finish(nd);
        Ok(())
    }

    #[inline(always)]
    fn decompose_pair_sized<D: Dim>(
        &mut self,
        other: &mut SymEigen,
        a: &[f64],
        b: &[f64],
        nd: D,
    ) -> Result<(), NoConvergence> {
        let n = nd.get();
        if n <= 2 {
            self.decompose_sized(a, nd)?;
            return other.decompose_sized(b, nd);
        }
        self.start(a, nd);
        other.start(b, nd);
        for k in 0..n - 2 {
            self.householder_step(k, nd);
            other.householder_step(k, nd);
        }
        self.tridiagonal_done(nd);
        other.tridiagonal_done(nd);
        for k in (0..n - 2).rev() {
            self.accumulate_step(k, nd);
            other.accumulate_step(k, nd);
        }
        self.transpose_q(nd);
        other.transpose_q(nd);
        let (mut qa, mut qb) = (Ql::new(self, nd), Ql::new(other, nd));
        let (mut done_a, mut done_b) = (false, false);
        while !(done_a && done_b) {
            if !done_a {
                done_a = qa.step(self, nd)?;
            }
            if !done_b {
                done_b = qb.step(other, nd)?;
            }
        }
        self.finish(nd);
        other.finish(nd);
        Ok(())
    }

    /// Sets up the work space for `a`; false if the decomposition is already complete (`n ≤ 2`).
    #[inline(always)]
    fn start<D: Dim>(&mut self, a: &[f64], nd: D) -> bool {
        let n = nd.get();
        if n == 2 {
            self.decompose_2x2(a[0], a[1], a[3]);
            return false;
        }
        self.n = n;
        // reversed order (P A P): the reduction then starts from the last row, as EISPACK's tred2,
        // which keeps the small eigenvalues of the solver's graded matrices accurate
        self.v.clear();
        self.v.extend(a[..n * n].iter().rev());
        // every entry of the work vectors below is written before it is read: only the lengths
        // are set (no zeroing once they have the size)
        self.values.resize(n, 0.0);
        self.e.resize(n, 0.0);
        if n <= 1 {
            self.vectors.clear();
            self.vectors.resize(n, 1.0);
            self.values.copy_from_slice(&a[..n]);
            return false;
        }
        for w in [&mut self.beta, &mut self.p, &mut self.vf, &mut self.wf] {
            w.resize(n, 0.0);
        }
        true
    }

    /// Step `k` of the Householder reduction `A = Q T Qᵀ` on the full symmetric matrix in `v`:
    /// the reflector `H_k = I - β v vᵀ` that zeroes `A[k][k+2..]` (stored in the row `k` of `v`),
    /// applied from both sides to the trailing rows, every loop along a row.
    #[inline(always)]
    fn householder_step<D: Dim>(&mut self, k: usize, nd: D) {
        let n = nd.get();
        let (a, e, beta) = (&mut self.v, &mut self.e, &mut self.beta);
        // x = A[k+1.., k] = A[k][k+1..] (symmetry); v overwrites it
        let (head, a22) = a.split_at_mut((k + 1) * n);
        let x = &mut head[k * n + k + 1..(k + 1) * n];
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 {
            e[k + 1] = 0.0;
            beta[k] = 0.0;
            return;
        }
        let alpha = if x[0] > 0.0 { -norm } else { norm };
        e[k + 1] = alpha;
        x[0] -= alpha;
        // vᵀv = ‖x‖² - 2 α x_0 + α² = 2 (‖x‖² + ‖x‖ |x_0|) (α = -sign(x_0) ‖x‖), without a second sum
        let b = 1.0 / (norm * (norm + (x[0] + alpha).abs()));
        beta[k] = b;
        // v and w zero-padded to the columns `c0..` with `c0` the multiple of 4 at or below `k + 1`, so
        // that the loops below run over whole 4-element groups: the padded columns change by exactly
        // zero. They are held in local arrays (up to `ACC_MAX` columns), which the compiler knows the
        // rows of `A22` do not alias (see `dense::accumulate`), so the rank-2 update stays in vector
        // registers.
        let c0 = (k + 1) & !3;
        let (o, m) = (k + 1 - c0, n - c0);
        let (mut vl, mut wl) = ([0.0f64; ACC_MAX], [0.0f64; ACC_MAX]);
        let (vf, wf) = if m <= ACC_MAX {
            (&mut vl[..m], &mut wl[..m])
        } else {
            (&mut self.vf[c0..n], &mut self.wf[c0..n])
        };
        vf[..o].fill(0.0);
        vf[o..].copy_from_slice(x);
        wf[..o].fill(0.0);
        let vf = &*vf;
        // p = β A22 v, w = p - (β pᵀv / 2) v, A22 -= v wᵀ + w vᵀ
        for (i, row) in a22.chunks_exact(n).enumerate() {
            wf[o + i] = b * dot(&row[c0..n], vf);
        }
        let kk = 0.5 * b * dot(wf, vf);
        for (wi, vi) in wf[o..].iter_mut().zip(&vf[o..]) {
            *wi -= kk * vi;
        }
        let wf = &*wf;
        for (i, row) in a22.chunks_exact_mut(n).enumerate() {
            let (vi, wi) = (vf[o + i], wf[o + i]);
            for ((r, vj), wj) in row[c0..n].iter_mut().zip(vf).zip(wf) {
                *r -= vi * wj + wi * vj;
            }
        }
    }

    /// After the reduction: `values` the diagonal of `T`, `e[i] = T[i][i-1]`, `vectors = I`.
    #[inline(always)]
    fn tridiagonal_done<D: Dim>(&mut self, nd: D) {
        let n = nd.get();
        let a = &self.v;
        for i in 0..n {
            self.values[i] = a[i * n + i];
        }
        self.e[n - 1] = a[(n - 1) * n + n - 2];
        self.e[0] = 0.0;
        let q = &mut self.vectors;
        q.clear();
        q.resize(n * n, 0.0);
        for i in 0..n {
            q[i * n + i] = 1.0;
        }
    }

    /// `Q ← H_k Q` (`Q = H_0 H_1 ⋯ H_{n-3}` accumulated backward in `vectors`): `s = vᵀ Q_sub`,
    /// `Q_sub -= β v sᵀ` on rows `k+1..` from the column `c0 ≤ k + 1`, a multiple of 4 (the columns
    /// `..=k` of these rows are still those of the identity, zero, and change by exactly zero).
    #[inline(always)]
    fn accumulate_step<D: Dim>(&mut self, k: usize, nd: D) {
        let n = nd.get();
        let b = self.beta[k];
        if b == 0.0 {
            return;
        }
        let v = &self.v[k * n + k + 1..(k + 1) * n];
        let c0 = (k + 1) & !3;
        let s = &mut self.p[c0..n];
        let qs = &mut self.vectors[(k + 1) * n..];
        // `s` formed in a local array (`accumulate_into`: the same sums, vectorised)
        accumulate_into(
            s,
            v.iter()
                .zip(qs.chunks_exact(n))
                .map(|(&vi, row)| (vi, &row[c0..n])),
        );
        let s = &*s;
        for (vi, row) in v.iter().zip(qs.chunks_exact_mut(n)) {
            axpy(&mut row[c0..n], -b * vi, s);
        }
    }

    /// Rows of `vectors` become the columns of `Q`.
    #[inline(always)]
    fn transpose_q<D: Dim>(&mut self, nd: D) {
        let n = nd.get();
        let q = &mut self.vectors;
        for i in 0..n {
            for j in i + 1..n {
                q.swap(i * n + j, j * n + i);
            }
        }
    }

    /// Undoes the reversal of [`start`](Self::start).
    #[inline(always)]
    fn finish<D: Dim>(&mut self, nd: D) {
        for row in self.vectors.chunks_exact_mut(nd.get()) {
            row.reverse();
        }
    }
}

/// What the implicit QL iteration does next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum QlPhase {
    /// Find the block `l..=m` of the next eigenvalue `l`.
    Search,
    /// Shift and start a QL sweep over `l..=m`.
    Sweep,
    /// Rotation `i` of the sweep.
    Rotate,
}

/// State of the implicit-shift QL iteration (EISPACK `tql2`, as in JAMA) on the tridiagonal matrix
/// in `values` and `e`, with the rotations applied to the rows of `vectors`; [`Ql::step`] does one
/// rotation (or one shift), so that two iterations can be interleaved.
#[derive(Debug, Clone, Copy)]
struct Ql {
    phase: QlPhase,
    l: usize,
    m: usize,
    i: usize,
    iter: usize,
    f: f64,
    tst1: f64,
    c: f64,
    c2: f64,
    c3: f64,
    s: f64,
    s2: f64,
    p: f64,
    el1: f64,
    dl1: f64,
}

impl Ql {
    #[inline(always)]
    fn new<D: Dim>(eig: &mut SymEigen, nd: D) -> Ql {
        let n = nd.get();
        let e = &mut eig.e;
        for i in 1..n {
            e[i - 1] = e[i];
        }
        e[n - 1] = 0.0;
        Ql {
            phase: QlPhase::Search,
            l: 0,
            m: 0,
            i: 0,
            iter: 0,
            f: 0.0,
            tst1: 0.0,
            c: 1.0,
            c2: 1.0,
            c3: 1.0,
            s: 0.0,
            s2: 0.0,
            p: 0.0,
            el1: 0.0,
            dl1: 0.0,
        }
    }

    /// One step; true when all eigenvalues have converged.
    #[inline(always)]
    fn step<D: Dim>(&mut self, eig: &mut SymEigen, nd: D) -> Result<bool, NoConvergence> {
        let n = nd.get();
        let (w, d, e) = (&mut eig.vectors, &mut eig.values, &mut eig.e);
        let eps = f64::EPSILON;
        let l = self.l;
        match self.phase {
            QlPhase::Search => {
                self.tst1 = self.tst1.max(d[l].abs() + e[l].abs());
                let mut m = l;
                while m < n - 1 && e[m].abs() > eps * self.tst1 {
                    m += 1;
                }
                if m > l {
                    self.m = m;
                    self.iter = 0;
                    self.phase = QlPhase::Sweep;
                    return Ok(false);
                }
                d[l] += self.f;
                e[l] = 0.0;
                self.l += 1;
                Ok(self.l == n)
            }
            QlPhase::Sweep => {
                self.iter += 1;
                if self.iter > MAX_ITER {
                    return Err(NoConvergence);
                }
                let m = self.m;
                let g = d[l];
                let p = (d[l + 1] - g) / (2.0 * e[l]);
                let mut r = (p * p + 1.0).sqrt();
                if p < 0.0 {
                    r = -r;
                }
                d[l] = e[l] / (p + r);
                d[l + 1] = e[l] * (p + r);
                self.dl1 = d[l + 1];
                let h = g - d[l];
                for di in &mut d[l + 2..n] {
                    *di -= h;
                }
                self.f += h;
                self.p = d[m];
                self.c = 1.0;
                self.c2 = 1.0;
                self.c3 = 1.0;
                self.el1 = e[l + 1];
                self.s = 0.0;
                self.s2 = 0.0;
                self.i = m;
                self.phase = QlPhase::Rotate;
                Ok(false)
            }
            QlPhase::Rotate => {
                self.i -= 1;
                let i = self.i;
                let (c, s, p) = (self.c, self.s, self.p);
                self.c3 = self.c2;
                self.c2 = c;
                self.s2 = s;
                let g = c * e[i];
                let h = c * p;
                let r = (p * p + e[i] * e[i]).sqrt();
                e[i + 1] = s * r;
                let s = e[i] / r;
                let c = p / r;
                // c d_i - s g with the division last: the chain from p to the next p holds one
                // square root and one division
                self.p = (p * d[i] - e[i] * g) / r;
                d[i + 1] = h + s * (c * g + s * d[i]);
                (self.c, self.s) = (c, s);
                let (lo, hi) = w.split_at_mut((i + 1) * n);
                let wi = &mut lo[i * n..];
                let wi1 = &mut hi[..n];
                for (a, b) in wi.iter_mut().zip(wi1.iter_mut()) {
                    let hb = *b;
                    *b = s * *a + c * hb;
                    *a = c * *a - s * hb;
                }
                if i > l {
                    return Ok(false);
                }
                // end of the sweep
                let p = -s * self.s2 * self.c3 * self.el1 * e[l] / self.dl1;
                e[l] = s * p;
                d[l] = c * p;
                if e[l].abs() <= eps * self.tst1 {
                    d[l] += self.f;
                    e[l] = 0.0;
                    self.l += 1;
                    self.phase = QlPhase::Search;
                    return Ok(self.l == n);
                }
                self.phase = QlPhase::Sweep;
                Ok(false)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(a: &[f64], n: usize) {
        let mut s = SymEigen::default();
        s.decompose(a, n).unwrap();
        let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
        for j in 0..n {
            let x = &s.vectors[j * n..(j + 1) * n];
            // A x = λ x
            for i in 0..n {
                let ax: f64 = (0..n).map(|k| a[i * n + k] * x[k]).sum();
                assert!(
                    (ax - s.values[j] * x[i]).abs() < 1e-12 * scale * n as f64,
                    "n={n} residual"
                );
            }
            // orthonormal
            for jj in 0..n {
                let y = &s.vectors[jj * n..(jj + 1) * n];
                let dot: f64 = x.iter().zip(y).map(|(p, q)| p * q).sum();
                let want = if j == jj { 1.0 } else { 0.0 };
                assert!(
                    (dot - want).abs() < 1e-12 * n as f64,
                    "n={n} orthonormality"
                );
            }
        }
        // eigenvalues equal nalgebra's
        let m = nalgebra::DMatrix::from_row_slice(n, n, a);
        let mut ours = s.values.clone();
        let mut theirs: Vec<f64> = nalgebra::SymmetricEigen::new(m)
            .eigenvalues
            .iter()
            .copied()
            .collect();
        ours.sort_by(f64::total_cmp);
        theirs.sort_by(f64::total_cmp);
        for (x, y) in ours.iter().zip(&theirs) {
            assert!(
                (x - y).abs() < 1e-12 * scale * n as f64,
                "n={n} eigenvalue {x} vs {y}"
            );
        }
    }

    #[test]
    fn random_symmetric_matrices() {
        let mut st = 987654321u64;
        let mut rnd = || {
            st = st
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((st >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for n in [1usize, 2, 3, 5, 8, 16, 32, 64] {
            let mut a = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..=i {
                    let v = rnd();
                    a[i * n + j] = v;
                    a[j * n + i] = v;
                }
            }
            check(&a, n);
        }
    }

    /// `Q diag(lambda) Qᵀ` with `Q` a product of two Householder reflectors of pseudo-random vectors.
    fn with_spectrum(lambda: &[f64], seed: u64) -> Vec<f64> {
        let n = lambda.len();
        let mut st = seed;
        let mut rnd = || {
            st = st
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((st >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut q = vec![0.0; n * n];
        for i in 0..n {
            q[i * n + i] = 1.0;
        }
        for _ in 0..2 {
            let v: Vec<f64> = (0..n).map(|_| rnd()).collect();
            let vv: f64 = v.iter().map(|x| x * x).sum();
            for row in q.chunks_exact_mut(n) {
                let t = 2.0 * row.iter().zip(&v).map(|(a, b)| a * b).sum::<f64>() / vv;
                row.iter_mut().zip(&v).for_each(|(a, b)| *a -= t * b);
            }
        }
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = (0..n)
                    .map(|k| q[i * n + k] * lambda[k] * q[j * n + k])
                    .sum();
            }
        }
        for i in 0..n {
            for j in 0..i {
                a[i * n + j] = a[j * n + i];
            }
        }
        a
    }

    #[test]
    fn clustered_degenerate_graded_and_singular_spectra() {
        for n in [3usize, 4, 8, 16, 32] {
            // a degenerate triple and a tight cluster
            let mut l: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
            l[1] = l[0];
            l[2] = l[0] * (1.0 + 1e-13);
            check(&with_spectrum(&l, 11 + n as u64), n);
            // graded like 1/μ² of the double-Gauss nodes (ω → 0), with a zero eigenvalue (ω = 1)
            let mut g: Vec<f64> = (0..n)
                .map(|i| {
                    let mu = (i as f64 + 0.5) / n as f64;
                    1.0 / (mu * mu)
                })
                .collect();
            check(&with_spectrum(&g, 5), n);
            g[n - 1] = 0.0;
            check(&with_spectrum(&g, 7), n);
            // diagonal input of graded size (no rotation needed)
            let mut d = vec![0.0; n * n];
            for i in 0..n {
                d[i * n + i] = g[i];
            }
            check(&d, n);
        }
    }

    #[test]
    fn pairs_equal_single_decompositions() {
        for n in [1usize, 2, 3, 4, 8, 16, 32] {
            let a: Vec<f64> = with_spectrum(&(0..n).map(|i| (i * i) as f64).collect::<Vec<_>>(), 3);
            let b: Vec<f64> = with_spectrum(
                &(0..n).map(|i| 1.0 / (1.0 + i as f64)).collect::<Vec<_>>(),
                9,
            );
            let (mut p, mut q, mut s) = (
                SymEigen::default(),
                SymEigen::default(),
                SymEigen::default(),
            );
            p.decompose_pair(&mut q, &a, &b, n).unwrap();
            for (pair, m) in [(&p, &a), (&q, &b)] {
                s.decompose(m, n).unwrap();
                assert_eq!(pair.values, s.values, "n={n}");
                assert_eq!(pair.vectors, s.vectors, "n={n}");
            }
        }
    }

    #[test]
    fn diagonal_degenerate_and_zero() {
        // already diagonal with a repeated eigenvalue, and the zero matrix
        let a = [2.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, -1.0];
        check(&a, 3);
        check(&[0.0; 16], 4);
        // graded entries (as 1/μ for μ near 0)
        let n = 6;
        let mut g = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                g[i * n + j] = if i == j { 10f64.powi(i as i32) } else { 1e-3 };
            }
        }
        check(&g, n);
    }
}
