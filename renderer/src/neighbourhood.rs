//! TIAEM background reflectance (paper eq. 20): for every texel the mean of the surrounding texels'
//! reflectance in a (2R × 2R) window, each weighted by 1/Rs² (Rs the distance to the target texel, the
//! target itself excluded), normalised by the sum of the weights of the texels inside the image.
//!
//! The window half-size R varies with terrain height (eq. 17), so the sums are computed by FFT convolution
//! for a few window sizes ("levels") and interpolated linearly in R between the two levels that bracket a
//! texel's R (exact when every distinct R is a level). Cost: O(levels · fields · P² log P) with P the padded
//! size, instead of O(texels · R²) for the direct double loop.
use crate::fft::{Complex, fft_2d};

/// Window half-size in texels for a range R given in texels: round(R), at least 1.
pub fn window_half_size(radius_texels: f64) -> usize {
    radius_texels.round().max(1.0) as usize
}

/// The window sizes used: all distinct half-sizes if there are at most `max_levels`, otherwise
/// `max_levels` sizes spread evenly between the smallest and the largest.
pub fn levels(half_sizes: &[usize], max_levels: usize) -> Vec<usize> {
    let mut v: Vec<usize> = half_sizes.to_vec();
    v.sort_unstable();
    v.dedup();
    if v.len() <= max_levels.max(2) {
        return v;
    }
    let (lo, hi) = (v[0] as f64, v[v.len() - 1] as f64);
    let n = max_levels.max(2);
    let mut out: Vec<usize> = (0..n)
        .map(|i| (lo + (hi - lo) * i as f64 / (n - 1) as f64).round() as usize)
        .collect();
    out.dedup();
    out
}

fn kernel_spectrum(r: usize, px: usize, py: usize) -> Vec<f64> {
    let mut k = vec![Complex::new(0.0, 0.0); px * py];
    let r = r as i64;
    for dy in -r..=r {
        for dx in -r..=r {
            if dx == 0 && dy == 0 {
                continue;
            }
            let x = dx.rem_euclid(px as i64) as usize;
            let y = dy.rem_euclid(py as i64) as usize;
            k[y * px + x].re = 1.0 / (dx * dx + dy * dy) as f64;
        }
    }
    fft_2d(&mut k, px, py, false);
    // The kernel is real and even, so its transform is real.
    k.into_iter().map(|c| c.re).collect()
}

/// Weighted neighbourhood means of `n_fields` scalar fields on an `nx × ny` grid.
/// `field(k, out)` fills field k (row-major); `radius_texels[i]` is R for texel i. Returns the means
/// texel-major: `out[i * n_fields + k]`.
pub fn inverse_square_means(
    n_fields: usize,
    field: &(dyn Fn(usize, &mut [f64]) + Sync),
    nx: usize,
    ny: usize,
    radius_texels: &[f64],
    max_levels: usize,
) -> Vec<f32> {
    let half: Vec<usize> = radius_texels.iter().map(|&r| window_half_size(r)).collect();
    let lv = levels(&half, max_levels);
    let rmax = *lv.last().unwrap_or(&1);
    let px = (nx + rmax).next_power_of_two();
    let py = (ny + rmax).next_power_of_two();
    let kernels: Vec<Vec<f64>> = lv.iter().map(|&r| kernel_spectrum(r, px, py)).collect();
    // Bracketing levels and interpolation weight per texel.
    let bracket: Vec<(usize, usize, f64)> = half
        .iter()
        .map(|&h| {
            let hi = lv.partition_point(|&l| l < h).min(lv.len() - 1);
            let lo = if lv[hi] > h && hi > 0 { hi - 1 } else { hi };
            let w = if lv[hi] == lv[lo] {
                0.0
            } else {
                (h as f64 - lv[lo] as f64) / (lv[hi] as f64 - lv[lo] as f64)
            };
            (lo, hi, w.clamp(0.0, 1.0))
        })
        .collect();
    let n = nx * ny;
    // Convolve a pair of real fields packed as re + i·im; returns the per-level convolutions.
    let convolve_pair = |a: &[f64], b: Option<&[f64]>| -> Vec<(Vec<f64>, Vec<f64>)> {
        let mut buf = vec![Complex::new(0.0, 0.0); px * py];
        for y in 0..ny {
            for x in 0..nx {
                buf[y * px + x] = Complex::new(a[y * nx + x], b.map_or(0.0, |b| b[y * nx + x]));
            }
        }
        fft_2d(&mut buf, px, py, false);
        kernels
            .iter()
            .map(|k| {
                let mut c: Vec<Complex> = buf.iter().zip(k).map(|(&c, &kk)| c * kk).collect();
                fft_2d(&mut c, px, py, true);
                let mut ra = vec![0.0; n];
                let mut rb = vec![0.0; n];
                for y in 0..ny {
                    for x in 0..nx {
                        ra[y * nx + x] = c[y * px + x].re;
                        rb[y * nx + x] = c[y * px + x].im;
                    }
                }
                (ra, rb)
            })
            .collect()
    };
    let ones = vec![1.0; n];
    let mut fa = vec![0.0; n];
    let mut fb = vec![0.0; n];
    let mut out = vec![0.0f32; n * n_fields];
    let mut k = 0;
    let write = |out: &mut Vec<f32>, k: usize, conv: &[Vec<f64>], weight: &[Vec<f64>]| {
        for i in 0..n {
            let (lo, hi, w) = bracket[i];
            let m_lo = conv[lo][i] / weight[lo][i];
            let m_hi = conv[hi][i] / weight[hi][i];
            out[i * n_fields + k] = ((1.0 - w) * m_lo + w * m_hi) as f32;
        }
    };
    if n_fields == 0 {
        return out;
    }
    // First pair: ones + field 0.
    field(0, &mut fa);
    let first = convolve_pair(&ones, Some(&fa));
    // Weight sums (the "ones" field) go with field 0.
    let weight: Vec<Vec<f64>> = first.iter().map(|(w, _)| w.clone()).collect();
    let conv0: Vec<Vec<f64>> = first.into_iter().map(|(_, c)| c).collect();
    write(&mut out, 0, &conv0, &weight);
    k += 1;
    while k < n_fields {
        field(k, &mut fa);
        let pair = if k + 1 < n_fields {
            field(k + 1, &mut fb);
            convolve_pair(&fa, Some(&fb))
        } else {
            convolve_pair(&fa, None)
        };
        let ca: Vec<Vec<f64>> = pair.iter().map(|(a, _)| a.clone()).collect();
        write(&mut out, k, &ca, &weight);
        if k + 1 < n_fields {
            let cb: Vec<Vec<f64>> = pair.into_iter().map(|(_, b)| b).collect();
            write(&mut out, k + 1, &cb, &weight);
        }
        k += 2;
    }
    out
}

/// Direct double-loop reference of [`inverse_square_means`] for one field with a window half-size per texel.
pub fn inverse_square_means_direct(
    field: &[f64],
    nx: usize,
    ny: usize,
    half_size: &[usize],
) -> Vec<f64> {
    let mut out = vec![0.0; nx * ny];
    for y in 0..ny {
        for x in 0..nx {
            let r = half_size[y * nx + x] as i64;
            let (mut s, mut w) = (0.0, 0.0);
            for dy in -r..=r {
                for dx in -r..=r {
                    let (xx, yy) = (x as i64 + dx, y as i64 + dy);
                    if (dx == 0 && dy == 0)
                        || xx < 0
                        || yy < 0
                        || xx >= nx as i64
                        || yy >= ny as i64
                    {
                        continue;
                    }
                    let k = 1.0 / (dx * dx + dy * dy) as f64;
                    s += k * field[yy as usize * nx + xx as usize];
                    w += k;
                }
            }
            out[y * nx + x] = s / w;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pattern(nx: usize, ny: usize, seed: f64) -> Vec<f64> {
        (0..nx * ny)
            .map(|i| ((i as f64 * 0.37 + seed).sin() * 0.5 + 0.5) * ((i % 7) as f64 / 7.0))
            .collect()
    }

    #[test]
    fn fft_sum_equals_direct_sum_with_variable_windows() {
        let (nx, ny) = (37, 29);
        let a = pattern(nx, ny, 0.1);
        let b = pattern(nx, ny, 2.0);
        let c = pattern(nx, ny, 5.0);
        let radius: Vec<f64> = (0..nx * ny)
            .map(|i| 2.0 + ((i / nx) % 5) as f64 + 0.2)
            .collect();
        let half: Vec<usize> = radius.iter().map(|&r| window_half_size(r)).collect();
        let fields = [a, b, c];
        let got = inverse_square_means(
            3,
            &|k, out: &mut [f64]| out.copy_from_slice(&fields[k]),
            nx,
            ny,
            &radius,
            16,
        );
        for (k, f) in fields.iter().enumerate() {
            let want = inverse_square_means_direct(f, nx, ny, &half);
            for i in 0..nx * ny {
                assert!(
                    (got[i * 3 + k] as f64 - want[i]).abs() < 1e-5,
                    "field {k} texel {i}: {} vs {}",
                    got[i * 3 + k],
                    want[i]
                );
            }
        }
    }

    #[test]
    fn uniform_field_has_uniform_mean() {
        let (nx, ny) = (20, 12);
        let radius = vec![30.0; nx * ny];
        let got = inverse_square_means(1, &|_, out: &mut [f64]| out.fill(0.37), nx, ny, &radius, 4);
        assert!(got.iter().all(|&v| (v - 0.37).abs() < 1e-6));
    }

    #[test]
    fn level_selection_spans_range() {
        assert_eq!(levels(&[3, 3, 5, 4], 8), vec![3, 4, 5]);
        let l = levels(&(10..100).collect::<Vec<_>>(), 4);
        assert_eq!(l, vec![10, 40, 69, 99]);
    }
}
