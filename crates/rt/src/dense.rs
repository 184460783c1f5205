//! Small dense kernels of the solver, and the run-time choice of AVX2 code for its hot routines.
//!
//! The matrices of the discrete-ordinate method are small (`nstr/2 ≤ 64` rows), so loop overhead and
//! the serial dependency of a plain `Σ a_i b_i` dominate: [`dot`] keeps four independent partial
//! sums, which the compiler turns into vector code. The routines that do the `O(nstr³)` work
//! (eigen-solution, boundary-condition sweep) are compiled twice, for the baseline x86-64 target
//! and for AVX2 (`avx2_dispatch!`); the AVX2 copy runs when the CPU has it. Both copies perform the
//! same floating-point operations in the same order (no fused multiply-adds are requested), so the
//! results do not depend on the CPU. The same routines take their sizes through [`Dim`], so that
//! `with_streams!` can instantiate them with the sizes of 2–32 streams as constants.

/// `Σ a_i b_i` over the shorter of the two slices, with four partial sums.
#[inline(always)]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut s = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

/// `y += a x` over the shorter of the two slices.
#[inline(always)]
pub fn axpy(y: &mut [f64], a: f64, x: &[f64]) {
    for (r, v) in y.iter_mut().zip(x) {
        *r += a * v;
    }
}

/// Longest row [`accumulate`] keeps in a local array (`nn` up to 64 streams).
pub const ACC_MAX: usize = 32;

/// `out += Σ c_k x_k` over `terms` (each `x_k` at least `out.len()` long), in the order of the terms,
/// with the sum held in a local array while it is formed: rows of different `Vec`s may alias as far
/// as the compiler knows, so an `axpy` straight into `out` is compiled as scalar loads and stores per
/// element, while a local accumulator stays in vector registers. The same operations in the same
/// order as the `axpy` sequence, so the same numbers.
#[inline(always)]
pub fn accumulate<'a>(out: &mut [f64], terms: impl IntoIterator<Item = (f64, &'a [f64])>) {
    accumulate_rows::<false>(out, terms)
}

/// `out = Σ c_k x_k` (the sum started from zero, as [`accumulate`] on a zeroed `out`; `out` need not
/// be zeroed).
#[inline(always)]
pub fn accumulate_into<'a>(out: &mut [f64], terms: impl IntoIterator<Item = (f64, &'a [f64])>) {
    accumulate_rows::<true>(out, terms)
}

/// [`accumulate`] (`FROM_ZERO = false`) and [`accumulate_into`] (`true`) in the smallest local array
/// that holds the row (one branch survives for a constant length).
#[inline(always)]
fn accumulate_rows<'a, const FROM_ZERO: bool>(
    out: &mut [f64],
    terms: impl IntoIterator<Item = (f64, &'a [f64])>,
) {
    match out.len() {
        0..=4 => accumulate_local::<4, FROM_ZERO>(out, terms),
        5..=8 => accumulate_local::<8, FROM_ZERO>(out, terms),
        9..=16 => accumulate_local::<16, FROM_ZERO>(out, terms),
        17..=ACC_MAX => accumulate_local::<ACC_MAX, FROM_ZERO>(out, terms),
        _ => {
            if FROM_ZERO {
                out.fill(0.0);
            }
            for (c, x) in terms {
                axpy(out, c, x);
            }
        }
    }
}

#[inline(always)]
fn accumulate_local<'a, const M: usize, const FROM_ZERO: bool>(
    out: &mut [f64],
    terms: impl IntoIterator<Item = (f64, &'a [f64])>,
) {
    let mut buf = [0.0f64; M];
    let acc = &mut buf[..out.len()];
    if !FROM_ZERO {
        acc.copy_from_slice(out);
    }
    for (c, x) in terms {
        axpy(acc, c, x);
    }
    out.copy_from_slice(acc);
}

/// A matrix dimension: a run-time `usize`, or [`Fixed`] when it is known at compile time.
///
/// The hot routines take their sizes through this trait and are instantiated for the stream counts
/// the scenes use (`with_streams!`): with the size a constant, the compiler unrolls the short inner
/// loops (`nstr/2 ≤ 16` elements) and drops most index arithmetic and bounds checks, which dominate
/// at these sizes. The operations and their order are the same for every instance, so the results
/// are identical bit for bit.
pub trait Dim: Copy {
    /// The size.
    fn get(self) -> usize;
}

impl Dim for usize {
    #[inline(always)]
    fn get(self) -> usize {
        self
    }
}

/// A dimension fixed at compile time.
#[derive(Debug, Clone, Copy, Default)]
pub struct Fixed<const N: usize>;

impl<const N: usize> Dim for Fixed<N> {
    #[inline(always)]
    fn get(self) -> usize {
        N
    }
}

/// Runs `$body` with `$nn`, `$n2` and `$w` bound to the dimensions `nn`, `2 nn` and `nn + 1` — as
/// [`Fixed`] constants for `nn` = 1, 2, 4, 8, 16 (2 to 32 streams), else as run-time `usize`.
macro_rules! with_streams {
    ($n:expr, |$nn:ident| $body:expr) => {
        $crate::dense::with_streams!($n, |$nn, _n2, _w| $body)
    };
    ($n:expr, |$nn:ident, $n2:ident, $w:ident| $body:expr) => {{
        use $crate::dense::Fixed;
        match $n {
            1 => {
                let ($nn, $n2, $w) = (Fixed::<1>, Fixed::<2>, Fixed::<2>);
                $body
            }
            2 => {
                let ($nn, $n2, $w) = (Fixed::<2>, Fixed::<4>, Fixed::<3>);
                $body
            }
            4 => {
                let ($nn, $n2, $w) = (Fixed::<4>, Fixed::<8>, Fixed::<5>);
                $body
            }
            8 => {
                let ($nn, $n2, $w) = (Fixed::<8>, Fixed::<16>, Fixed::<9>);
                $body
            }
            16 => {
                let ($nn, $n2, $w) = (Fixed::<16>, Fixed::<32>, Fixed::<17>);
                $body
            }
            n => {
                let ($nn, $n2, $w) = (n, 2 * n, n + 1);
                $body
            }
        }
    }};
}
pub(crate) use with_streams;

/// True if the CPU has AVX2 (the detection is cached by the standard library).
#[inline]
pub fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Defines the method `$name` that runs the `#[inline(always)]` method `$imp` compiled for AVX2 (as
/// the private method `$avx`) when the CPU has it, else as compiled for the baseline target.
macro_rules! avx2_dispatch {
    ($(#[$meta:meta])* $vis:vis fn $name:ident / $avx:ident => $imp:ident
        (&mut self $(, $arg:ident : $ty:ty)* $(,)?) $(-> $ret:ty)?) => {
        $(#[$meta])*
        $vis fn $name(&mut self $(, $arg: $ty)*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            if $crate::dense::has_avx2() {
                // SAFETY: the CPU supports AVX2 (checked at run time).
                return unsafe { self.$avx($($arg),*) };
            }
            self.$imp($($arg),*)
        }
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        fn $avx(&mut self $(, $arg: $ty)*) $(-> $ret)? {
            self.$imp($($arg),*)
        }
    };
}
pub(crate) use avx2_dispatch;

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn dot_and_axpy_match_plain_loops() {
        for n in 0..12 {
            let a: Vec<f64> = (0..n).map(|i| 0.5 + i as f64).collect();
            let b: Vec<f64> = (0..n + 3).map(|i| 1.0 / (1.0 + i as f64)).collect();
            let want: f64 = (0..n).map(|i| a[i] * b[i]).sum();
            assert!((dot(&a, &b) - want).abs() <= 1e-14 * want.abs().max(1.0));
            let mut y = b.clone();
            axpy(&mut y, 2.0, &a);
            for i in 0..n + 3 {
                let w = b[i] + if i < n { 2.0 * a[i] } else { 0.0 };
                assert_eq!(y[i], w);
            }
        }
    }
}
