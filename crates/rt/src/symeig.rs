//! Eigen-decomposition of a small dense real symmetric matrix: Householder reduction to tridiagonal
//! form (Golub & Van Loan, Algorithm 8.3.1, on the full matrix so that every inner loop runs along a
//! row) and the implicit-shift QL iteration (EISPACK `tql2`, as in JAMA), on flat row-major buffers
//! that the caller keeps between calls, so the solver's hot path does not allocate.
//!
//! For the `nstr/2 ≤ 32` matrices of the discrete-ordinate eigenproblem this costs about
//! `(8/3 + 6) n³` flops, a third of the instructions of the general-purpose `nalgebra::SymmetricEigen`
//! (which allocates and works through generic storage).

use crate::dense::{Dim, avx2_dispatch, with_streams};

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

    #[inline(always)]
    fn decompose_sized<D: Dim>(&mut self, a: &[f64], nd: D) -> Result<(), NoConvergence> {
        let n = nd.get();
        if n == 2 {
            self.decompose_2x2(a[0], a[1], a[3]);
            return Ok(());
        }
        self.n = n;
        // reversed order (P A P): the reduction then starts from the last row, as EISPACK's tred2,
        // which keeps the small eigenvalues of the solver's graded matrices accurate
        self.v.clear();
        self.v.extend(a[..n * n].iter().rev());
        self.values.clear();
        self.values.resize(n, 0.0);
        self.e.clear();
        self.e.resize(n, 0.0);
        if n == 0 {
            self.vectors.clear();
            return Ok(());
        }
        self.tridiagonalise(nd);
        self.tql2(nd)?;
        for row in self.vectors.chunks_exact_mut(n) {
            row.reverse();
        }
        Ok(())
    }

    #[inline(always)]
    /// Householder reduction `A = Q T Qᵀ` on the full symmetric matrix in `v` (every inner loop runs
    /// along a row): `values` the diagonal of `T`, `e[i] = T[i][i-1]`, `vectors = Qᵀ`.
    fn tridiagonalise<D: Dim>(&mut self, nd: D) {
        let n = nd.get();
        let (a, d, e) = (&mut self.v, &mut self.values, &mut self.e);
        self.beta.clear();
        self.beta.resize(n, 0.0);
        self.p.clear();
        self.p.resize(n, 0.0);
        let (beta, p) = (&mut self.beta, &mut self.p);
        for k in 0..n.saturating_sub(2) {
            let m = n - k - 1;
            // x = A[k+1.., k] = A[k][k+1..] (symmetry); v overwrites it
            let (head, a22) = a.split_at_mut((k + 1) * n);
            let x = &mut head[k * n + k + 1..(k + 1) * n];
            let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
            if norm == 0.0 {
                e[k + 1] = 0.0;
                beta[k] = 0.0;
                continue;
            }
            let alpha = if x[0] > 0.0 { -norm } else { norm };
            e[k + 1] = alpha;
            x[0] -= alpha;
            let vv: f64 = x.iter().map(|v| v * v).sum();
            let b = 2.0 / vv;
            beta[k] = b;
            let v = &*x;
            // p = β A22 v, w = p - (β pᵀv / 2) v, A22 -= v wᵀ + w vᵀ
            let pm = &mut p[..m];
            for i in 0..m {
                let row = &a22[i * n + k + 1..i * n + n];
                pm[i] = b * row.iter().zip(v).map(|(r, x)| r * x).sum::<f64>();
            }
            let kk = 0.5 * b * pm.iter().zip(v).map(|(p, x)| p * x).sum::<f64>();
            for (pi, vi) in pm.iter_mut().zip(v) {
                *pi -= kk * vi;
            }
            for i in 0..m {
                let (vi, wi) = (v[i], pm[i]);
                let row = &mut a22[i * n + k + 1..i * n + n];
                for ((r, vj), wj) in row.iter_mut().zip(v).zip(pm.iter()) {
                    *r -= vi * wj + wi * vj;
                }
            }
        }
        for i in 0..n {
            d[i] = a[i * n + i];
        }
        if n >= 2 {
            e[n - 1] = a[(n - 1) * n + n - 2];
        }
        e[0] = 0.0;
        // Q = H_0 H_1 ... H_{n-3}, accumulated backward into `vectors` (then transposed)
        let q = &mut self.vectors;
        q.clear();
        q.resize(n * n, 0.0);
        for i in 0..n {
            q[i * n + i] = 1.0;
        }
        for k in (0..n.saturating_sub(2)).rev() {
            let b = beta[k];
            if b == 0.0 {
                continue;
            }
            let m = n - k - 1;
            let v = &a[k * n + k + 1..(k + 1) * n];
            // s = vᵀ Q_sub (rows and columns k+1..), then Q_sub -= β v sᵀ
            let s = &mut p[..m];
            s.fill(0.0);
            for i in 0..m {
                let row = &q[(k + 1 + i) * n + k + 1..(k + 2 + i) * n];
                for (sj, r) in s.iter_mut().zip(row) {
                    *sj += v[i] * r;
                }
            }
            for i in 0..m {
                let f = b * v[i];
                let row = &mut q[(k + 1 + i) * n + k + 1..(k + 2 + i) * n];
                for (r, sj) in row.iter_mut().zip(s.iter()) {
                    *r -= f * sj;
                }
            }
        }
        // transpose in place: rows of `vectors` are the columns of Q
        for i in 0..n {
            for j in i + 1..n {
                q.swap(i * n + j, j * n + i);
            }
        }
    }

    #[inline(always)]
    /// Implicit QL on the tridiagonal matrix; rotations applied to the rows of `vectors`.
    fn tql2<D: Dim>(&mut self, nd: D) -> Result<(), NoConvergence> {
        let n = nd.get();
        let (w, d, e) = (&mut self.vectors, &mut self.values, &mut self.e);
        for i in 1..n {
            e[i - 1] = e[i];
        }
        e[n - 1] = 0.0;
        let mut f = 0.0;
        let mut tst1: f64 = 0.0;
        let eps = f64::EPSILON;
        for l in 0..n {
            tst1 = tst1.max(d[l].abs() + e[l].abs());
            let mut m = l;
            while m < n - 1 && e[m].abs() > eps * tst1 {
                m += 1;
            }
            if m > l {
                let mut iter = 0;
                loop {
                    iter += 1;
                    if iter > MAX_ITER {
                        return Err(NoConvergence);
                    }
                    let mut g = d[l];
                    let mut p = (d[l + 1] - g) / (2.0 * e[l]);
                    let mut r = (p * p + 1.0).sqrt();
                    if p < 0.0 {
                        r = -r;
                    }
                    d[l] = e[l] / (p + r);
                    d[l + 1] = e[l] * (p + r);
                    let dl1 = d[l + 1];
                    let mut h = g - d[l];
                    for di in &mut d[l + 2..n] {
                        *di -= h;
                    }
                    f += h;
                    p = d[m];
                    let mut c = 1.0;
                    let mut c2 = c;
                    let mut c3 = c;
                    let el1 = e[l + 1];
                    let mut s = 0.0;
                    let mut s2 = 0.0;
                    for i in (l..m).rev() {
                        c3 = c2;
                        c2 = c;
                        s2 = s;
                        g = c * e[i];
                        h = c * p;
                        r = (p * p + e[i] * e[i]).sqrt();
                        e[i + 1] = s * r;
                        s = e[i] / r;
                        c = p / r;
                        p = c * d[i] - s * g;
                        d[i + 1] = h + s * (c * g + s * d[i]);
                        let (lo, hi) = w.split_at_mut((i + 1) * n);
                        let wi = &mut lo[i * n..];
                        let wi1 = &mut hi[..n];
                        for (a, b) in wi.iter_mut().zip(wi1.iter_mut()) {
                            let hb = *b;
                            *b = s * *a + c * hb;
                            *a = c * *a - s * hb;
                        }
                    }
                    p = -s * s2 * c3 * el1 * e[l] / dl1;
                    e[l] = s * p;
                    d[l] = c * p;
                    if e[l].abs() <= eps * tst1 {
                        break;
                    }
                }
            }
            d[l] += f;
            e[l] = 0.0;
        }
        Ok(())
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
