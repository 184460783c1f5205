//! Profiling helper for the symmetric eigen-solver: wall time per decomposition of the mode-0
//! eigenproblems `Lᵀ B L` of the two layers of `examples/rt_loop` (Rayleigh with ω = 1, and
//! Henyey–Greenstein g = 0.7 with ω = 0.9 after delta-M), one at a time and as a pair
//! ([`SymEigen::decompose_pair`]), with the largest residual and orthogonality error.
//!
//! `symeig_loop NSTR [REPEATS]`
use chimes_rt::legendre::assoc_legendre;
use chimes_rt::quadrature::double_gauss;
use chimes_rt::symeig::SymEigen;

/// `Lᵀ B L` of mode 0 for albedo `ssa` and moments `chi` (`A = L Lᵀ`, see `homogeneous`).
fn eigenproblem(nstr: usize, ssa: f64, chi: &[f64]) -> Vec<f64> {
    let nn = nstr / 2;
    let (mu, c) = double_gauss(nn);
    let mut lam = vec![0.0; nn * nstr];
    for i in 0..nn {
        assoc_legendre(0, nstr - 1, mu[i], &mut lam[i * nstr..(i + 1) * nstr]);
    }
    let s: Vec<f64> = (0..nn).map(|i| (c[i] / mu[i]).sqrt()).collect();
    // D(μ_i, ±μ_j) split by the parity of l: A from the odd, B from the even moments
    let part = |i: usize, j: usize, p: usize| -> f64 {
        (p..nstr)
            .step_by(2)
            .map(|l| {
                0.5 * ssa * (2 * l + 1) as f64 * chi[l] * lam[i * nstr + l] * lam[j * nstr + l]
            })
            .sum::<f64>()
    };
    let mat = |p: usize| -> Vec<f64> {
        let mut m = vec![0.0; nn * nn];
        for i in 0..nn {
            for j in 0..nn {
                m[i * nn + j] = -s[i] * s[j] * 2.0 * part(i, j, p);
            }
            m[i * nn + i] += 1.0 / mu[i];
        }
        m
    };
    let (a, b) = (mat(1), mat(0));
    // Cholesky A = L Lᵀ, then C = Lᵀ B L
    let mut l = vec![0.0; nn * nn];
    for j in 0..nn {
        let d = a[j * nn + j] - (0..j).map(|k| l[j * nn + k] * l[j * nn + k]).sum::<f64>();
        l[j * nn + j] = d.sqrt();
        for i in j + 1..nn {
            let v = a[i * nn + j] - (0..j).map(|k| l[i * nn + k] * l[j * nn + k]).sum::<f64>();
            l[i * nn + j] = v / l[j * nn + j];
        }
    }
    let mut cm = vec![0.0; nn * nn];
    for i in 0..nn {
        for j in 0..nn {
            cm[i * nn + j] = (0..nn)
                .flat_map(|k| (0..nn).map(move |q| (k, q)))
                .map(|(k, q)| l[k * nn + i] * b[k * nn + q] * l[q * nn + j])
                .sum();
        }
    }
    for i in 0..nn {
        for j in 0..i {
            cm[i * nn + j] = cm[j * nn + i];
        }
    }
    cm
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let nstr: usize = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(32);
    let reps: usize = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(20000);
    let nn = nstr / 2;
    let mut rayleigh = vec![0.0; nstr];
    rayleigh[0] = 1.0;
    if nstr > 2 {
        rayleigh[2] = 0.1;
    }
    // delta-M HG: chi' = (g^l - f) / (1 - f), ω' = (1 - f) ω / (1 - f ω), f = g^nstr
    let (g, w) = (0.7f64, 0.9);
    let f = g.powi(nstr as i32);
    let hg: Vec<f64> = (0..nstr)
        .map(|l| (g.powi(l as i32) - f) / (1.0 - f))
        .collect();
    let mats = [
        eigenproblem(nstr, 1.0, &rayleigh),
        eigenproblem(nstr, (1.0 - f) * w / (1.0 - f * w), &hg),
    ];
    let mut s = SymEigen::default();
    let (mut res, mut orth) = (0.0f64, 0.0f64);
    for m in &mats {
        s.decompose(m, nn).unwrap();
        let scale = m.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for j in 0..nn {
            let x = &s.vectors[j * nn..(j + 1) * nn];
            for i in 0..nn {
                let ax: f64 = (0..nn).map(|k| m[i * nn + k] * x[k]).sum();
                res = res.max((ax - s.values[j] * x[i]).abs() / scale);
            }
            for jj in 0..nn {
                let y = &s.vectors[jj * nn..(jj + 1) * nn];
                let dot: f64 = x.iter().zip(y).map(|(p, q)| p * q).sum();
                orth = orth.max((dot - if j == jj { 1.0 } else { 0.0 }).abs());
            }
        }
    }
    let t = std::time::Instant::now();
    for _ in 0..reps {
        for m in &mats {
            s.decompose(m, nn).unwrap();
        }
    }
    let single = t.elapsed().as_secs_f64() / (2 * reps) as f64 * 1e9;
    let mut s2 = SymEigen::default();
    let t = std::time::Instant::now();
    for _ in 0..reps {
        s.decompose_pair(&mut s2, &mats[0], &mats[1], nn).unwrap();
    }
    let pair = t.elapsed().as_secs_f64() / (2 * reps) as f64 * 1e9;
    println!(
        "n = {nn}: {single:.0} ns per decomposition alone, {pair:.0} ns in pairs; max residual \
         {res:.1e} ‖A‖, orthogonality {orth:.1e}"
    );
}
