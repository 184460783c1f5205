//! Legendre polynomials and normalised associated Legendre functions
//! `Λ_l^m(μ) = sqrt((l-m)!/(l+m)!) P_l^m(μ)` (no Condon–Shortley phase; it cancels in every product used).
//! With them the addition theorem reads `P_l(cos Θ) = Σ_m (2 - δ_m0) Λ_l^m(μ) Λ_l^m(μ') cos m(φ - φ')`.

/// Writes `Λ_l^m(mu)` for `l = m..=lmax` into `out[l]` (entries below `m` are set to 0).
pub fn assoc_legendre(m: usize, lmax: usize, mu: f64, out: &mut [f64]) {
    for v in out.iter_mut().take(m.min(lmax + 1)) {
        *v = 0.0;
    }
    if m > lmax {
        return;
    }
    let s = (1.0 - mu * mu).max(0.0).sqrt();
    let mut pmm = 1.0;
    for k in 1..=m {
        let kf = k as f64;
        pmm *= ((2.0 * kf - 1.0) / (2.0 * kf)).sqrt() * s;
    }
    out[m] = pmm;
    if lmax == m {
        return;
    }
    let mf = m as f64;
    out[m + 1] = (2.0 * mf + 1.0).sqrt() * mu * pmm;
    for l in m + 2..=lmax {
        let lf = l as f64;
        out[l] = ((2.0 * lf - 1.0) * mu * out[l - 1]
            - ((lf - 1.0) * (lf - 1.0) - mf * mf).sqrt() * out[l - 2])
            / (lf * lf - mf * mf).sqrt();
    }
}

/// Recurrence coefficients of [`assoc_legendre`] for one order `m`, so that the functions at many
/// arguments cost two multiplications and a subtraction per degree (no square roots or divisions).
#[derive(Debug, Clone, Default)]
pub struct AssocLegendreTable {
    m: usize,
    lmax: usize,
    /// `Π_{k<=m} ((2k-1)/(2k))^½`.
    cm: f64,
    /// `a_l = (2l-1)/(l²-m²)^½`, `b_l = ((l-1)²-m²)^½/(l²-m²)^½` at index `l`.
    a: Vec<f64>,
    b: Vec<f64>,
}

impl AssocLegendreTable {
    /// Prepares the coefficients of order `m` up to degree `lmax`.
    pub fn set(&mut self, m: usize, lmax: usize) {
        if self.m == m && self.lmax == lmax && !self.a.is_empty() {
            return;
        }
        self.m = m;
        self.lmax = lmax;
        self.cm = (1..=m)
            .map(|k| ((2 * k - 1) as f64 / (2 * k) as f64).sqrt())
            .product();
        let mf = m as f64;
        self.a.clear();
        self.b.clear();
        for l in 0..=lmax {
            let lf = l as f64;
            if l < m + 2 {
                self.a.push(0.0);
                self.b.push(0.0);
            } else {
                let d = (lf * lf - mf * mf).sqrt();
                self.a.push((2.0 * lf - 1.0) / d);
                self.b.push(((lf - 1.0) * (lf - 1.0) - mf * mf).sqrt() / d);
            }
        }
    }

    /// `Λ_l^m(mu)` for `l = m..=lmax` into `out[l]` (entries below `m` set to 0), as [`assoc_legendre`].
    pub fn eval(&self, mu: f64, out: &mut [f64]) {
        let (m, lmax) = (self.m, self.lmax);
        for v in out.iter_mut().take(m.min(lmax + 1)) {
            *v = 0.0;
        }
        if m > lmax {
            return;
        }
        let s = (1.0 - mu * mu).max(0.0).sqrt();
        let pmm = self.cm * s.powi(m as i32);
        out[m] = pmm;
        if lmax == m {
            return;
        }
        out[m + 1] = ((2 * m + 1) as f64).sqrt() * mu * pmm;
        let (mut p0, mut p1) = (pmm, out[m + 1]);
        for l in m + 2..=lmax {
            let p2 = self.a[l] * mu * p1 - self.b[l] * p0;
            out[l] = p2;
            p0 = p1;
            p1 = p2;
        }
    }
}

/// Writes `P_l(x)` for `l = 0..out.len()`.
pub fn legendre_series(x: f64, out: &mut [f64]) {
    if out.is_empty() {
        return;
    }
    out[0] = 1.0;
    if out.len() > 1 {
        out[1] = x;
    }
    for l in 2..out.len() {
        let lf = l as f64;
        out[l] = ((2.0 * lf - 1.0) * x * out[l - 1] - (lf - 1.0) * out[l - 2]) / lf;
    }
}

/// Recurrence coefficients `a_l = (2l-1)/l`, `b_l = (l-1)/l` for [`LegendreTable::series`].
#[derive(Debug, Clone, Default)]
pub struct LegendreTable {
    a: Vec<f64>,
    b: Vec<f64>,
}

impl LegendreTable {
    /// Makes sure coefficients up to degree `n - 1` exist.
    pub fn ensure(&mut self, n: usize) {
        for l in self.a.len()..n {
            let lf = l as f64;
            self.a
                .push(if l == 0 { 0.0 } else { (2.0 * lf - 1.0) / lf });
            self.b.push(if l == 0 { 0.0 } else { (lf - 1.0) / lf });
        }
    }

    /// Writes `P_l(x)` for `l = 0..out.len()` (call [`ensure`](Self::ensure) first), without divisions.
    pub fn series(&self, x: f64, out: &mut [f64]) {
        if out.is_empty() {
            return;
        }
        out[0] = 1.0;
        if out.len() > 1 {
            out[1] = x;
        }
        let n = out.len();
        let (mut p0, mut p1) = (1.0, x);
        for ((o, &a), &b) in out[2.min(n)..]
            .iter_mut()
            .zip(&self.a[2.min(n)..n])
            .zip(&self.b[2.min(n)..n])
        {
            let p2 = a * x * p1 - b * p0;
            *o = p2;
            p0 = p1;
            p1 = p2;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn matches_closed_forms() {
        let mu: f64 = 0.3;
        let mut o = vec![0.0; 6];
        assoc_legendre(0, 5, mu, &mut o);
        assert!((o[2] - 0.5 * (3.0 * mu * mu - 1.0)).abs() < 1e-14);
        assoc_legendre(1, 5, mu, &mut o);
        // P_2^1 = 3 mu sqrt(1-mu^2) (magnitude); normalised by sqrt(1!/3!)
        let want = 3.0 * mu * (1.0 - mu * mu).sqrt() / 6f64.sqrt();
        assert!((o[2].abs() - want).abs() < 1e-14);
        assoc_legendre(2, 5, mu, &mut o);
        // P_2^2 = 3 (1 - mu^2); normalised by sqrt(0!/4!)
        assert!((o[2].abs() - 3.0 * (1.0 - mu * mu) / 24f64.sqrt()).abs() < 1e-14);
    }
    #[test]
    fn addition_theorem() {
        let (mu, mup, dphi) = (0.4f64, -0.7f64, 0.9f64);
        let ct = mu * mup + ((1.0 - mu * mu) * (1.0 - mup * mup)).sqrt() * dphi.cos();
        let lmax = 7;
        let mut p = vec![0.0; lmax + 1];
        legendre_series(ct, &mut p);
        let (mut a, mut b) = (vec![0.0; lmax + 1], vec![0.0; lmax + 1]);
        let mut sum = vec![0.0; lmax + 1];
        for m in 0..=lmax {
            assoc_legendre(m, lmax, mu, &mut a);
            assoc_legendre(m, lmax, mup, &mut b);
            for l in m..=lmax {
                sum[l] += if m == 0 { 1.0 } else { 2.0 } * a[l] * b[l] * (m as f64 * dphi).cos();
            }
        }
        for l in 0..=lmax {
            assert!((sum[l] - p[l]).abs() < 1e-13, "l={l}");
        }
    }
}
#[cfg(test)]
mod table_tests {
    use super::*;
    #[test]
    fn assoc_table_matches_recurrence() {
        let mut t = AssocLegendreTable::default();
        for m in [0usize, 1, 3, 7, 31] {
            t.set(m, 31);
            for &mu in &[-1.0, -0.6, 0.01, 0.5, 0.99, 1.0] {
                let (mut a, mut b) = (vec![0.0; 32], vec![0.0; 32]);
                t.eval(mu, &mut a);
                assoc_legendre(m, 31, mu, &mut b);
                for l in 0..32 {
                    assert!((a[l] - b[l]).abs() < 1e-14, "m={m} mu={mu} l={l}");
                }
            }
        }
    }
    #[test]
    fn table_matches_recurrence() {
        let mut t = LegendreTable::default();
        t.ensure(10);
        t.ensure(60);
        let (mut a, mut b) = (vec![0.0; 60], vec![0.0; 60]);
        t.series(0.37, &mut a);
        legendre_series(0.37, &mut b);
        for l in 0..60 {
            assert!((a[l] - b[l]).abs() < 1e-14, "l={l} {} {}", a[l], b[l]);
        }
    }
}
