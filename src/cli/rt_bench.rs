//! `chimes rt bench` / `chimes bench rt`: speed against error of the plane-parallel solver for the
//! project's two-layer aerosol and thin-cloud cases, 4..32 streams, against a 64-stream reference, with
//! the same problems timed with cdisort (PyPI `nanodisort`, GPL, run as a separate Python process through
//! `notebooks/nanodisort_driver.py`; never linked) in the same run.
use chimes_rt::json::{LayerJson, PhaseJson, ProblemJson};
use chimes_rt::{OutputMode, Problem, Solution, Solver};
use std::io::Write;
use std::process::{Command, Stdio};
use std::time::Instant;

/// Arguments of the benchmark.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Python interpreter with `nanodisort` (default: `.venv/bin/python` if present, else `python3`).
    #[arg(long)]
    pub python: Option<String>,
    /// Minimum wall time spent timing each configuration, seconds.
    #[arg(long, default_value_t = 0.2)]
    pub min_time_s: f64,
}

const STREAMS: [usize; 4] = [4, 8, 16, 32];
const REF_STREAMS: usize = 64;

fn case(name: &str) -> ProblemJson {
    let layer = |dtau: f64, ssa: f64, kind: &str, g: Option<f64>| LayerJson {
        dtau,
        ssa,
        phase: PhaseJson {
            kind: kind.into(),
            g,
            moments: None,
        },
    };
    let umu0 = 37.5f64.to_radians().cos();
    let (layers, utau) = match name {
        "aerosol" => (
            vec![
                layer(0.1, 1.0, "rayleigh", None),
                layer(0.2, 0.9, "hg", Some(0.7)),
            ],
            vec![0.0, 0.05, 0.1, 0.2, 0.3],
        ),
        _ => (
            vec![
                layer(0.05, 1.0, "rayleigh", None),
                layer(1.0, 0.999999, "hg", Some(0.85)),
            ],
            vec![0.0, 0.05, 0.55, 1.05],
        ),
    };
    ProblemJson {
        layers,
        nstr: 16,
        nmom: Some(256),
        umu0,
        phi0: 0.0,
        fbeam: 1.0,
        fisot: 0.0,
        albedo: 0.02,
        utau,
        umu: vec![-1.0, -umu0, -0.5, -0.2, 0.2, 0.5, umu0, 1.0],
        phi: vec![0.0, 45.0, 90.0, 135.0, 180.0],
        mode: None,
        accur: None,
        intensity_correction: None,
        old_intensity_correction: None,
    }
}

fn nadir(mut p: ProblemJson) -> ProblemJson {
    p.umu = vec![-1.0, 1.0];
    p.phi = vec![0.0];
    p.mode = Some("azimuth_averaged".into());
    p
}

fn with_streams(mut p: ProblemJson, n: usize) -> ProblemJson {
    p.nstr = n;
    p
}

/// Worst relative error of fluxes (denominator at least 1 % of the incident flux, so that the exact
/// zero of the diffuse downward flux at the top does not turn round-off into error) and radiances
/// (denominator at least 1e-4 of incident/π) against a reference.
fn errors(s: &Solution, r: &Solution, incident: f64) -> (f64, f64) {
    let mut ef: f64 = 0.0;
    for (a, b) in [(&s.rfldn, &r.rfldn), (&s.flup, &r.flup)] {
        for (x, y) in a.iter().zip(b.iter()) {
            ef = ef.max((x - y).abs() / y.abs().max(1e-2 * incident));
        }
    }
    let mut er: f64 = 0.0;
    let floor = 1e-4 * incident / std::f64::consts::PI;
    for (a, b) in s.uu.iter().zip(&r.uu) {
        for (x, y) in a.iter().zip(b) {
            for (u, v) in x.iter().zip(y) {
                er = er.max((u - v).abs() / v.abs().max(floor));
            }
        }
    }
    (ef, er)
}

/// Shortest wall time of one solve over at least 20 repeats and `min_time_s` (the minimum rejects the
/// solves preempted on the shared machine, as the Python side does for cdisort).
fn time_ours(p: &Problem, min_time_s: f64) -> anyhow::Result<(f64, Solution)> {
    let mut solver = Solver::new();
    let mut out = Solution::default();
    solver.solve_into(p, &mut out)?;
    let mut times = Vec::new();
    let t0 = Instant::now();
    while times.len() < 20 || t0.elapsed().as_secs_f64() < min_time_s {
        let t = Instant::now();
        solver.solve_into(p, &mut out)?;
        times.push(t.elapsed().as_secs_f64());
    }
    Ok((times.iter().copied().fold(f64::INFINITY, f64::min), out))
}

fn solution_from_json(v: &serde_json::Value) -> Option<Solution> {
    let arr = |k: &str| -> Option<Vec<f64>> {
        v.get(k)?.as_array()?.iter().map(|x| x.as_f64()).collect()
    };
    let uu: Option<Vec<Vec<Vec<f64>>>> = v.get("uu")?.as_array().map(|a| {
        a.iter()
            .map(|r| {
                r.as_array()
                    .map(|c| {
                        c.iter()
                            .map(|x| {
                                x.as_array()
                                    .map(|y| y.iter().filter_map(|z| z.as_f64()).collect())
                                    .unwrap_or_default()
                            })
                            .collect()
                    })
                    .unwrap_or_default()
            })
            .collect()
    });
    Some(Solution {
        rfldir: arr("rfldir")?,
        rfldn: arr("rfldn")?,
        flup: arr("flup")?,
        uavg: arr("uavg")?,
        uu: uu?,
    })
}

/// Time per solve and (flux, radiance) errors of one configuration.
#[derive(Debug, Clone, Copy)]
struct Run {
    nadir: (f64, (f64, f64)),
    full: (f64, (f64, f64)),
}

/// Errors within this factor count as equal (the two codes agree to about the printed digits).
const EQUAL_ERROR_SLACK: f64 = 1.01;

/// The equal-error partner of our run `ours` (time, (flux err, radiance err)) among cdisort's runs:
/// the fastest cdisort run whose errors are both no larger than ours (within [`EQUAL_ERROR_SLACK`]),
/// i.e. the cheapest way cdisort reaches at least our accuracy; `None` if no run does.
fn equal_error(
    theirs: impl Iterator<Item = (f64, (f64, f64))>,
    ours: (f64, (f64, f64)),
) -> Option<(f64, (f64, f64))> {
    let (_, (ef, er)) = ours;
    theirs
        .filter(|&(_, (cf, cr))| cf <= ef * EQUAL_ERROR_SLACK && cr <= er * EQUAL_ERROR_SLACK)
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// Runs cdisort on `problems`; `None` (with the reason printed) if it cannot be run.
/// Each problem is timed by the same rule as ours (at least 20 repeats and `min_time_s`).
fn run_cdisort(
    python: &str,
    problems: &[ProblemJson],
    min_time_s: f64,
) -> Option<Vec<(f64, Solution)>> {
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/notebooks/nanodisort_driver.py"
    );
    let mut child = match Command::new(python)
        .arg(script)
        .args(["--time", "20", &min_time_s.to_string()])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
    {
        Ok(c) => c,
        Err(e) => {
            println!("cdisort baseline skipped: cannot run {python}: {e}");
            return None;
        }
    };
    let input = serde_json::to_vec(problems).ok()?;
    child.stdin.take()?.write_all(&input).ok()?;
    let out = child.wait_with_output().ok()?;
    let v: serde_json::Value = match serde_json::from_slice(&out.stdout) {
        Ok(v) => v,
        Err(_) => {
            println!(
                "cdisort baseline skipped: {}",
                String::from_utf8_lossy(&out.stderr)
                    .lines()
                    .last()
                    .unwrap_or("")
            );
            return None;
        }
    };
    if let Some(e) = v.get("error") {
        println!("cdisort baseline skipped: {e}");
        return None;
    }
    v.as_array()?
        .iter()
        .map(|r| Some((r.get("time_s")?.as_f64()?, solution_from_json(r)?)))
        .collect()
}

/// Run the benchmark and print the table.
pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    let python = args.python.clone().unwrap_or_else(|| {
        let venv = concat!(env!("CARGO_MANIFEST_DIR"), "/.venv/bin/python");
        if std::path::Path::new(venv).exists() {
            venv.to_string()
        } else {
            "python3".to_string()
        }
    });
    println!(
        "chimes-rt vs cdisort 2.1.3 (nanodisort); errors against chimes-rt at {REF_STREAMS} streams;"
    );
    println!(
        "'nadir' = fluxes + radiance at umu = ±1 (m = 0 only), 'full' = 8 umu x 5 phi x all levels;"
    );
    println!("times: minimum over repeated solves (each: >= 20 solves and --min-time-s);");
    println!(
        "ratio = cdisort / chimes-rt at the same streams; eq-err = the fastest cdisort run whose flux and"
    );
    println!(
        "radiance errors are both <= ours (x{EQUAL_ERROR_SLACK}) over our time: cdisort's cheapest way to our accuracy\n"
    );
    for name in ["aerosol", "cloud"] {
        let base = case(name);
        let incident = base.umu0 * base.fbeam;
        let ref_full =
            Solver::new().solve(&with_streams(base.clone(), REF_STREAMS).to_problem()?)?;
        let ref_nadir =
            Solver::new().solve(&nadir(with_streams(base.clone(), REF_STREAMS)).to_problem()?)?;
        let mut cd_problems = Vec::new();
        for &n in &STREAMS {
            cd_problems.push(nadir(with_streams(base.clone(), n)));
            cd_problems.push(with_streams(base.clone(), n));
        }
        let cd = run_cdisort(&python, &cd_problems, args.min_time_s);
        println!(
            "case: {}",
            if name == "aerosol" {
                "Rayleigh 0.1 over aerosol HG g=0.7 ssa=0.9 tau=0.2, albedo 0.02"
            } else {
                "Rayleigh 0.05 over cloud HG g=0.85 ssa=0.999999 tau=1, albedo 0.02"
            }
        );
        println!(
            "{:>5} | {:>10} {:>9} {:>9} {:>10} {:>7} {:>7} | {:>10} {:>9} {:>10} {:>7} {:>7}",
            "nstr",
            "nadir us",
            "flux err",
            "rad err",
            "cdisort us",
            "ratio",
            "eq-err",
            "full us",
            "rad err",
            "cdisort us",
            "ratio",
            "eq-err"
        );
        let mut ours = Vec::new();
        for &n in &STREAMS {
            let pn = nadir(with_streams(base.clone(), n)).to_problem()?;
            let pf = with_streams(base.clone(), n).to_problem()?;
            debug_assert_eq!(pn.mode, OutputMode::FluxesAndAzimuthAveraged);
            let (tn, sn) = time_ours(&pn, args.min_time_s)?;
            let (tf, sf) = time_ours(&pf, args.min_time_s)?;
            ours.push(Run {
                nadir: (tn, errors(&sn, &ref_nadir, incident)),
                full: (tf, errors(&sf, &ref_full, incident)),
            });
        }
        let theirs: Option<Vec<Run>> = cd.as_ref().map(|v| {
            (0..STREAMS.len())
                .map(|i| Run {
                    nadir: (v[2 * i].0, errors(&v[2 * i].1, &ref_nadir, incident)),
                    full: (v[2 * i + 1].0, errors(&v[2 * i + 1].1, &ref_full, incident)),
                })
                .collect()
        });
        let fmt_ratio = |r: Option<f64>| r.map_or("-".to_string(), |r| format!("{r:.1}x"));
        for (i, &n) in STREAMS.iter().enumerate() {
            let o = &ours[i];
            let (tn, (efn, ern)) = o.nadir;
            let (tf, (_, erf)) = o.full;
            let cdn = theirs.as_ref().map(|t| t[i].nadir);
            let cdf = theirs.as_ref().map(|t| t[i].full);
            let us = |t: Option<(f64, (f64, f64))>| {
                t.map_or("-".into(), |t| format!("{:.1}", t.0 * 1e6))
            };
            let eq_n = theirs
                .as_ref()
                .and_then(|t| equal_error(t.iter().map(|r| r.nadir), o.nadir))
                .map(|(tc, _)| tc / tn);
            let eq_f = theirs
                .as_ref()
                .and_then(|t| equal_error(t.iter().map(|r| r.full), o.full))
                .map(|(tc, _)| tc / tf);
            println!(
                "{n:>5} | {:>10.1} {efn:>9.1e} {ern:>9.1e} {:>10} {:>7} {:>7} | {:>10.1} {erf:>9.1e} {:>10} {:>7} {:>7}",
                tn * 1e6,
                us(cdn),
                fmt_ratio(cdn.map(|c| c.0 / tn)),
                fmt_ratio(eq_n),
                tf * 1e6,
                us(cdf),
                fmt_ratio(cdf.map(|c| c.0 / tf)),
                fmt_ratio(eq_f),
            );
            if let (Some((_, (cfe, cre))), Some((_, (_, cfre)))) = (cdn, cdf) {
                println!(
                    "      | cdisort errors: nadir flux {cfe:.1e} rad {cre:.1e}; full rad {cfre:.1e}"
                );
            }
        }
        println!();
    }
    Ok(())
}
