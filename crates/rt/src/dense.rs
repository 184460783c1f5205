//! Small dense kernels of the solver, and the run-time choice of AVX2 code for its hot routines.
//!
//! The matrices of the discrete-ordinate method are small (`nstr/2 ≤ 64` rows), so loop overhead and
//! the serial dependency of a plain `Σ a_i b_i` dominate: [`dot`] keeps four independent partial
//! sums, which the compiler turns into vector code. The routines that do the `O(nstr³)` work
//! (eigen-solution, boundary-condition sweep) are compiled twice, for the baseline x86-64 target
//! and for AVX2 (`avx2_dispatch!`); the AVX2 copy runs when the CPU has it. Both copies perform the
//! same floating-point operations in the same order (no fused multiply-adds are requested), so the
//! results do not depend on the CPU.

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
