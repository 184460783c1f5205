//! Banded LU factorisation with partial pivoting (the LINPACK `gbfa`/`gbsl` scheme used by DISORT
//! for its boundary-condition system), so a problem with `L` layers costs `O(L nstr³)` rather than
//! `O(L³ nstr³)`. The solver itself now eliminates the boundary-condition system block by block
//! ([`bvp`](crate::bvp)) and uses only the dense path here ([`BandMatrix::reset_dense`],
//! [`BandMatrix::solve_many`]) for its `nn` and `2nn` blocks; the band path stays as the general
//! reference it was tested against.
//!
//! Storage is by column: element `(i, j)` of the matrix lives at `abd[j * lda + (ml + mu + i - j)]`,
//! `lda = 2 ml + mu + 1`; the top `ml` rows of each column hold the fill-in from row interchanges.

use crate::dense::{Dim, accumulate};

/// A square banded matrix with `ml` sub- and `mu` super-diagonals, reusable between solves.
#[derive(Debug, Clone, Default)]
pub struct BandMatrix {
    n: usize,
    ml: usize,
    mu: usize,
    lda: usize,
    abd: Vec<f64>,
    ipvt: Vec<usize>,
    /// Stored dense (row-major `n × n`) when that is smaller than the band storage (few layers).
    dense: bool,
}

/// Largest dense factorisation whose row updates run over whole rows (see
/// [`BandMatrix::factor_dense_sized`]); `2nn` blocks up to 64 streams.
const PROW_MAX: usize = 64;

/// The factorisation met an exactly zero pivot (the system is singular).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Singular(pub usize);

impl BandMatrix {
    /// Resizes to `n × n` with bandwidths `ml`, `mu`, and zeroes every entry (no reallocation when it fits).
    pub fn reset(&mut self, n: usize, ml: usize, mu: usize) {
        self.n = n;
        self.ml = ml;
        self.mu = mu;
        self.lda = 2 * ml + mu + 1;
        self.dense = n <= self.lda;
        self.abd.clear();
        self.abd
            .resize(if self.dense { n * n } else { self.lda * n }, 0.0);
        self.ipvt.clear();
        self.ipvt.resize(n, 0);
    }

    /// Resizes to a dense `n × n` matrix (LU with partial pivoting over the whole column) and returns
    /// its row-major storage, zeroed only when it grows (the caller writes every entry).
    pub fn reset_dense(&mut self, n: usize) -> &mut [f64] {
        self.n = n;
        self.ml = n.saturating_sub(1);
        self.mu = n.saturating_sub(1);
        self.lda = 2 * self.ml + self.mu + 1;
        self.dense = true;
        // never shrink: alternating sizes (the `nn` and `2nn` blocks of the sweep) would otherwise
        // zero the difference on every growth
        if self.abd.len() < n * n {
            self.abd.resize(n * n, 0.0);
        }
        if self.ipvt.len() < n {
            self.ipvt.resize(n, 0);
        }
        &mut self.abd[..n * n]
    }

    /// Sets element `(i, j)`, which must lie within the band.
    #[inline]
    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        debug_assert!(
            i + self.mu >= j && j + self.ml >= i,
            "({i},{j}) outside band"
        );
        if self.dense {
            self.abd[i * self.n + j] = v;
        } else {
            self.abd[j * self.lda + self.ml + self.mu + i - j] = v;
        }
    }

    /// LU factorisation in place.
    #[inline(always)]
    pub fn factor(&mut self) -> Result<(), Singular> {
        if self.dense {
            return self.factor_dense();
        }
        let (n, ml, mu, lda) = (self.n, self.ml, self.mu, self.lda);
        let m = ml + mu; // row of the diagonal within a column (0-based)
        let a = &mut self.abd;
        let mut ju = 0usize; // last column touched by the current elimination
        let mut info = None;
        for k in 0..n {
            let lm = ml.min(n - 1 - k);
            // pivot search in column k, rows k..=k+lm
            let col = k * lda;
            let mut l = m;
            let mut big = a[col + m].abs();
            for i in 1..=lm {
                let v = a[col + m + i].abs();
                if v > big {
                    big = v;
                    l = m + i;
                }
            }
            self.ipvt[k] = l + k - m;
            if big == 0.0 {
                info.get_or_insert(k);
                continue;
            }
            if l != m {
                a.swap(col + l, col + m);
            }
            let t = -1.0 / a[col + m];
            for v in &mut a[col + m + 1..col + m + 1 + lm] {
                *v *= t;
            }
            ju = ju.max(mu + self.ipvt[k]).min(n - 1);
            let mut ll = l;
            let mut mm = m;
            for j in k + 1..=ju {
                ll -= 1;
                mm -= 1;
                let cj = j * lda;
                let t = a[cj + ll];
                if ll != mm {
                    a[cj + ll] = a[cj + mm];
                    a[cj + mm] = t;
                }
                if t != 0.0 {
                    let (left, right) = a.split_at_mut(cj);
                    let src = &left[col + m + 1..col + m + 1 + lm];
                    let dst = &mut right[mm + 1..mm + 1 + lm];
                    for (d, s) in dst.iter_mut().zip(src) {
                        *d += t * s;
                    }
                }
            }
        }
        match info {
            Some(k) => Err(Singular(k)),
            None => Ok(()),
        }
    }

    /// Solves `A x = b` in place after [`factor`](Self::factor).
    #[inline(always)]
    pub fn solve(&self, b: &mut [f64]) {
        if self.dense {
            return self.solve_dense(b);
        }
        let (n, ml, mu, lda) = (self.n, self.ml, self.mu, self.lda);
        let m = ml + mu;
        let a = &self.abd;
        if ml > 0 {
            for k in 0..n.saturating_sub(1) {
                let lm = ml.min(n - 1 - k);
                let l = self.ipvt[k];
                let t = b[l];
                if l != k {
                    b[l] = b[k];
                    b[k] = t;
                }
                let col = k * lda;
                for (bi, ai) in b[k + 1..k + 1 + lm]
                    .iter_mut()
                    .zip(&a[col + m + 1..col + m + 1 + lm])
                {
                    *bi += t * ai;
                }
            }
        }
        for k in (0..n).rev() {
            let col = k * lda;
            b[k] /= a[col + m];
            let lm = k.min(m);
            let t = -b[k];
            for (bi, ai) in b[k - lm..k].iter_mut().zip(&a[col + m - lm..col + m]) {
                *bi += t * ai;
            }
        }
    }
}

impl BandMatrix {
    /// Dense row-major LU with partial pivoting (rows swapped in place, multipliers below the diagonal).
    #[inline(always)]
    fn factor_dense(&mut self) -> Result<(), Singular> {
        self.factor_dense_sized(self.n)
    }

    /// [`factor`](Self::factor) of a dense matrix of size `n` (`== self.n`, see [`Dim`]).
    #[inline(always)]
    pub fn factor_dense_sized<D: Dim>(&mut self, n: D) -> Result<(), Singular> {
        debug_assert!(self.dense && n.get() == self.n);
        let n = n.get();
        let a = &mut self.abd[..n * n];
        let mut info = None;
        for k in 0..n {
            let mut p = k;
            let mut big = a[k * n + k].abs();
            for i in k + 1..n {
                let v = a[i * n + k].abs();
                if v > big {
                    big = v;
                    p = i;
                }
            }
            self.ipvt[k] = p;
            if big == 0.0 {
                info.get_or_insert(k);
                continue;
            }
            if p != k {
                let (lo, hi) = a.split_at_mut(p * n);
                lo[k * n..(k + 1) * n].swap_with_slice(&mut hi[..n]);
            }
            let inv = 1.0 / a[k * n + k];
            let (top, bottom) = a.split_at_mut((k + 1) * n);
            if n <= PROW_MAX {
                // The update runs over whole rows (fixed length: unrolled into vector operations when
                // `n` is a compile-time [`Dim`]) with a copy of the pivot row that is zero up to
                // column `k`: `x - l·0 = x` leaves the multipliers there as they are (`|l| <= 1`),
                // columns `> k` get exactly `x - l·y` as in the variable-length loop, whose short
                // trip counts cost more loop overhead than the extra operations.
                let mut prow = [0.0f64; PROW_MAX];
                let prow = &mut prow[..n];
                for (j, (p, &t)) in prow.iter_mut().zip(&top[k * n..(k + 1) * n]).enumerate() {
                    *p = if j > k { t } else { 0.0 };
                }
                let prow = &*prow;
                for row in bottom.chunks_exact_mut(n) {
                    let l = row[k] * inv;
                    if l != 0.0 {
                        for (x, y) in row.iter_mut().zip(prow) {
                            *x -= l * y;
                        }
                    }
                    row[k] = l;
                }
            } else {
                let rk = &top[k * n + k + 1..(k + 1) * n];
                for row in bottom.chunks_exact_mut(n) {
                    let l = row[k] * inv;
                    row[k] = l;
                    if l != 0.0 {
                        for (x, y) in row[k + 1..].iter_mut().zip(rk) {
                            *x -= l * y;
                        }
                    }
                }
            }
        }
        match info {
            Some(k) => Err(Singular(k)),
            None => Ok(()),
        }
    }

    /// Solves `A X = B` in place for `nrhs` right-hand sides stored row-major (`b[i * nrhs + c]`) after
    /// [`reset_dense`](Self::reset_dense) and [`factor`](Self::factor); the inner loops run along the
    /// right-hand sides.
    #[inline(always)]
    pub fn solve_many(&self, b: &mut [f64], nrhs: usize) {
        self.solve_many_sized(b, self.n, nrhs)
    }

    /// [`solve_many`](Self::solve_many) with the sizes as [`Dim`] (`n == self.n`).
    #[inline(always)]
    pub fn solve_many_sized<D: Dim, W: Dim>(&self, b: &mut [f64], n: D, nrhs: W) {
        debug_assert!(self.dense && n.get() == self.n);
        let (n, nrhs) = (n.get(), nrhs.get());
        if nrhs == 0 {
            return;
        }
        let a = &self.abd;
        for k in 0..n {
            let p = self.ipvt[k];
            if p != k {
                let (lo, hi) = b.split_at_mut(p * nrhs);
                lo[k * nrhs..(k + 1) * nrhs].swap_with_slice(&mut hi[..nrhs]);
            }
        }
        for i in 1..n {
            let (done, rest) = b.split_at_mut(i * nrhs);
            let bi = &mut rest[..nrhs];
            // `x - l y` as `x + (-l) y` (the same number) in a local array, which the compiler
            // knows the other rows of `b` do not alias (see `dense::accumulate`)
            let terms = a[i * n..i * n + i].iter().zip(done.chunks_exact(nrhs));
            accumulate(bi, terms.filter(|(l, _)| **l != 0.0).map(|(&l, y)| (-l, y)));
        }
        for i in (0..n).rev() {
            let (head, tail) = b.split_at_mut((i + 1) * nrhs);
            let bi = &mut head[i * nrhs..];
            let terms = a[i * n + i + 1..(i + 1) * n]
                .iter()
                .zip(tail.chunks_exact(nrhs));
            accumulate(bi, terms.filter(|(u, _)| **u != 0.0).map(|(&u, y)| (-u, y)));
            let inv = 1.0 / a[i * n + i];
            for x in bi.iter_mut() {
                *x *= inv;
            }
        }
    }

    #[inline(always)]
    fn solve_dense(&self, b: &mut [f64]) {
        self.solve_dense_sized(b, self.n)
    }

    /// [`solve`](Self::solve) of a dense factorisation of size `n` (`== self.n`, see [`Dim`]).
    #[inline(always)]
    pub fn solve_dense_sized<D: Dim>(&self, b: &mut [f64], n: D) {
        debug_assert!(self.dense && n.get() == self.n);
        let n = n.get();
        let a = &self.abd;
        for k in 0..n {
            b.swap(k, self.ipvt[k]);
        }
        for i in 0..n {
            let s: f64 = a[i * n..i * n + i]
                .iter()
                .zip(&b[..i])
                .map(|(x, y)| x * y)
                .sum();
            b[i] -= s;
        }
        for i in (0..n).rev() {
            let s: f64 = a[i * n + i + 1..(i + 1) * n]
                .iter()
                .zip(&b[i + 1..])
                .map(|(x, y)| x * y)
                .sum();
            b[i] = (b[i] - s) / a[i * n + i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn matches_dense_solve() {
        // deterministic pseudo-random band matrices
        let mut s = 12345u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for &(n, ml, mu) in &[
            (1usize, 0usize, 0usize),
            (5, 1, 2),
            (12, 2, 2),
            (30, 5, 5),
            (24, 8, 3),
        ] {
            let mut dense = nalgebra::DMatrix::<f64>::zeros(n, n);
            let mut band = BandMatrix::default();
            band.reset(n, ml, mu);
            for i in 0..n {
                for j in 0..n {
                    if i + mu >= j && j + ml >= i {
                        // weak diagonal so that pivoting happens
                        let v = rnd() + if i == j { 0.01 } else { 0.0 };
                        dense[(i, j)] = v;
                        band.set(i, j, v);
                    }
                }
            }
            let b: Vec<f64> = (0..n).map(|_| rnd()).collect();
            let x_dense = dense
                .clone()
                .lu()
                .solve(&nalgebra::DVector::from_vec(b.clone()))
                .unwrap();
            band.factor().unwrap();
            let mut x = b.clone();
            band.solve(&mut x);
            // the same system through the dense multi-right-hand-side path (b and 2b)
            let mut d = BandMatrix::default();
            let a = d.reset_dense(n);
            for i in 0..n {
                for j in 0..n {
                    a[i * n + j] = dense[(i, j)];
                }
            }
            d.factor().unwrap();
            let mut bb: Vec<f64> = b.iter().flat_map(|&v| [v, 2.0 * v]).collect();
            d.solve_many(&mut bb, 2);
            for i in 0..n {
                assert!((bb[2 * i] - x_dense[i]).abs() < 1e-9 * (1.0 + x_dense[i].abs()));
                assert!((bb[2 * i + 1] - 2.0 * x_dense[i]).abs() < 2e-9 * (1.0 + x_dense[i].abs()));
            }
            for i in 0..n {
                assert!(
                    (x[i] - x_dense[i]).abs() < 1e-9 * (1.0 + x_dense[i].abs()),
                    "n={n} i={i}"
                );
            }
        }
    }
}
