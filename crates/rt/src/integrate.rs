//! Closed-form integrals of the layer source function along a user direction (DISORT's
//! "intensities at user angles by integrating the source function", STWJ eq. 16), written with one
//! stable primitive, [`edr`], so that no exponential grows and `k μ = 1` or `|μ| = μ0` need no branch.

/// `(e^{-x} - e^{-y}) / (y - x)` for `x, y >= 0`, with its limit `e^{-x}` as `y → x`.
#[inline]
pub fn edr(x: f64, y: f64) -> f64 {
    let (lo, d) = if y >= x { (x, y - x) } else { (y, x - y) };
    let e = (-lo).exp();
    if d < 1e-9 {
        e * (1.0 - 0.5 * d)
    } else {
        e * (-(-d).exp_m1()) / d
    }
}

/// Time dependence of one term of the solution inside a layer `[a, b]` (scaled optical depth).
#[derive(Debug, Clone, Copy)]
pub enum Term {
    /// `e^{-k (t - a)}`.
    ExpTop(f64),
    /// `e^{-k (b - t)}`.
    ExpBot(f64),
    /// `e^{-t / μ0}` (absolute depth).
    Beam(f64),
    /// `1`.
    Const,
    /// `t - a`.
    Lin,
}

/// `∫_s^e T(t) e^{-(t - s)/μ} dt / μ` for an upward direction `μ > 0` (the radiance at `s` from the segment).
#[inline]
pub fn up(term: Term, a: f64, b: f64, s: f64, e: f64, mu: f64) -> f64 {
    let dl = e - s;
    if dl <= 0.0 {
        return 0.0;
    }
    let r = dl / mu;
    match term {
        Term::ExpTop(k) => r * edr(k * (s - a), k * (s - a) + k * dl + r),
        Term::ExpBot(k) => r * edr(k * (b - e) + r, k * (b - s)),
        Term::Beam(mu0) => r * edr(s / mu0, s / mu0 + dl / mu0 + r),
        Term::Const => -(-r).exp_m1(),
        Term::Lin => {
            let om = -(-r).exp_m1();
            (s - a) * om + mu * om - dl * (-r).exp()
        }
    }
}

/// `∫_s^e T(t) e^{-(e - t)/ν} dt / ν` for a downward direction with `ν = -μ > 0` (the radiance at `e`).
#[inline]
pub fn down(term: Term, a: f64, b: f64, s: f64, e: f64, nu: f64) -> f64 {
    let dl = e - s;
    if dl <= 0.0 {
        return 0.0;
    }
    let r = dl / nu;
    match term {
        Term::ExpTop(k) => r * edr(k * (s - a) + r, k * (e - a)),
        Term::ExpBot(k) => r * edr(k * (b - e), k * (b - e) + k * dl + r),
        Term::Beam(mu0) => r * edr(s / mu0 + r, e / mu0),
        Term::Const => -(-r).exp_m1(),
        Term::Lin => {
            let om = -(-r).exp_m1();
            (e - a) * om - (nu * om - dl * (-r).exp())
        }
    }
}

/// Below this `|y - x|` [`edr_pre`] falls back to `expm1`; above it the difference of the precomputed
/// exponentials loses at most `ε / (1 - e^{-0.1}) ≈ 10 ε` to cancellation.
const EDR_DIFF_MIN: f64 = 0.1;

/// `(1 - e^{-a}) / a` for `0 <= a <= EDR_DIFF_MIN` by its Taylor series `Σ (-a)^n / (n+1)!` to
/// `n = 11` (omitted tail below `0.1^12 / 13! ≈ 2e-22`), in Horner form: no `expm1` call or
/// division, to round-off.
#[inline]
pub fn one_minus_exp_over(a: f64) -> f64 {
    const C: [f64; 12] = [
        1.0,
        -1.0 / 2.0,
        1.0 / 6.0,
        -1.0 / 24.0,
        1.0 / 120.0,
        -1.0 / 720.0,
        1.0 / 5040.0,
        -1.0 / 40320.0,
        1.0 / 362880.0,
        -1.0 / 3628800.0,
        1.0 / 39916800.0,
        -1.0 / 479001600.0,
    ];
    let mut v = C[11];
    for c in C[..11].iter().rev() {
        v = v * a + c;
    }
    v
}

/// [`edr`]`(x, y)` from precomputed `ex = e^{-x}`, `ey = e^{-y}`: no transcendental call (a short
/// series when `|y - x| ≤ EDR_DIFF_MIN`, where the difference would cancel).
#[inline]
pub fn edr_pre(x: f64, y: f64, ex: f64, ey: f64) -> f64 {
    let d = y - x;
    if d.abs() > EDR_DIFF_MIN {
        (ex - ey) / d
    } else {
        let (e_lo, ad) = if d >= 0.0 { (ex, d) } else { (ey, -d) };
        e_lo * one_minus_exp_over(ad)
    }
}

/// One integration segment of a layer `[a, b]` whose exponentials are shared by every user direction:
/// `[t, b]` for upward directions (radiance at `t`) or `[a, t]` for downward ones (radiance at `t`).
#[derive(Debug, Clone, Copy)]
pub struct Segment<'a> {
    /// Length `dl` of the segment (scaled optical depth).
    pub dl: f64,
    /// `t - a`: depth of the evaluation point below the layer top.
    pub t_from_top: f64,
    /// `e^{-k_j dl}`.
    pub e_dl: &'a [f64],
    /// Upward: `e^{-k_j (t - a)}` (the top columns at the segment start); downward: `e^{-k_j (b - t)}`
    /// (the bottom columns at the segment end). `None` when the segment is the whole layer (all 1).
    pub e_far: Option<&'a [f64]>,
    /// `e^{-s/μ0}` at the segment start `s`, and `e^{-dl/μ0}`.
    pub beam_s: f64,
    pub beam_dl: f64,
}

/// Source amplitudes of one layer for one user direction: `Σ_j top_j e^{-k_j(t-a)} + bot_j e^{-k_j(b-t)}
/// + beam e^{-t/μ0}`; with `conservative = Some(h)` pair 0 is `top_0 · 1 + bot_0 · (t - a) + h · 1`.
#[derive(Debug, Clone, Copy)]
pub struct LayerSource<'a> {
    pub k: &'a [f64],
    pub top: &'a [f64],
    pub bot: &'a [f64],
    pub beam: f64,
    pub mu0: f64,
    pub conservative: Option<f64>,
}

/// Radiance contributed by the source of `src` along `seg` in direction `mu` (`> 0` upward, the
/// integrals [`up`]/[`down`] of every term), and the transmission `e^{-dl/|mu|}` of the segment.
pub fn segment_source(src: &LayerSource, seg: &Segment, mu: f64) -> (f64, f64) {
    let dl = seg.dl;
    if dl <= 0.0 {
        return (0.0, 1.0);
    }
    let nu = mu.abs();
    let r = dl / nu;
    let er = (-r).exp();
    let upward = mu > 0.0;
    let mut acc = if src.beam != 0.0 {
        let y0 = dl / src.mu0;
        let e = if upward {
            edr_pre(0.0, y0 + r, 1.0, seg.beam_dl * er)
        } else {
            edr_pre(r, y0, er, seg.beam_dl)
        };
        src.beam * r * seg.beam_s * e
    } else {
        0.0
    };
    let j0 = match src.conservative {
        Some(h) => {
            let om = if r > EDR_DIFF_MIN {
                1.0 - er
            } else {
                r * one_minus_exp_over(r)
            };
            let lin = if upward {
                seg.t_from_top * om + nu * om - dl * er
            } else {
                seg.t_from_top * om - (nu * om - dl * er)
            };
            acc += (src.top[0] + h) * om + src.bot[0] * lin;
            1
        }
        None => 0,
    };
    for j in j0..src.k.len() {
        let k = src.k[j];
        let (at, ab) = (src.top[j], src.bot[j]);
        let kd = k * dl;
        let ed = seg.e_dl[j];
        let far = seg.e_far.map_or(1.0, |f| f[j]);
        // the column decaying along the direction, and the one growing towards the evaluation point
        let along = r * edr_pre(0.0, kd + r, 1.0, ed * er);
        let against = r * edr_pre(r, kd, er, ed);
        if upward {
            acc += at * far * along + ab * against;
        } else {
            acc += at * against + ab * far * along;
        }
    }
    (acc, er)
}

#[cfg(test)]
mod tests {
    use super::*;
    fn numeric(f: impl Fn(f64) -> f64, s: f64, e: f64) -> f64 {
        // composite Simpson
        let n = 20000;
        let h = (e - s) / n as f64;
        let mut acc = f(s) + f(e);
        for i in 1..n {
            acc += f(s + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        acc * h / 3.0
    }
    #[test]
    fn series_matches_expm1() {
        for i in 0..=1000 {
            let a = EDR_DIFF_MIN * i as f64 / 1000.0;
            let want = if a == 0.0 { 1.0 } else { -(-a).exp_m1() / a };
            let got = one_minus_exp_over(a);
            assert!(
                (got - want).abs() <= 2.0 * f64::EPSILON * want,
                "a={a}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn closed_forms_match_quadrature() {
        let (a, b, s, e) = (0.3, 1.7, 0.5, 1.4);
        for &mu in &[0.2, 0.5, 1.0 / 2.0] {
            for term in [
                Term::ExpTop(2.0),
                Term::ExpBot(2.0),
                Term::Beam(0.5),
                Term::Const,
                Term::Lin,
                Term::ExpTop(1.0 / mu),
            ] {
                let tf = |t: f64| match term {
                    Term::ExpTop(k) => (-k * (t - a)).exp(),
                    Term::ExpBot(k) => (-k * (b - t)).exp(),
                    Term::Beam(m0) => (-t / m0).exp(),
                    Term::Const => 1.0,
                    Term::Lin => t - a,
                };
                let nu_up = numeric(|t| tf(t) * (-(t - s) / mu).exp() / mu, s, e);
                let nu_dn = numeric(|t| tf(t) * (-(e - t) / mu).exp() / mu, s, e);
                assert!(
                    (up(term, a, b, s, e, mu) - nu_up).abs() < 1e-10,
                    "{term:?} up"
                );
                assert!(
                    (down(term, a, b, s, e, mu) - nu_dn).abs() < 1e-10,
                    "{term:?} down"
                );
            }
        }
    }

    #[test]
    fn segment_source_matches_term_integrals() {
        // thick, thin, resonant (k μ = 1, μ = μ0) and conservative cases against up/down
        let ks = [0.0, 0.7, 2.0, 1.0 / 0.4, 30.0];
        let (top, bot) = ([0.3, -1.2, 0.8, 2.0, 0.5], [1.1, 0.4, -0.6, 0.9, -2.0]);
        for &(a, b, t) in &[
            (0.3, 1.7, 0.9),
            (0.0, 1e-7, 4e-8),
            (2.0, 40.0, 10.0),
            (0.5, 0.5, 0.5),
        ] {
            for &mu0 in &[0.4, 0.73] {
                for &mu in &[0.4f64, -0.4, 1.0, -1.0, 0.05, -0.73] {
                    for cons in [None, Some(0.37)] {
                        let src = LayerSource {
                            k: &ks,
                            top: &top,
                            bot: &bot,
                            beam: 0.8,
                            mu0,
                            conservative: cons,
                        };
                        let (s, e) = if mu > 0.0 { (t, b) } else { (a, t) };
                        let dl: f64 = e - s;
                        let e_dl: Vec<f64> = ks.iter().map(|k| (-k * dl).exp()).collect();
                        let e_far: Vec<f64> = ks
                            .iter()
                            .map(|k| {
                                if mu > 0.0 {
                                    (-k * (t - a)).exp()
                                } else {
                                    (-k * (b - t)).exp()
                                }
                            })
                            .collect();
                        let seg = Segment {
                            dl,
                            t_from_top: t - a,
                            e_dl: &e_dl,
                            e_far: Some(&e_far),
                            beam_s: (-s / mu0).exp(),
                            beam_dl: (-dl / mu0).exp(),
                        };
                        let (got, tr) = segment_source(&src, &seg, mu);
                        let f = |term: Term| {
                            if mu > 0.0 {
                                up(term, a, b, s, e, mu)
                            } else {
                                down(term, a, b, s, e, -mu)
                            }
                        };
                        let mut want = 0.8 * f(Term::Beam(mu0));
                        for j in 0..ks.len() {
                            if j == 0 && cons.is_some() {
                                want += (top[0] + 0.37) * f(Term::Const) + bot[0] * f(Term::Lin);
                            } else {
                                want += top[j] * f(Term::ExpTop(ks[j]))
                                    + bot[j] * f(Term::ExpBot(ks[j]));
                            }
                        }
                        let scale = 1.0 + want.abs();
                        assert!(
                            (got - want).abs() < 1e-13 * scale,
                            "a={a} b={b} t={t} mu={mu} mu0={mu0} cons={cons:?}: {got} vs {want}"
                        );
                        if dl > 0.0 {
                            assert!((tr - (-dl / mu.abs()).exp()).abs() < 1e-15);
                        }
                    }
                }
            }
        }
    }
}
