//! Solvers for [`FitProblem`], built on argmin 0.11 where it has the method and with the small missing
//! pieces on top: bounds (Nelder–Mead: +∞ outside the box; L-BFGS: sigmoid reparameterisation;
//! particle swarm: argmin's own box), a projected Levenberg–Marquardt on the residuals (argmin has none),
//! the paper's exhaustive grid (section 3.2, figure 7) as the baseline, multi-start and global-then-local.
use super::identifiability::fd_jacobian;
use super::problem::FitProblem;
use crate::error::{ChimesError, Result};
use argmin::core::{CostFunction, Executor, Gradient, State, TerminationReason, TerminationStatus};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use argmin::solver::quasinewton::LBFGS;
use indicatif::{ProgressBar, ProgressStyle};
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Optimisation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// argmin Nelder–Mead, +∞ outside the box, irregular simplex, restarted from the best vertex.
    #[default]
    NelderMead,
    /// argmin particle swarm inside the box (seeded).
    ParticleSwarm,
    /// argmin L-BFGS (More–Thuente) on sigmoid-mapped parameters with central finite-difference gradients.
    Lbfgs,
    /// Projected Levenberg–Marquardt (damped Gauss–Newton) on the χ² residuals, FD Jacobian.
    #[serde(alias = "levenberg-marquardt", alias = "least-squares")]
    GaussNewton,
    /// Exhaustive grid (the paper's search; default lists Cw 0.01:0.01:0.25 g/m³, R 0.001:0.005:0.040 km).
    Grid,
    /// Particle swarm, then Nelder–Mead polish from the swarm's best.
    GlobalLocal,
}

impl Method {
    /// Name as written in the scenario.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::NelderMead => "nelder-mead",
            Self::ParticleSwarm => "particle-swarm",
            Self::Lbfgs => "lbfgs",
            Self::GaussNewton => "gauss-newton",
            Self::Grid => "grid",
            Self::GlobalLocal => "global-local",
        }
    }
    /// All methods, for benchmarks and tests.
    pub const ALL: [Method; 6] = [
        Self::Grid,
        Self::NelderMead,
        Self::ParticleSwarm,
        Self::Lbfgs,
        Self::GaussNewton,
        Self::GlobalLocal,
    ];
}

/// Values of one grid axis: an explicit list, or start:step:end (inclusive, as the paper's lists).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum GridAxis {
    /// Explicit values.
    Values(Vec<f64>),
    /// Regular list start, start+step, … ≤ end.
    Range {
        /// First value.
        start: f64,
        /// Increment.
        step: f64,
        /// Last value (inclusive when on the lattice).
        end: f64,
    },
}

impl GridAxis {
    /// The values of the axis.
    pub fn values(&self, name: &str) -> Result<Vec<f64>> {
        match self {
            Self::Values(v) if !v.is_empty() && v.iter().all(|x| x.is_finite()) => Ok(v.clone()),
            Self::Values(_) => Err(ChimesError::invalid(
                format!("solver.grid.{name}"),
                "needs finite values",
            )),
            Self::Range { start, step, end } => {
                if !(step.is_finite() && *step > 0.0 && end >= start) {
                    return Err(ChimesError::invalid(
                        format!("solver.grid.{name}"),
                        "needs step > 0 and end ≥ start",
                    ));
                }
                let n = ((end - start) / step + 1e-9).floor() as usize + 1;
                Ok((0..n).map(|i| start + i as f64 * step).collect())
            }
        }
    }
}

fn default_max_iters() -> u64 {
    500
}
fn default_tolerance() -> f64 {
    1e-10
}
fn default_multistart() -> usize {
    1
}
fn default_particles() -> usize {
    24
}
fn default_swarm_iters() -> u64 {
    40
}
fn default_grid_points() -> usize {
    10
}

/// Solver settings (the scenario's `[solver]` section).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverConfig {
    /// Method.
    #[serde(default)]
    pub method: Method,
    /// Iteration limit of local solvers.
    #[serde(default = "default_max_iters")]
    pub max_iters: u64,
    /// Convergence tolerance (NM: std of simplex costs relative to the objective; L-BFGS: cost change; LM: relative χ² change).
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Number of local starts (the scenario start + seeded uniform points in the box).
    #[serde(default = "default_multistart")]
    pub multistart: usize,
    /// Seed of every random choice (multi-start points, swarm).
    #[serde(default)]
    pub seed: u64,
    /// Swarm size.
    #[serde(default = "default_particles")]
    pub particles: usize,
    /// Swarm iterations.
    #[serde(default = "default_swarm_iters")]
    pub swarm_iters: u64,
    /// Grid axes by parameter name; parameters without one get the paper's list (Cw, R) or
    /// `grid_points` values spread over the bounds.
    #[serde(default)]
    pub grid: BTreeMap<String, GridAxis>,
    /// Points per axis for parameters without a grid axis.
    #[serde(default = "default_grid_points")]
    pub grid_points: usize,
}

impl Default for SolverConfig {
    fn default() -> Self {
        Self {
            method: Method::default(),
            max_iters: default_max_iters(),
            tolerance: default_tolerance(),
            multistart: default_multistart(),
            seed: 0,
            particles: default_particles(),
            swarm_iters: default_swarm_iters(),
            grid: BTreeMap::new(),
            grid_points: default_grid_points(),
        }
    }
}

impl SolverConfig {
    /// Default settings for `method`.
    pub fn with_method(method: Method) -> Self {
        Self {
            method,
            ..Self::default()
        }
    }
}

/// One objective evaluation in the convergence trace.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TracePoint {
    /// 1-based evaluation number.
    pub evaluation: usize,
    /// Objective at this evaluation.
    pub objective: f64,
    /// Best objective so far.
    pub best: f64,
}

/// Result of [`run_fit`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitResult {
    /// Method name.
    pub solver: String,
    /// Dotted names of the parameters.
    pub names: Vec<String>,
    /// Best parameters found.
    pub parameters: Vec<f64>,
    /// Configured objective at the best parameters.
    pub objective: f64,
    /// Objective evaluations (finite-difference evaluations included).
    pub evaluations: usize,
    /// Wall time of the search, s.
    pub wall_time_s: f64,
    /// True if the solver met its convergence criterion (the grid always "converges").
    pub converged: bool,
    /// Why the solver stopped.
    pub reason: String,
    /// Start point(s) of local solvers.
    pub starts: Vec<Vec<f64>>,
    /// Every evaluation, in order.
    pub trace: Vec<TracePoint>,
}

/// Counts evaluations, keeps the trace and the best point, drives the progress bar.
struct Evaluator<'a> {
    problem: &'a FitProblem,
    count: AtomicUsize,
    trace: Mutex<(Vec<TracePoint>, f64, Vec<f64>)>,
    bar: ProgressBar,
}

impl<'a> Evaluator<'a> {
    fn new(problem: &'a FitProblem, progress: bool, length: Option<u64>) -> Self {
        let bar = if progress {
            let b = match length {
                Some(n) => ProgressBar::new(n),
                None => ProgressBar::new_spinner(),
            };
            let template = if length.is_some() {
                "{spinner} {elapsed_precise} [{bar:30}] {pos}/{len} evaluations, best {msg}"
            } else {
                "{spinner} {elapsed_precise} {pos} evaluations, best {msg}"
            };
            if let Ok(style) = ProgressStyle::with_template(template) {
                b.set_style(style);
            }
            b
        } else {
            ProgressBar::hidden()
        };
        Self {
            problem,
            count: AtomicUsize::new(0),
            trace: Mutex::new((Vec::new(), f64::INFINITY, Vec::new())),
            bar,
        }
    }

    fn eval(&self, p: &[f64]) -> Result<f64> {
        let v = self.problem.objective(p)?;
        self.record(p, v)?;
        Ok(v)
    }

    /// Residuals (one model evaluation), recording the objective computed from the same radiance.
    fn residuals(&self, p: &[f64]) -> Result<Vec<f64>> {
        let mut r = Vec::with_capacity(self.problem.n_residuals());
        let v = self.problem.residuals_and_objective(p, &mut r)?;
        self.record(p, v)?;
        Ok(r)
    }

    fn record(&self, p: &[f64], v: f64) -> Result<()> {
        let n = self.count.fetch_add(1, Ordering::Relaxed) + 1;
        let mut g = self
            .trace
            .lock()
            .map_err(|_| ChimesError::Numerical("trace lock poisoned".into()))?;
        if v < g.1 {
            g.1 = v;
            g.2 = p.to_vec();
            self.bar.set_message(format!("{v:.6}"));
        }
        let best = g.1;
        g.0.push(TracePoint {
            evaluation: n,
            objective: v,
            best,
        });
        drop(g);
        self.bar.inc(1);
        Ok(())
    }

    /// Objective, +∞ outside the box (Nelder–Mead only compares costs).
    fn eval_boxed(&self, p: &[f64]) -> Result<f64> {
        if self.problem.in_bounds(p) {
            self.eval(p)
        } else {
            Ok(f64::INFINITY)
        }
    }

    fn best(&self) -> (f64, Vec<f64>) {
        match self.trace.lock() {
            Ok(g) => (g.1, g.2.clone()),
            Err(_) => (f64::INFINITY, Vec::new()),
        }
    }

    fn finish(self) -> (usize, Vec<TracePoint>) {
        self.bar.finish_and_clear();
        let n = self.count.load(Ordering::Relaxed);
        let trace = self.trace.into_inner().map(|g| g.0).unwrap_or_default();
        (n, trace)
    }
}

/// argmin's error is `anyhow::Error`; recover our own error when that is what it carries.
fn from_argmin(e: argmin::core::Error) -> ChimesError {
    match e.downcast::<ChimesError>() {
        Ok(c) => c,
        Err(e) => ChimesError::Numerical(format!("optimiser: {e:#}")),
    }
}

fn status_text(status: &TerminationStatus) -> (bool, String) {
    match status {
        TerminationStatus::Terminated(r) => (
            matches!(
                r,
                TerminationReason::SolverConverged | TerminationReason::TargetCostReached
            ),
            r.text().to_string(),
        ),
        TerminationStatus::NotTerminated => (false, "not terminated".into()),
    }
}

/// Nelder–Mead cost: +∞ outside the box.
struct BoxedCost<'e, 'a>(&'e Evaluator<'a>);
impl CostFunction for BoxedCost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        Ok(self.0.eval_boxed(p)?)
    }
}

/// Sigmoid map between unconstrained x and the box: p = lo + (hi − lo)/(1 + e^−x).
pub fn sigmoid_to_box(x: &[f64], bounds: &[(f64, f64)]) -> Vec<f64> {
    x.iter()
        .zip(bounds)
        .map(|(&x, &(lo, hi))| lo + (hi - lo) / (1.0 + (-x).exp()))
        .collect()
}

/// Inverse of [`sigmoid_to_box`]; points on a bound are moved 10⁻⁶ of the range inside.
pub fn box_to_sigmoid(p: &[f64], bounds: &[(f64, f64)]) -> Vec<f64> {
    p.iter()
        .zip(bounds)
        .map(|(&p, &(lo, hi))| {
            let u = ((p - lo) / (hi - lo)).clamp(1e-6, 1.0 - 1e-6);
            (u / (1.0 - u)).ln()
        })
        .collect()
}

/// L-BFGS cost and FD gradient in sigmoid space.
struct SigmoidCost<'e, 'a>(&'e Evaluator<'a>);
impl CostFunction for SigmoidCost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        Ok(self.0.eval(&sigmoid_to_box(x, self.0.problem.bounds()))?)
    }
}
impl Gradient for SigmoidCost<'_, '_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, x: &Vec<f64>) -> std::result::Result<Vec<f64>, argmin::core::Error> {
        let f = |x: &Vec<f64>| self.cost(x);
        finitediff::vec::central_diff(&f)(x)
    }
}

/// Irregular initial simplex around `x0` (unequal steps, pitfall 1 of argmin's NM), kept inside the box.
fn irregular_simplex(x0: &[f64], bounds: &[(f64, f64)], scale: f64) -> Vec<Vec<f64>> {
    let mut s = vec![x0.to_vec()];
    for i in 0..x0.len() {
        let (lo, hi) = bounds[i];
        let h = scale * (hi - lo) * (1.0 + 0.37 * i as f64);
        let mut v = x0.to_vec();
        v[i] = if x0[i] + h <= hi {
            x0[i] + h
        } else {
            (x0[i] - h).max(lo)
        };
        // A small shear on the other coordinates keeps the simplex from being axis-symmetric.
        for (j, vj) in v.iter_mut().enumerate() {
            if j != i {
                let (lo, hi) = bounds[j];
                let t = *vj + 0.13 * scale * (hi - lo);
                if t <= hi {
                    *vj = t;
                }
            }
        }
        s.push(v);
    }
    s
}

fn nelder_mead(ev: &Evaluator, x0: &[f64], cfg: &SolverConfig) -> Result<(bool, String)> {
    let bounds = ev.problem.bounds().to_vec();
    let mut x = x0.to_vec();
    let mut best = f64::INFINITY;
    let mut out = (false, String::new());
    // The tolerance is relative to the objective's size: an absolute one stops on the flat floor of a
    // degenerate valley (Cw·R of eq. 25) long before the minimum (nlopt cross-check, notebooks/test_nlopt.py).
    let mut f_scale = ev.problem.objective(&x).map_or(1.0, f64::abs);
    // Restart from the best vertex with a smaller simplex until a restart no longer improves.
    for (k, scale) in [0.15, 0.03, 0.006].into_iter().enumerate() {
        let nm = NelderMead::new(irregular_simplex(&x, &bounds, scale))
            .with_sd_tolerance(cfg.tolerance * f_scale.max(1e-30))
            .map_err(from_argmin)?;
        let res = Executor::new(BoxedCost(ev), nm)
            .configure(|s| s.max_iters(cfg.max_iters))
            .run()
            .map_err(from_argmin)?;
        let st = res.state();
        let c = st.get_best_cost();
        if let Some(p) = st.get_best_param() {
            if c <= best {
                x = p.clone();
            }
        }
        out = status_text(st.get_termination_status());
        out.1 = format!("{} (after {} restart(s))", out.1, k);
        let improved = best - c;
        best = best.min(c);
        f_scale = best.abs();
        if k > 0 && improved <= cfg.tolerance.max(1e-14) * best.abs().max(1e-30) {
            break;
        }
    }
    Ok(out)
}

fn particle_swarm(ev: &Evaluator, cfg: &SolverConfig) -> Result<(bool, String)> {
    let (lo, hi): (Vec<f64>, Vec<f64>) = ev.problem.bounds().iter().copied().unzip();
    use rand_xoshiro_argmin::rand_core::SeedableRng as _;
    let rng = rand_xoshiro_argmin::Xoshiro256PlusPlus::seed_from_u64(cfg.seed);
    let pso = ParticleSwarm::new((lo, hi), cfg.particles.max(4)).with_rng_generator(rng);
    let res = Executor::new(BoxedCost(ev), pso)
        .configure(|s| s.max_iters(cfg.swarm_iters))
        .run()
        .map_err(from_argmin)?;
    let (_, reason) = status_text(res.state().get_termination_status());
    // A swarm has no convergence test: it runs its iterations; report it as such.
    Ok((
        true,
        format!("{reason} (swarm of {} particles)", cfg.particles.max(4)),
    ))
}

/// L-BFGS in sigmoid space with central FD gradients. The cost tolerance is relative to the objective
/// (an absolute one stopped on the flat floor of the degenerate Cw·R valley, eq. 25, well above the
/// optimum), and the solver restarts from its best point with a fresh curvature memory until a restart
/// improves the objective by less than `tolerance` relative.
fn lbfgs(ev: &Evaluator, x0: &[f64], cfg: &SolverConfig) -> Result<(bool, String)> {
    let bounds = ev.problem.bounds();
    // A start on a bound maps to x = ±∞ where the sigmoid is flat: start 2 % of the range inside.
    let mut p: Vec<f64> = x0
        .iter()
        .zip(bounds)
        .map(|(&p, &(lo, hi))| p.clamp(lo + 0.02 * (hi - lo), hi - 0.02 * (hi - lo)))
        .collect();
    let mut best = ev.eval(&p)?;
    let mut out = (false, String::new());
    for k in 0..LBFGS_RESTARTS {
        let solver = LBFGS::new(MoreThuenteLineSearch::new(), 7)
            .with_tolerance_cost(cfg.tolerance * best.abs().max(1e-300))
            .map_err(from_argmin)?
            .with_tolerance_grad(1e-14)
            .map_err(from_argmin)?;
        let res = Executor::new(SigmoidCost(ev), solver)
            .configure(|s| {
                s.param(box_to_sigmoid(&p, bounds))
                    .max_iters(cfg.max_iters.min(200))
            })
            .run();
        let (c, q) = match res {
            Ok(res) => {
                let st = res.state();
                out = status_text(st.get_termination_status());
                match st.get_best_param() {
                    Some(x) => (st.get_best_cost(), sigmoid_to_box(x, bounds)),
                    None => (best, p.clone()),
                }
            }
            // More–Thuente fails when it cannot find a decrease along the search direction: at a minimum
            // this is convergence to the FD-noise floor; the restart from the best point decides.
            Err(e) => {
                out.1 = format!("line search stopped: {}", from_argmin(e));
                let (c, q) = ev.best();
                if c <= best { (c, q) } else { (best, p.clone()) }
            }
        };
        let improved = best - c;
        if c <= best {
            best = c;
            p = q;
        }
        out.1 = format!("{} (after {k} restart(s))", out.1);
        // converged: a fresh restart from the best point no longer improves it
        out.0 = improved <= cfg.tolerance.max(1e-14) * best.abs().max(1e-300);
        if out.0 {
            break;
        }
    }
    Ok(out)
}

/// Fresh-memory restarts of [`lbfgs`] at most.
const LBFGS_RESTARTS: usize = 4;

/// Projected Levenberg–Marquardt on r(p) = (model − measured)/σ with parameters scaled by their range.
fn levenberg_marquardt(ev: &Evaluator, x0: &[f64], cfg: &SolverConfig) -> Result<(bool, String)> {
    let problem = ev.problem;
    let bounds = problem.bounds();
    let n = problem.dim();
    let scale: Vec<f64> = bounds.iter().map(|(lo, hi)| hi - lo).collect();
    let mut p = x0.to_vec();
    let mut r = ev.residuals(&p)?;
    let mut chi2: f64 = r.iter().map(|v| v * v).sum();
    let mut lambda = 1e-3;
    for it in 0..cfg.max_iters {
        let jac = fd_jacobian(bounds, &p, 1e-6, &mut |q| ev.residuals(q))?;
        // Scaled normal equations: (JᵀJ + λ diag(JᵀJ)) δ = −Jᵀr, with J in range-scaled units.
        let m = r.len();
        let js = nalgebra::DMatrix::from_fn(m, n, |i, j| jac[(i, j)] * scale[j]);
        let jtj = js.transpose() * &js;
        let jtr = js.transpose() * nalgebra::DVector::from_column_slice(&r);
        let mut accepted = false;
        for _ in 0..12 {
            let mut a = jtj.clone();
            for d in 0..n {
                a[(d, d)] += lambda * jtj[(d, d)].max(1e-12);
            }
            let Some(step) = a.lu().solve(&(-&jtr)) else {
                lambda *= 10.0;
                continue;
            };
            let q: Vec<f64> = (0..n)
                .map(|j| (p[j] + step[j] * scale[j]).clamp(bounds[j].0, bounds[j].1))
                .collect();
            let rq = ev.residuals(&q)?;
            let c: f64 = rq.iter().map(|v| v * v).sum();
            if c < chi2 {
                let rel = (chi2 - c) / chi2.max(1e-300);
                p = q;
                r = rq;
                chi2 = c;
                lambda = (lambda / 3.0).max(1e-9);
                accepted = true;
                if rel < cfg.tolerance {
                    return Ok((
                        true,
                        format!(
                            "relative χ² change {rel:.1e} < tolerance after {} iterations",
                            it + 1
                        ),
                    ));
                }
                break;
            }
            lambda *= 4.0;
        }
        if !accepted {
            return Ok((
                true,
                format!(
                    "no downhill step at any damping after {} iterations (at minimum)",
                    it + 1
                ),
            ));
        }
    }
    Ok((false, "maximum number of iterations reached".into()))
}

/// Grid axes for every free parameter (the paper's lists for Cw and R unless given).
pub fn grid_axes(problem: &FitProblem, cfg: &SolverConfig) -> Result<Vec<Vec<f64>>> {
    for key in cfg.grid.keys() {
        if !problem.param_names().contains(key) {
            return Err(ChimesError::invalid(
                format!("solver.grid.{key}"),
                "is not a free parameter",
            ));
        }
    }
    problem
        .param_names()
        .iter()
        .zip(problem.bounds())
        .map(|(name, &(lo, hi))| {
            let v = match cfg.grid.get(name) {
                Some(axis) => axis.values(name)?,
                None => match name.as_str() {
                    "cloud.liquid_water_g_m3" => GridAxis::Range {
                        start: 0.01,
                        step: 0.01,
                        end: 0.25,
                    }
                    .values(name)?,
                    "cloud.thickness_km" => GridAxis::Range {
                        start: 0.001,
                        step: 0.005,
                        end: 0.040,
                    }
                    .values(name)?,
                    _ => {
                        let k = cfg.grid_points.max(2);
                        (0..k)
                            .map(|i| lo + (hi - lo) * i as f64 / (k - 1) as f64)
                            .collect()
                    }
                },
            };
            let inside: Vec<f64> = v.into_iter().filter(|x| *x >= lo && *x <= hi).collect();
            if inside.is_empty() {
                return Err(ChimesError::invalid(
                    format!("solver.grid.{name}"),
                    format!("no value inside [{lo}, {hi}]"),
                ));
            }
            Ok(inside)
        })
        .collect()
}

fn grid_points(axes: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut pts = vec![Vec::new()];
    for axis in axes {
        pts = pts
            .into_iter()
            .flat_map(|p| axis.iter().map(move |&v| [p.clone(), vec![v]].concat()))
            .collect();
    }
    pts
}

fn grid(ev: &Evaluator, cfg: &SolverConfig) -> Result<(bool, String)> {
    let axes = grid_axes(ev.problem, cfg)?;
    let pts = grid_points(&axes);
    pts.par_iter().try_for_each(|p| ev.eval(p).map(|_| ()))?;
    let sizes: Vec<String> = axes.iter().map(|a| a.len().to_string()).collect();
    Ok((
        true,
        format!(
            "exhaustive grid of {} points ({})",
            pts.len(),
            sizes.join(" × ")
        ),
    ))
}

/// Start points: the problem's start, then seeded uniform points in the box.
pub fn start_points(problem: &FitProblem, cfg: &SolverConfig) -> Vec<Vec<f64>> {
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(cfg.seed ^ 0x5eed_f17);
    let mut starts = vec![problem.start()];
    for _ in 1..cfg.multistart.max(1) {
        starts.push(
            problem
                .bounds()
                .iter()
                .map(|&(lo, hi)| rng.random_range(lo..hi))
                .collect(),
        );
    }
    starts
}

/// Run the configured solver on `problem`. With `progress`, an indicatif bar shows evaluations and the
/// best objective.
pub fn run_fit(problem: &FitProblem, solver: &SolverConfig, progress: bool) -> Result<FitResult> {
    let t0 = Instant::now();
    let length = match solver.method {
        Method::Grid => Some(grid_points(&grid_axes(problem, solver)?).len() as u64),
        _ => None,
    };
    let ev = Evaluator::new(problem, progress, length);
    let mut starts = Vec::new();
    let (converged, reason) = match solver.method {
        Method::Grid => grid(&ev, solver)?,
        Method::ParticleSwarm => particle_swarm(&ev, solver)?,
        Method::GlobalLocal => {
            particle_swarm(&ev, solver)?;
            let (_, x) = ev.best();
            starts.push(x.clone());
            let (c, r) = nelder_mead(&ev, &x, solver)?;
            (c, format!("swarm then Nelder–Mead polish: {r}"))
        }
        Method::NelderMead | Method::Lbfgs | Method::GaussNewton => {
            starts = start_points(problem, solver);
            let mut all = Vec::new();
            for s in &starts {
                let out = match solver.method {
                    Method::NelderMead => nelder_mead(&ev, s, solver)?,
                    Method::Lbfgs => lbfgs(&ev, s, solver)?,
                    _ => levenberg_marquardt(&ev, s, solver)?,
                };
                all.push(out);
            }
            let converged = all.iter().any(|o| o.0);
            let reason = if all.len() == 1 {
                all.remove(0).1
            } else {
                format!(
                    "{} starts, {} converged; last: {}",
                    all.len(),
                    all.iter().filter(|o| o.0).count(),
                    all[all.len() - 1].1
                )
            };
            (converged, reason)
        }
    };
    let (objective, parameters) = ev.best();
    let (evaluations, trace) = ev.finish();
    if parameters.is_empty() || !objective.is_finite() {
        return Err(ChimesError::Numerical(format!(
            "{}: no finite objective was found",
            solver.method.as_str()
        )));
    }
    Ok(FitResult {
        solver: solver.method.as_str().into(),
        names: problem.param_names().to_vec(),
        parameters,
        objective,
        evaluations,
        wall_time_s: t0.elapsed().as_secs_f64(),
        converged,
        reason,
        starts,
        trace,
    })
}
