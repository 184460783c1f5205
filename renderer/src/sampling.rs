//! Monte Carlo sampling helpers: local frames, hemisphere and cone sampling, discrete distributions and
//! the power heuristic of multiple importance sampling (Veach 1997; paper section 5.2).
use glam::DVec3;
use std::f64::consts::PI;

/// Orthonormal frame around a unit normal (Duff et al. 2017, branch-free).
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    pub t: DVec3,
    pub b: DVec3,
    pub n: DVec3,
}

impl Frame {
    /// Frame whose z axis is `n` (unit length).
    pub fn from_normal(n: DVec3) -> Self {
        let sign = 1.0_f64.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let t = DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let bb = DVec3::new(b, sign + n.y * n.y * a, -n.y);
        Self { t, b: bb, n }
    }
    /// World → local.
    pub fn to_local(&self, v: DVec3) -> DVec3 {
        DVec3::new(v.dot(self.t), v.dot(self.b), v.dot(self.n))
    }
    /// Local → world.
    pub fn to_world(&self, v: DVec3) -> DVec3 {
        self.t * v.x + self.b * v.y + self.n * v.z
    }
}

/// (sin 2πu, cos 2πu), for u in [0, 1] within 1e-15 of libm's `sin_cos(2π·u)` (most of which is the rounding of
/// 2π·u in that reference): the turn is reduced exactly to the nearest quarter
/// and the remaining angle |θ| ≤ π/4 evaluated by its Taylor series to θ¹⁵ and θ¹⁶ (the first omitted terms
/// are below 5e-17). Cheaper than `sin_cos` for the azimuths of the samplers.
#[inline]
pub fn sin_cos_turns(u: f64) -> (f64, f64) {
    const S: [f64; 7] = [
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362_880.0,
        -1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
        -1.0 / 1_307_674_368_000.0,
    ];
    const C: [f64; 8] = [
        -1.0 / 2.0,
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40_320.0,
        -1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
        -1.0 / 87_178_291_200.0,
        1.0 / 20_922_789_888_000.0,
    ];
    let q = (u * 4.0).round();
    let t = 2.0 * PI * (u - 0.25 * q);
    let t2 = t * t;
    let s = t * (1.0 + t2 * S.iter().rev().fold(0.0, |a, &k| k + t2 * a));
    let c = 1.0 + t2 * C.iter().rev().fold(0.0, |a, &k| k + t2 * a);
    match (q as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// Cosine-weighted direction on the local upper hemisphere; pdf = cosθ/π.
pub fn cosine_hemisphere(u1: f64, u2: f64) -> DVec3 {
    let r = u1.sqrt();
    let (sin_p, cos_p) = sin_cos_turns(u2);
    DVec3::new(r * cos_p, r * sin_p, (1.0 - u1).max(0.0).sqrt())
}

/// Uniform direction in the cone of half-angle acos(`cos_max`) around local z; pdf = 1/(2π(1−cos_max)).
pub fn uniform_cone(u1: f64, u2: f64, cos_max: f64) -> DVec3 {
    let cos_t = 1.0 - u1 * (1.0 - cos_max);
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let (sin_p, cos_p) = sin_cos_turns(u2);
    DVec3::new(sin_t * cos_p, sin_t * sin_p, cos_t)
}

/// Power heuristic (β = 2) weight of a strategy with pdf `a` against one with pdf `b`.
#[inline]
pub fn power_heuristic(a: f64, b: f64) -> f64 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 == 0.0 { 0.0 } else { a2 / (a2 + b2) }
}

/// A discrete distribution over weighted items, sampled by inverting its cumulative sum.
#[derive(Debug, Clone)]
pub struct Distribution1D {
    cdf: Vec<f64>,
    pmf: Vec<f64>,
}

impl Distribution1D {
    /// Build from non-negative weights; all-zero weights give a uniform distribution.
    pub fn new(weights: &[f64]) -> Self {
        let total: f64 = weights.iter().map(|w| w.max(0.0)).sum();
        let n = weights.len().max(1);
        let pmf: Vec<f64> = if total > 0.0 {
            weights.iter().map(|w| w.max(0.0) / total).collect()
        } else {
            vec![1.0 / n as f64; n]
        };
        let mut cdf = Vec::with_capacity(n);
        let mut acc = 0.0;
        for p in &pmf {
            acc += p;
            cdf.push(acc);
        }
        if let Some(last) = cdf.last_mut() {
            *last = 1.0;
        }
        Self { cdf, pmf }
    }
    /// Sample an index for u ∈ [0,1); returns (index, probability).
    pub fn sample(&self, u: f64) -> (usize, f64) {
        let i = self
            .cdf
            .partition_point(|&c| c <= u)
            .min(self.cdf.len() - 1);
        (i, self.pmf[i])
    }
    /// Probability of index `i`.
    pub fn pmf(&self, i: usize) -> f64 {
        self.pmf[i]
    }
    /// Number of items.
    pub fn len(&self) -> usize {
        self.pmf.len()
    }
    /// True when empty (never, a distribution has at least one item).
    pub fn is_empty(&self) -> bool {
        self.pmf.is_empty()
    }
}

/// How the sample positions of a pixel are laid out in the unit square (paper section 4.2: stratified or
/// Poisson-disc samples per pixel).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PixelSampler {
    /// Latin-hypercube strata: x stratum k, y stratum π(k) for a random permutation π.
    #[default]
    Stratified,
    /// Poisson-disc positions by Mitchell's best-candidate algorithm on the torus (each new point the
    /// farthest of 8·i+1 uniform candidates from the points so far), so no two points crowd together.
    PoissonDisc,
}

/// Fill `out` with `n` sample positions in [0,1)² (reusing its allocation; `perm` is scratch).
pub fn pixel_samples<R: rand::Rng>(
    sampler: PixelSampler,
    n: usize,
    rng: &mut R,
    out: &mut Vec<(f64, f64)>,
    perm: &mut Vec<usize>,
) {
    use rand::RngExt;
    out.clear();
    match sampler {
        PixelSampler::Stratified => {
            perm.clear();
            perm.extend(0..n);
            for i in (1..n).rev() {
                let j = rng.random_range(0..=i);
                perm.swap(i, j);
            }
            let inv = 1.0 / n as f64;
            for (k, &pk) in perm.iter().enumerate() {
                out.push((
                    (k as f64 + rng.random::<f64>()) * inv,
                    (pk as f64 + rng.random::<f64>()) * inv,
                ));
            }
        }
        PixelSampler::PoissonDisc => {
            let torus = |a: f64, b: f64| {
                let d = (a - b).abs();
                d.min(1.0 - d)
            };
            for i in 0..n {
                let mut best = (rng.random::<f64>(), rng.random::<f64>());
                let mut best_d = f64::NEG_INFINITY;
                for k in 0..(8 * i + 1) {
                    let c = if k == 0 {
                        best
                    } else {
                        (rng.random::<f64>(), rng.random::<f64>())
                    };
                    let d = out
                        .iter()
                        .map(|p| torus(p.0, c.0).powi(2) + torus(p.1, c.1).powi(2))
                        .fold(f64::INFINITY, f64::min);
                    if d > best_d {
                        best_d = d;
                        best = c;
                    }
                }
                out.push(best);
            }
        }
    }
}

/// SplitMix64 finaliser, used to derive independent per-pixel seeds from (seed, pixel).
pub fn mix_seed(seed: u64, index: u64) -> u64 {
    let mut z = seed
        ^ index
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(0xD1B5_4A32_D192_ED03);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sin_cos_turns_matches_libm() {
        let mut worst: f64 = 0.0;
        for k in 0..=200_000 {
            let u = k as f64 / 200_000.0;
            let (s, c) = sin_cos_turns(u);
            let (ws, wc) = (2.0 * PI * u).sin_cos();
            worst = worst.max((s - ws).abs()).max((c - wc).abs());
            assert!((s * s + c * c - 1.0).abs() < 5e-16, "u = {u}");
        }
        assert!(worst < 1e-15, "worst error {worst:e}");
    }

    #[test]
    fn frame_is_orthonormal() {
        for n in [
            DVec3::Z,
            -DVec3::Z,
            DVec3::new(0.3, -0.5, 0.8).normalize(),
            DVec3::new(0.0, 1.0, -1e-9).normalize(),
        ] {
            let f = Frame::from_normal(n);
            assert!(
                f.t.dot(f.b).abs() < 1e-12
                    && f.t.dot(f.n).abs() < 1e-12
                    && f.b.dot(f.n).abs() < 1e-12
            );
            let v = DVec3::new(0.2, 0.3, 0.9);
            assert!((f.to_local(f.to_world(v)) - v).length() < 1e-12);
        }
    }

    /// Smallest toroidal distance between any two of the points.
    fn min_distance(p: &[(f64, f64)]) -> f64 {
        let t = |a: f64, b: f64| {
            let d = (a - b).abs();
            d.min(1.0 - d)
        };
        let mut m = f64::INFINITY;
        for i in 0..p.len() {
            for j in 0..i {
                m = m.min((t(p[i].0, p[j].0).powi(2) + t(p[i].1, p[j].1).powi(2)).sqrt());
            }
        }
        m
    }

    #[test]
    fn poisson_disc_points_keep_their_distance_and_fill_the_pixel() {
        use rand::SeedableRng;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
        let (mut out, mut perm) = (Vec::new(), Vec::new());
        let n = 16;
        let (mut pd, mut st, mut mean) = (0.0, 0.0, (0.0, 0.0));
        let trials = 200;
        for _ in 0..trials {
            pixel_samples(PixelSampler::PoissonDisc, n, &mut rng, &mut out, &mut perm);
            assert_eq!(out.len(), n);
            assert!(
                out.iter()
                    .all(|p| (0.0..1.0).contains(&p.0) && (0.0..1.0).contains(&p.1))
            );
            pd += min_distance(&out) / trials as f64;
            for p in &out {
                mean.0 += p.0 / (n * trials) as f64;
                mean.1 += p.1 / (n * trials) as f64;
            }
            pixel_samples(PixelSampler::Stratified, n, &mut rng, &mut out, &mut perm);
            st += min_distance(&out) / trials as f64;
        }
        // Best-candidate sets reach ≈ 0.7–0.8 of the densest packing distance (≈ 1.07/√n for hexagonal).
        assert!(
            pd > 0.6 / (n as f64).sqrt(),
            "Poisson-disc min distance {pd}"
        );
        assert!(pd > 1.5 * st, "Poisson-disc {pd} vs stratified {st}");
        // Unbiased over the pixel: the mean position is the centre.
        assert!(
            (mean.0 - 0.5).abs() < 0.01 && (mean.1 - 0.5).abs() < 0.01,
            "{mean:?}"
        );
    }

    #[test]
    fn distribution_frequencies() {
        let d = Distribution1D::new(&[1.0, 0.0, 3.0]);
        assert_eq!(d.sample(0.1).0, 0);
        assert_eq!(d.sample(0.3).0, 2);
        assert_eq!(d.pmf(1), 0.0);
        assert!((d.pmf(2) - 0.75).abs() < 1e-15);
    }
}
