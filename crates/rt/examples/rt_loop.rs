//! Profiling helper: repeated solves of the two-layer aerosol case.
use chimes_rt::{Layer, OutputMode, PhaseFunction, Problem, Solution, Solver};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let nstr: usize = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(16);
    let full = a.get(2).map(|s| s == "full").unwrap_or(false);
    let n: usize = a.get(3).and_then(|s| s.parse().ok()).unwrap_or(20000);
    // optional 4th argument: split the aerosol layer into this many sub-layers
    let nsub: usize = a.get(4).and_then(|s| s.parse().ok()).unwrap_or(1).max(1);
    let umu0 = 37.5f64.to_radians().cos();
    let mut layers = vec![Layer {
        dtau: 0.1,
        ssa: 1.0,
        phase: PhaseFunction::Rayleigh,
    }];
    for _ in 0..nsub {
        layers.push(Layer {
            dtau: 0.2 / nsub as f64,
            ssa: 0.9,
            phase: PhaseFunction::HenyeyGreenstein { g: 0.7 },
        });
    }
    let p = Problem {
        layers,
        nstr,
        nmom: Some(256),
        umu0,
        phi0_deg: 0.0,
        fbeam: 1.0,
        fisot: 0.0,
        albedo: 0.02,
        utau: vec![0.0, 0.05, 0.1, 0.2, 0.3],
        umu: if full {
            vec![-1.0, -umu0, -0.5, -0.2, 0.2, 0.5, umu0, 1.0]
        } else {
            vec![-1.0, 1.0]
        },
        phi_deg: if full {
            vec![0.0, 45.0, 90.0, 135.0, 180.0]
        } else {
            vec![0.0]
        },
        mode: if full {
            OutputMode::Full
        } else {
            OutputMode::FluxesAndAzimuthAveraged
        },
    };
    let mut s = Solver::new();
    let mut out = Solution::default();
    let t = std::time::Instant::now();
    for _ in 0..n {
        s.solve_into(&p, &mut out).unwrap();
    }
    println!(
        "{:.2} us per solve",
        t.elapsed().as_secs_f64() / n as f64 * 1e6
    );
}
