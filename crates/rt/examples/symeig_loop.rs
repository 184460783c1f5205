//! Profiling helper: repeated symmetric eigen-decompositions of matrices read from a file, one per
//! line as `C n a00 a01 ...` (row-major), with the largest residual and orthogonality error.
use chimes_rt::symeig::SymEigen;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let path = a.get(1).expect("usage: symeig_loop FILE [REPEATS] [LINES]");
    let reps: usize = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(10000);
    let lines: usize = a.get(3).and_then(|s| s.parse().ok()).unwrap_or(usize::MAX);
    let text = std::fs::read_to_string(path).expect("read");
    let mats: Vec<(usize, Vec<f64>)> = text
        .lines()
        .take(lines)
        .map(|l| {
            let mut it = l.split_whitespace().skip(1);
            let n: usize = it.next().unwrap().parse().unwrap();
            (n, it.map(|v| v.parse().unwrap()).collect())
        })
        .collect();
    let mut s = SymEigen::default();
    let (mut res, mut orth) = (0.0f64, 0.0f64);
    for (n, m) in &mats {
        let n = *n;
        s.decompose(m, n).unwrap();
        let scale = m.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for j in 0..n {
            let x = &s.vectors[j * n..(j + 1) * n];
            for i in 0..n {
                let ax: f64 = (0..n).map(|k| m[i * n + k] * x[k]).sum();
                res = res.max((ax - s.values[j] * x[i]).abs() / scale);
            }
            for jj in 0..n {
                let y = &s.vectors[jj * n..(jj + 1) * n];
                let dot: f64 = x.iter().zip(y).map(|(p, q)| p * q).sum();
                orth = orth.max((dot - if j == jj { 1.0 } else { 0.0 }).abs());
            }
        }
    }
    // optional 4th argument `pair`: consecutive matrices decomposed as pairs (SymEigen::decompose_pair)
    let pair = a.get(4).is_some_and(|s| s == "pair");
    let mut s2 = SymEigen::default();
    if pair {
        let mut single = SymEigen::default();
        for ab in mats.chunks_exact(2) {
            s.decompose_pair(&mut s2, &ab[0].1, &ab[1].1, ab[0].0)
                .unwrap();
            for (x, (n, m)) in [&s, &s2].into_iter().zip(ab) {
                single.decompose(m, *n).unwrap();
                assert_eq!(x.values, single.values);
                assert_eq!(x.vectors, single.vectors);
            }
        }
    }
    let t = std::time::Instant::now();
    for _ in 0..reps {
        if pair {
            for ab in mats.chunks_exact(2) {
                s.decompose_pair(&mut s2, &ab[0].1, &ab[1].1, ab[0].0)
                    .unwrap();
            }
        } else {
            for (n, m) in &mats {
                s.decompose(m, *n).unwrap();
            }
        }
    }
    let ns = t.elapsed().as_secs_f64() / (reps * mats.len()) as f64 * 1e9;
    println!(
        "{} matrices n={}: {ns:.0} ns per decomposition; max residual {res:.1e}‖A‖, orthogonality {orth:.1e}",
        mats.len(),
        mats[0].0
    );
}
