//! 2-D complex FFT on a row-major grid, for the TIAEM neighbourhood sums where the window spans hundreds
//! of pixels (eq. 20 as a convolution). The 1-D transforms come from `rustfft` (well kept, SIMD, any
//! length), planned once per call and run over the rows and then the columns.
use rustfft::FftPlanner;
pub use rustfft::num_complex::Complex64 as Complex;

/// In-place 2-D FFT of a row-major `ny × nx` array; `inverse` applies the conjugate transform and the
/// 1/(nx·ny) scale, so a forward/inverse pair is the identity.
pub fn fft_2d(a: &mut [Complex], nx: usize, ny: usize, inverse: bool) {
    debug_assert_eq!(a.len(), nx * ny);
    let mut planner = FftPlanner::<f64>::new();
    let (row, col) = if inverse {
        (planner.plan_fft_inverse(nx), planner.plan_fft_inverse(ny))
    } else {
        (planner.plan_fft_forward(nx), planner.plan_fft_forward(ny))
    };
    row.process(a);
    let mut column = vec![Complex::new(0.0, 0.0); ny];
    for x in 0..nx {
        for y in 0..ny {
            column[y] = a[y * nx + x];
        }
        col.process(&mut column);
        for y in 0..ny {
            a[y * nx + x] = column[y];
        }
    }
    if inverse {
        let s = 1.0 / (nx * ny) as f64;
        a.iter_mut().for_each(|v| *v *= s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn matches_direct_dft_and_inverts() {
        let (nx, ny) = (8, 4);
        let x: Vec<Complex> = (0..nx * ny)
            .map(|i| Complex::new((i as f64 * 0.7).sin(), (i as f64 * 0.3).cos()))
            .collect();
        let mut y = x.clone();
        fft_2d(&mut y, nx, ny, false);
        for (ky, kx) in [(0, 0), (1, 3), (3, 7), (2, 5)] {
            let mut s = Complex::new(0.0, 0.0);
            for j in 0..ny {
                for i in 0..nx {
                    let a = -2.0 * PI * ((i * kx) as f64 / nx as f64 + (j * ky) as f64 / ny as f64);
                    s += x[j * nx + i] * Complex::new(a.cos(), a.sin());
                }
            }
            assert!((s - y[ky * nx + kx]).norm() < 1e-10);
        }
        fft_2d(&mut y, nx, ny, true);
        for (a, b) in x.iter().zip(&y) {
            assert!((a - b).norm() < 1e-12);
        }
    }
}
