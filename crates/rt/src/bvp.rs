//! The boundary-condition system of one Fourier mode (STWJ eqs. 17–19: top illumination, continuity
//! at every interface, Lambertian ground), solved by block elimination layer by layer instead of as
//! one `2nn·L` band matrix.
//!
//! Layer `l` has `nn` amplitudes `x⁺` of the columns decaying downward from its top and `nn`
//! amplitudes `x⁻` of the columns decaying upward from its bottom (DISORT's scaled form: every column
//! value is ≤ 1 in size). A downward sweep keeps the relation `x⁺_l = R_l x⁻_l + r_l`:
//!
//! * top: the `nn` downward rows give `R_0`, `r_0` (an `nn × nn` LU);
//! * interface `l | l+1`: the `2nn` continuity rows, with `x⁺_l` eliminated, are solved (`2nn × 2nn`
//!   LU with partial pivoting) for `x⁻_l = S_l x⁻_{l+1} + s_l` and `x⁺_{l+1} = R_{l+1} x⁻_{l+1} + r_{l+1}`;
//! * ground: the `nn` upward rows alone give `x⁻_{L-1} = Q x⁺_{L-1} + q` (an `nn × nn` LU), so the
//!   last interface needs only its `2nn × 2nn` LU with one right-hand side, for `x⁻_{L-2}` and
//!   `x⁺_{L-1}` (with one layer the ground rows take `x⁺_0 = R_0 x⁻_0 + r_0` instead);
//! * then the stored relations are unwound upward.
//!
//! This is block Gaussian elimination of the same system in its natural block order, with pivoting
//! inside each `2nn` block (the blocks are square and well conditioned: the dominant component of each
//! column sits on the block diagonal). It costs about `(2 + 16/3 + 8) nn³ ≈ 15 nn³` per interface,
//! and `≈ 9 nn³` for the last one (two layers with the top and ground blocks: `≈ 15 nn³`, was `≈ 21`), against
//! `≈ 36 nn³` per layer for the band LU with bandwidths `3nn - 1` (LINPACK `gbfa`, DISORT's choice)
//! and `≈ 43 nn³` for the dense LU of two layers.
use crate::banded::{BandMatrix, Singular};
use crate::dense::{Dim, Fixed, accumulate, avx2_dispatch, with_streams};

/// Work space of the block sweep, reused between modes and solves.
#[derive(Debug, Clone, Default)]
pub struct BlockSweep {
    lu: BandMatrix,
    /// `R_l` row-major (`rm[l][i * nn + c]`), `r_l`, `S_l`, `s_l` per layer.
    rm: Vec<f64>,
    rv: Vec<f64>,
    sm: Vec<f64>,
    sv: Vec<f64>,
    /// The ground relation `x⁻ = Q x⁺ + q` of the bottom layer (row-major `Q`, `q`).
    qm: Vec<f64>,
    qv: Vec<f64>,
    /// Right-hand sides, row-major.
    rhs: Vec<f64>,
}

/// Inputs of one mode's boundary-condition system; column values are stored `[d * 2nn + col]` per
/// layer (`d < nn` upward directions, `col < nn` the columns decaying downward from the layer top).
pub struct BoundarySystem<'a> {
    pub nn: usize,
    pub nl: usize,
    /// Column values at the top and at the bottom of each layer (`nl` blocks of `(2nn)²`).
    pub top: &'a [f64],
    pub bottom: &'a [f64],
    /// Right-hand side of the `nn` downward rows at the top.
    pub b_top: &'a [f64],
    /// Per interface `l | l+1`: particular-solution jump `Z_{l+1} - Z_l` at the interface (`2nn`).
    pub jump: &'a [f64],
    /// Ground: reflected part `ρ_c` of each column of the bottom layer, subtracted from every upward
    /// row, and the right-hand side of the `nn` upward rows.
    pub refl_col: &'a [f64],
    pub b_bottom: &'a [f64],
}

/// `row += a * x`.
#[inline]
fn axpy(row: &mut [f64], a: f64, x: &[f64]) {
    for (r, v) in row.iter_mut().zip(x) {
        *r += a * v;
    }
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Systems with at most this many unknowns (two streams) are solved as one dense LU; from four
/// streams on the sweep is cheaper even for two layers (callgrind, 8 streams: 14.4k → 6.5k
/// instructions per solve; the dense LU does not skip the zero blocks of the top and ground rows).
const DENSE_MAX: usize = 4;

impl BlockSweep {
    /// The whole system as one dense matrix (rows: top, interfaces, ground; unknowns `x[2nn·l + col]`).
    #[inline(always)]
    fn solve_dense<D: Dim>(
        &mut self,
        sys: &BoundarySystem,
        x: &mut Vec<f64>,
        nd: D,
    ) -> Result<(), Singular> {
        let (nn, nl) = (sys.nn, sys.nl);
        let n2 = 2 * nn;
        let nb = n2 * n2;
        let n = nd.get();
        debug_assert_eq!(n, n2 * nl);
        x.clear();
        x.resize(n, 0.0);
        let a = self.lu.reset_dense(n);
        a.fill(0.0);
        // top: the nn downward directions at the top of layer 0
        for i in 0..nn {
            a[i * n..i * n + n2].copy_from_slice(&sys.top[(nn + i) * n2..(nn + i + 1) * n2]);
            x[i] = sys.b_top[i];
        }
        // interface l | l+1: bottom of l minus top of l+1, all 2nn directions
        for l in 0..nl.saturating_sub(1) {
            let (tb, ta) = (
                &sys.bottom[l * nb..(l + 1) * nb],
                &sys.top[(l + 1) * nb..(l + 2) * nb],
            );
            for d in 0..n2 {
                let r = nn + l * n2 + d;
                let row = &mut a[r * n..(r + 1) * n];
                row[l * n2..(l + 1) * n2].copy_from_slice(&tb[d * n2..(d + 1) * n2]);
                for (v, t) in row[(l + 1) * n2..(l + 2) * n2]
                    .iter_mut()
                    .zip(&ta[d * n2..(d + 1) * n2])
                {
                    *v = -t;
                }
                x[r] = sys.jump[l * n2 + d];
            }
        }
        // ground: the nn upward directions at the bottom, minus the Lambertian reflection
        let lb = nl - 1;
        let tb = &sys.bottom[lb * nb..(lb + 1) * nb];
        for i in 0..nn {
            let r = n - nn + i;
            let row = &mut a[r * n + lb * n2..(r + 1) * n];
            for ((v, t), rho) in row
                .iter_mut()
                .zip(&tb[i * n2..(i + 1) * n2])
                .zip(sys.refl_col)
            {
                *v = t - rho;
            }
            x[r] = sys.b_bottom[i];
        }
        self.lu.factor_dense_sized(nd)?;
        self.lu.solve_dense_sized(x, nd);
        Ok(())
    }

    avx2_dispatch! {
        /// Solves the system into `x` (`x[2nn·l + col]`).
        pub fn solve / solve_avx2 => solve_impl(
            &mut self,
            sys: &BoundarySystem,
            x: &mut Vec<f64>,
        ) -> Result<(), Singular>
    }

    #[inline(always)]
    fn solve_impl(&mut self, sys: &BoundarySystem, x: &mut Vec<f64>) -> Result<(), Singular> {
        let n = 2 * sys.nn * sys.nl;
        if n <= DENSE_MAX {
            return match n {
                4 => self.solve_dense(sys, x, Fixed::<4>),
                8 => self.solve_dense(sys, x, Fixed::<8>),
                12 => self.solve_dense(sys, x, Fixed::<12>),
                16 => self.solve_dense(sys, x, Fixed::<16>),
                n => self.solve_dense(sys, x, n),
            };
        }
        with_streams!(sys.nn, |nn, n2, w| self.solve_sweep(sys, x, nn, n2, w))
    }

    /// The block sweep with the sizes `nn`, `2nn`, `nn + 1` as [`Dim`].
    #[inline(always)]
    fn solve_sweep<N: Dim, N2: Dim, W: Dim>(
        &mut self,
        sys: &BoundarySystem,
        x: &mut Vec<f64>,
        nn_d: N,
        n2_d: N2,
        w_d: W,
    ) -> Result<(), Singular> {
        let (nn, nl) = (nn_d.get(), sys.nl);
        debug_assert_eq!(nn, sys.nn);
        let n2 = n2_d.get();
        let nb = n2 * n2;
        let q = nn * nn;
        self.rm.resize(nl * q, 0.0);
        self.rv.resize(nl * nn, 0.0);
        self.sm.resize(nl * q, 0.0);
        self.sv.resize(nl * nn, 0.0);
        x.clear();
        x.resize(n2 * nl, 0.0);

        // top: D⁺ x⁺ + D⁻ x⁻ = b  ⇒  [R_0 | r_0] = (D⁺)⁻¹ [-D⁻ | b]
        let t0 = &sys.top[..nb];
        {
            let a = self.lu.reset_dense(nn);
            for i in 0..nn {
                a[i * nn..(i + 1) * nn].copy_from_slice(&t0[(nn + i) * n2..(nn + i) * n2 + nn]);
            }
        }
        self.lu.factor_dense_sized(nn_d)?;
        let w = w_d.get();
        self.rhs.resize(nn * w, 0.0);
        for i in 0..nn {
            let row = &mut self.rhs[i * w..(i + 1) * w];
            for (r, v) in row[..nn]
                .iter_mut()
                .zip(&t0[(nn + i) * n2 + nn..(nn + i + 1) * n2])
            {
                *r = -v;
            }
            row[nn] = sys.b_top[i];
        }
        self.lu.solve_many_sized(&mut self.rhs[..nn * w], nn_d, w_d);
        for i in 0..nn {
            let row = &self.rhs[i * w..(i + 1) * w];
            self.rm[i * nn..(i + 1) * nn].copy_from_slice(&row[..nn]);
            self.rv[i] = row[nn];
        }

        // interfaces above the last: [Tb⁺R + Tb⁻ | -Ta'⁺] [x⁻; x⁺'] = [Ta'⁻ | jump - Tb⁺ r] [x⁻'; 1]
        for l in 0..nl.saturating_sub(2) {
            let tb = &sys.bottom[l * nb..(l + 1) * nb];
            let ta = &sys.top[(l + 1) * nb..(l + 2) * nb];
            let (rl, vl) = (&self.rm[l * q..(l + 1) * q], &self.rv[l * nn..(l + 1) * nn]);
            {
                let a = self.lu.reset_dense(n2);
                for d in 0..n2 {
                    let (trow, arow) = (&tb[d * n2..(d + 1) * n2], &mut a[d * n2..(d + 1) * n2]);
                    let (left, right) = arow.split_at_mut(nn);
                    left.copy_from_slice(&trow[nn..]);
                    // (in a local array: the rows of `rl` may alias `left` as far as the compiler
                    // knows; the same operations, see `dense::accumulate`)
                    accumulate(left, trow[..nn].iter().copied().zip(rl.chunks_exact(nn)));
                    for (r, v) in right.iter_mut().zip(&ta[d * n2..d * n2 + nn]) {
                        *r = -v;
                    }
                }
            }
            self.lu.factor_dense_sized(n2_d)?;
            self.rhs.resize(n2 * w, 0.0);
            let jump = &sys.jump[l * n2..(l + 1) * n2];
            for d in 0..n2 {
                let row = &mut self.rhs[d * w..(d + 1) * w];
                row[..nn].copy_from_slice(&ta[d * n2 + nn..(d + 1) * n2]);
                row[nn] = jump[d] - dot(&tb[d * n2..d * n2 + nn], vl);
            }
            self.lu.solve_many_sized(&mut self.rhs[..n2 * w], n2_d, w_d);
            // rows 0..nn → S_l, s_l; rows nn..2nn → R_{l+1}, r_{l+1}
            for i in 0..nn {
                let (rs, rr) = (
                    &self.rhs[i * w..(i + 1) * w],
                    &self.rhs[(nn + i) * w..(nn + i + 1) * w],
                );
                self.sm[l * q + i * nn..l * q + (i + 1) * nn].copy_from_slice(&rs[..nn]);
                self.sv[l * nn + i] = rs[nn];
                self.rm[(l + 1) * q + i * nn..(l + 1) * q + (i + 1) * nn]
                    .copy_from_slice(&rr[..nn]);
                self.rv[(l + 1) * nn + i] = rr[nn];
            }
        }

        let lb = nl - 1;
        let tb = &sys.bottom[lb * nb..(lb + 1) * nb];
        let rho = sys.refl_col;
        if nl == 1 {
            // ground: G x = b with G[i][c] = Tb[i][c] - ρ_c, and x⁺ = R x⁻ + r
            let (rl, vl) = (&self.rm[..q], &self.rv[..nn]);
            let xl = &mut x[..n2];
            {
                let a = self.lu.reset_dense(nn);
                for i in 0..nn {
                    let trow = &tb[i * n2..(i + 1) * n2];
                    let arow = &mut a[i * nn..(i + 1) * nn];
                    let mut b = sys.b_bottom[i];
                    for c in 0..nn {
                        arow[c] = trow[nn + c] - rho[nn + c];
                    }
                    for k in 0..nn {
                        let g = trow[k] - rho[k];
                        axpy(arow, g, &rl[k * nn..(k + 1) * nn]);
                        b -= g * vl[k];
                    }
                    xl[nn + i] = b;
                }
            }
            self.lu.factor_dense_sized(nn_d)?;
            self.lu.solve_dense_sized(&mut xl[nn..], nn_d);
        } else {
            // ground rows alone: G⁻ x⁻ + G⁺ x⁺ = b (G[i][c] = Tb[i][c] - ρ_c) ⇒ x⁻ = Q x⁺ + q for the
            // bottom layer, so that the last interface needs one right-hand side instead of nn + 1
            {
                let a = self.lu.reset_dense(nn);
                for i in 0..nn {
                    let trow = &tb[i * n2..(i + 1) * n2];
                    let arow = &mut a[i * nn..(i + 1) * nn];
                    for c in 0..nn {
                        arow[c] = trow[nn + c] - rho[nn + c];
                    }
                }
            }
            self.lu.factor_dense_sized(nn_d)?;
            self.rhs.resize(nn * w, 0.0);
            for i in 0..nn {
                let trow = &tb[i * n2..(i + 1) * n2];
                let row = &mut self.rhs[i * w..(i + 1) * w];
                for c in 0..nn {
                    row[c] = rho[c] - trow[c];
                }
                row[nn] = sys.b_bottom[i];
            }
            self.lu.solve_many_sized(&mut self.rhs[..nn * w], nn_d, w_d);
            self.qm.resize(q, 0.0);
            self.qv.resize(nn, 0.0);
            for i in 0..nn {
                let row = &self.rhs[i * w..(i + 1) * w];
                self.qm[i * nn..(i + 1) * nn].copy_from_slice(&row[..nn]);
                self.qv[i] = row[nn];
            }
            // last interface l | l+1: [Tb⁺R + Tb⁻ | -(Ta'⁺ + Ta'⁻Q)] [x⁻; x⁺'] = jump - Tb⁺ r + Ta'⁻ q
            let l = nl - 2;
            let tbl = &sys.bottom[l * nb..(l + 1) * nb];
            let ta = &sys.top[(l + 1) * nb..(l + 2) * nb];
            let (rl, vl) = (&self.rm[l * q..(l + 1) * q], &self.rv[l * nn..(l + 1) * nn]);
            let (qm, qv) = (&self.qm[..q], &self.qv[..nn]);
            let jump = &sys.jump[l * n2..(l + 1) * n2];
            let xs = &mut x[n2 * l + nn..n2 * (l + 1) + nn];
            {
                let a = self.lu.reset_dense(n2);
                for d in 0..n2 {
                    let (trow, arow) = (&tbl[d * n2..(d + 1) * n2], &mut a[d * n2..(d + 1) * n2]);
                    let (left, right) = arow.split_at_mut(nn);
                    left.copy_from_slice(&trow[nn..]);
                    accumulate(left, trow[..nn].iter().copied().zip(rl.chunks_exact(nn)));
                    let arow_t = &ta[d * n2..(d + 1) * n2];
                    for (r, v) in right.iter_mut().zip(&arow_t[..nn]) {
                        *r = -v;
                    }
                    accumulate(
                        right,
                        arow_t[nn..].iter().map(|&t| -t).zip(qm.chunks_exact(nn)),
                    );
                    xs[d] = jump[d] - dot(&trow[..nn], vl) + dot(&arow_t[nn..], qv);
                }
            }
            self.lu.factor_dense_sized(n2_d)?;
            self.lu.solve_dense_sized(xs, n2_d);
            // bottom layer: x⁻ = Q x⁺ + q
            let (xp, xm) = x[n2 * lb..n2 * (lb + 1)].split_at_mut(nn);
            for i in 0..nn {
                xm[i] = qv[i] + dot(&qm[i * nn..(i + 1) * nn], xp);
            }
        }

        // unwind upward: x⁻_l = S_l x⁻_{l+1} + s_l (interfaces above the last), x⁺_l = R_l x⁻_l + r_l
        for l in (0..nl.saturating_sub(1).max(1)).rev() {
            if l + 2 < nl {
                let (head, tail) = x.split_at_mut(n2 * (l + 1));
                let xm_next = &tail[nn..n2];
                let xm = &mut head[n2 * l + nn..n2 * (l + 1)];
                let sl = &self.sm[l * q..(l + 1) * q];
                for i in 0..nn {
                    xm[i] = self.sv[l * nn + i] + dot(&sl[i * nn..(i + 1) * nn], xm_next);
                }
            }
            let xl = &mut x[n2 * l..n2 * (l + 1)];
            let (xp, xm) = xl.split_at_mut(nn);
            let rl = &self.rm[l * q..(l + 1) * q];
            for i in 0..nn {
                xp[i] = self.rv[l * nn + i] + dot(&rl[i * nn..(i + 1) * nn], xm);
            }
        }
        Ok(())
    }
}
