//! The affine-invariant ensemble sampler (Goodman & Weare 2010; Foreman-Mackey et al. 2013, "emcee").
//!
//! The ensemble of `n_walkers` points in `ndim` dimensions is split at random into two halves at every
//! step (emcee's `randomize_split`); each half is moved using the other half as the complementary
//! ensemble, and the walkers of one half are updated in parallel with rayon.
//!
//! Reproducibility: every random draw comes from a `Xoshiro256PlusPlus` seeded from
//! `(seed, step, half, walker)` (and `(seed, step)` for the split), so the chain is bit-identical for a
//! given seed whatever the number of threads, and resuming from a checkpoint at step `s` continues
//! exactly as the uninterrupted run would.
use crate::error::{ChimesError, Result};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;

/// A proposal for the red/blue ensemble update (emcee's `RedBlueMove`).
pub trait Move: Sync {
    /// Short name, stored in checkpoints so a run is not resumed with a different move.
    fn name(&self) -> String;
    /// Propose a new position for `walker` from the complementary ensemble `complement`
    /// (`n_c` rows of `walker.len()` values each, row-major). Writes the proposal into `out` and returns the
    /// log of the proposal-density factor added to the Metropolis–Hastings log-ratio
    /// (e.g. `(d − 1) ln z` for the stretch move).
    fn propose(
        &self,
        walker: &[f64],
        complement: &[f64],
        rng: &mut Xoshiro256PlusPlus,
        out: &mut [f64],
    ) -> f64;
}

/// SplitMix64 finaliser, used to derive independent stream seeds from `(seed, step, half, walker)`.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The generator of one `(step, half, walker)` triple (`half = 2` is used for the split shuffle).
pub fn stream_rng(seed: u64, step: u64, half: u64, walker: u64) -> Xoshiro256PlusPlus {
    let mut key = splitmix64(seed);
    for part in [step, half, walker] {
        key = splitmix64(key ^ splitmix64(part.wrapping_add(0x6A09_E667_F3BC_C908)));
    }
    Xoshiro256PlusPlus::seed_from_u64(key)
}

/// The stored chain: every step's positions and log-probabilities (emcee's `get_chain()` layout).
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    pub n_walkers: usize,
    pub ndim: usize,
    /// Row-major `[step][walker][dim]`.
    pub positions: Vec<f64>,
    /// Row-major `[step][walker]`.
    pub log_prob: Vec<f64>,
}

impl Chain {
    /// An empty chain.
    pub fn new(n_walkers: usize, ndim: usize) -> Self {
        Self {
            n_walkers,
            ndim,
            positions: Vec::new(),
            log_prob: Vec::new(),
        }
    }
    /// Number of stored steps.
    pub fn n_steps(&self) -> usize {
        if self.n_walkers == 0 {
            0
        } else {
            self.log_prob.len() / self.n_walkers
        }
    }
    /// Parameter `dim` of `walker` at `step`.
    pub fn get(&self, step: usize, walker: usize, dim: usize) -> f64 {
        self.positions[(step * self.n_walkers + walker) * self.ndim + dim]
    }
    /// The trace of parameter `dim` for one walker, steps `from..`.
    pub fn walker_trace(&self, walker: usize, dim: usize, from: usize) -> Vec<f64> {
        (from..self.n_steps())
            .map(|s| self.get(s, walker, dim))
            .collect()
    }
    /// Flattened samples after discarding `burn` steps and keeping every `thin`-th step:
    /// one `Vec` per parameter (emcee's `get_chain(discard, thin, flat=True)`, column-wise).
    pub fn flat_samples(&self, burn: usize, thin: usize) -> Vec<Vec<f64>> {
        let thin = thin.max(1);
        let mut out = vec![Vec::new(); self.ndim];
        for s in (burn..self.n_steps()).step_by(thin) {
            for w in 0..self.n_walkers {
                for (d, col) in out.iter_mut().enumerate() {
                    col.push(self.get(s, w, d));
                }
            }
        }
        out
    }
    fn push(&mut self, positions: &[f64], log_prob: &[f64]) {
        self.positions.extend_from_slice(positions);
        self.log_prob.extend_from_slice(log_prob);
    }
}

/// The ensemble sampler, generic over the log-probability `F` and the move `M`.
pub struct EnsembleSampler<F, M> {
    log_prob_fn: F,
    mv: M,
    seed: u64,
    n_walkers: usize,
    ndim: usize,
    /// Current positions, row-major `[walker][dim]`.
    positions: Vec<f64>,
    log_prob: Vec<f64>,
    accepted: Vec<u64>,
    step: u64,
    chain: Chain,
    /// Update each half's walkers with rayon (true when one evaluation costs more than
    /// [`PARALLEL_MIN_EVAL_S`]; results do not depend on it).
    parallel: bool,
}

/// Below this cost per log-probability evaluation, rayon's hand-off costs more than it saves
/// (measured on the 5-D Gaussian: 0.06 s serial vs 0.2 s on 2 threads for 1.6 × 10^5 evaluations).
pub const PARALLEL_MIN_EVAL_S: f64 = 5e-6;

/// Whether `f` is expensive enough to evaluate walkers in parallel: times a few serial evaluations.
fn worth_parallel(f: &impl Fn(&[f64]) -> f64, positions: &[f64], ndim: usize) -> bool {
    let n = (positions.len() / ndim).min(4);
    let t0 = std::time::Instant::now();
    positions.chunks(ndim).take(n).for_each(|p| {
        std::hint::black_box(f(p));
    });
    t0.elapsed().as_secs_f64() / n.max(1) as f64 > PARALLEL_MIN_EVAL_S
}

/// A snapshot of everything needed to continue a run exactly (see `checkpoint.rs`).
#[derive(Debug, Clone, PartialEq)]
pub struct SamplerState {
    pub move_name: String,
    pub seed: u64,
    pub n_walkers: usize,
    pub ndim: usize,
    pub step: u64,
    pub positions: Vec<f64>,
    pub log_prob: Vec<f64>,
    pub accepted: Vec<u64>,
    pub chain: Chain,
}

impl<F, M> EnsembleSampler<F, M>
where
    F: Fn(&[f64]) -> f64 + Sync,
    M: Move,
{
    /// Start from `initial` (one row per walker). Needs at least `2 ndim` walkers (as emcee) and at least 4,
    /// and a finite log-probability at every starting point.
    pub fn new(log_prob_fn: F, mv: M, initial: &[Vec<f64>], seed: u64) -> Result<Self> {
        let n_walkers = initial.len();
        let ndim = initial.first().map_or(0, Vec::len);
        if ndim == 0 {
            return Err(ChimesError::invalid(
                "mcmc walkers",
                "no walkers or zero parameters",
            ));
        }
        if n_walkers < (2 * ndim).max(4) {
            return Err(ChimesError::invalid(
                "mcmc.walkers",
                format!(
                    "{n_walkers} walkers for {ndim} parameters; the stretch move needs at least {}",
                    (2 * ndim).max(4)
                ),
            ));
        }
        if let Some(w) = initial.iter().position(|r| r.len() != ndim) {
            return Err(ChimesError::invalid(
                "mcmc walkers",
                format!(
                    "walker {w} has {} values, expected {ndim}",
                    initial[w].len()
                ),
            ));
        }
        let positions: Vec<f64> = initial.iter().flatten().copied().collect();
        let parallel = worth_parallel(&log_prob_fn, &positions, ndim);
        let log_prob: Vec<f64> = positions.par_chunks(ndim).map(&log_prob_fn).collect();
        if let Some(w) = log_prob.iter().position(|v| !v.is_finite()) {
            return Err(ChimesError::Numerical(format!(
                "initial walker {w} at {:?} has log-probability {}; start all walkers inside the prior support",
                &positions[w * ndim..(w + 1) * ndim],
                log_prob[w]
            )));
        }
        Ok(Self {
            log_prob_fn,
            mv,
            seed,
            n_walkers,
            ndim,
            positions,
            log_prob,
            accepted: vec![0; n_walkers],
            step: 0,
            chain: Chain::new(n_walkers, ndim),
            parallel,
        })
    }

    /// Continue from a saved state; the move's name and the state's shape must match.
    pub fn from_state(log_prob_fn: F, mv: M, state: SamplerState) -> Result<Self> {
        if state.move_name != mv.name() {
            return Err(ChimesError::invalid(
                "resume",
                format!(
                    "checkpoint was written with move {:?}, this run uses {:?}",
                    state.move_name,
                    mv.name()
                ),
            ));
        }
        let n = state.n_walkers;
        let consistent = state.positions.len() == n * state.ndim
            && state.log_prob.len() == n
            && state.accepted.len() == n
            && state.chain.n_walkers == n
            && state.chain.ndim == state.ndim
            && state.chain.n_steps() as u64 == state.step;
        if !consistent {
            return Err(ChimesError::invalid(
                "resume",
                "checkpoint arrays are inconsistent with its header",
            ));
        }
        let parallel = worth_parallel(&log_prob_fn, &state.positions, state.ndim.max(1));
        Ok(Self {
            parallel,
            log_prob_fn,
            mv,
            seed: state.seed,
            n_walkers: n,
            ndim: state.ndim,
            positions: state.positions,
            log_prob: state.log_prob,
            accepted: state.accepted,
            step: state.step,
            chain: state.chain,
        })
    }

    /// Everything needed to resume.
    pub fn state(&self) -> SamplerState {
        SamplerState {
            move_name: self.mv.name(),
            seed: self.seed,
            n_walkers: self.n_walkers,
            ndim: self.ndim,
            step: self.step,
            positions: self.positions.clone(),
            log_prob: self.log_prob.clone(),
            accepted: self.accepted.clone(),
            chain: self.chain.clone(),
        }
    }

    /// Advance the whole ensemble by one step (both halves) and store it in the chain.
    pub fn step(&mut self) -> Result<()> {
        let (nw, nd) = (self.n_walkers, self.ndim);
        // Random red/blue split of this step (emcee: `inds = arange(n) % 2; shuffle(inds)`).
        let mut halves: Vec<u8> = (0..nw).map(|i| (i % 2) as u8).collect();
        let mut split_rng = stream_rng(self.seed, self.step, 2, 0);
        for i in (1..nw).rev() {
            let j = split_rng.random_range(0..=i);
            halves.swap(i, j);
        }
        for half in 0..2u8 {
            let active: Vec<usize> = (0..nw).filter(|&w| halves[w] == half).collect();
            let complement: Vec<f64> = (0..nw)
                .filter(|&w| halves[w] != half)
                .flat_map(|w| self.positions[w * nd..(w + 1) * nd].iter().copied())
                .collect();
            let (seed, step, positions, log_prob) =
                (self.seed, self.step, &self.positions, &self.log_prob);
            let (mv, lp_fn) = (&self.mv, &self.log_prob_fn);
            let update = |&w: &usize| {
                let mut rng = stream_rng(seed, step, half as u64, w as u64);
                let mut proposal = vec![0.0; nd];
                let log_factor = mv.propose(
                    &positions[w * nd..(w + 1) * nd],
                    &complement,
                    &mut rng,
                    &mut proposal,
                );
                let lp_new = lp_fn(&proposal);
                let log_u = rng.random::<f64>().ln();
                if lp_new.is_nan() {
                    return (w, Some((proposal, f64::NAN)));
                }
                let accept = log_factor + lp_new - log_prob[w] > log_u;
                (w, accept.then_some((proposal, lp_new)))
            };
            let results: Vec<(usize, Option<(Vec<f64>, f64)>)> = if self.parallel {
                active.par_iter().map(update).collect()
            } else {
                active.iter().map(update).collect()
            };
            for (w, res) in results {
                if let Some((p, lp)) = res {
                    if lp.is_nan() {
                        return Err(ChimesError::Numerical(format!(
                            "log-probability returned NaN at {p:?} (step {}); return -inf outside the support instead",
                            self.step
                        )));
                    }
                    self.positions[w * nd..(w + 1) * nd].copy_from_slice(&p);
                    self.log_prob[w] = lp;
                    self.accepted[w] += 1;
                }
            }
        }
        self.chain.push(&self.positions, &self.log_prob);
        self.step += 1;
        Ok(())
    }

    /// Run `n_steps` steps, calling `on_step(&self)` after each (for progress bars and checkpoints).
    pub fn run(
        &mut self,
        n_steps: usize,
        mut on_step: impl FnMut(&Self) -> Result<()>,
    ) -> Result<()> {
        for _ in 0..n_steps {
            self.step()?;
            on_step(self)?;
        }
        Ok(())
    }

    /// Force (or forbid) the parallel update; the chain is the same either way.
    pub fn set_parallel(&mut self, parallel: bool) {
        self.parallel = parallel;
    }

    /// Steps taken so far.
    pub fn iteration(&self) -> u64 {
        self.step
    }
    /// The chain so far.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }
    /// Acceptance fraction of each walker.
    pub fn acceptance_fraction(&self) -> Vec<f64> {
        let n = self.step.max(1) as f64;
        self.accepted.iter().map(|&a| a as f64 / n).collect()
    }
    /// Mean acceptance fraction over walkers.
    pub fn mean_acceptance(&self) -> f64 {
        let a = self.acceptance_fraction();
        a.iter().sum::<f64>() / a.len() as f64
    }
    /// Number of log-probability evaluations made (initial ensemble included).
    pub fn evaluations(&self) -> u64 {
        (self.step + 1) * self.n_walkers as u64
    }
    /// Number of parameters.
    pub fn ndim(&self) -> usize {
        self.ndim
    }
    /// Number of walkers.
    pub fn n_walkers(&self) -> usize {
        self.n_walkers
    }
}

/// Walkers in a small Gaussian ball (standard deviation `scale[d]` in parameter `d`) around `centre`, redrawn (up to 1000 times per walker, the ball halved after every 100 rejections) until `accept` holds, e.g. inside the prior box.
pub fn ball_around(
    centre: &[f64],
    scale: &[f64],
    n_walkers: usize,
    seed: u64,
    accept: impl Fn(&[f64]) -> bool,
) -> Result<Vec<Vec<f64>>> {
    place_walkers(centre, n_walkers, seed, 3, accept, |rng, shrink| {
        centre
            .iter()
            .zip(scale)
            .map(|(&c, &s)| c + shrink * s * standard_normal(rng))
            .collect()
    })
}

/// One N(0, 1) draw.
fn standard_normal(rng: &mut Xoshiro256PlusPlus) -> f64 {
    use rand_distr::{Distribution, StandardNormal};
    <StandardNormal as Distribution<f64>>::sample(&StandardNormal, rng)
}

/// `n_walkers` start points from `draw(rng, shrink)`, each walker on its own seeded stream (`stream` tells
/// the initialisers apart), redrawn up to 1000 times until `accept` holds. `shrink` (the factor on the
/// ball's spread) starts at 1 and halves after every 100 rejections: a fit optimum on a prior bound, with
/// a covariance that runs along a degenerate valley far past the box (Cw·R of eq. 25), still gets its
/// walkers, closer in.
fn place_walkers(
    centre: &[f64],
    n_walkers: usize,
    seed: u64,
    stream: u64,
    accept: impl Fn(&[f64]) -> bool,
    draw: impl Fn(&mut Xoshiro256PlusPlus, f64) -> Vec<f64>,
) -> Result<Vec<Vec<f64>>> {
    (0..n_walkers)
        .map(|w| {
            let mut rng = stream_rng(seed, u64::MAX, stream, w as u64);
            for attempt in 0..1000 {
                let p = draw(&mut rng, 0.5f64.powi(attempt / 100));
                if accept(&p) {
                    return Ok(p);
                }
            }
            Err(ChimesError::invalid(
                "mcmc.init",
                format!("could not place walker {w} near {centre:?} inside the prior"),
            ))
        })
        .collect()
}

/// `n_walkers` draws from the Gaussian N(`centre`, `covariance`) (the Laplace approximation of the posterior at
/// the fit optimum), each redrawn until `accept` holds; a singular or slightly indefinite covariance is used
/// through its non-negative eigen-part (the walkers then lie along the directions the data do not fix).
pub fn ball_from_covariance(
    centre: &[f64],
    covariance: &[Vec<f64>],
    n_walkers: usize,
    seed: u64,
    accept: impl Fn(&[f64]) -> bool,
) -> Result<Vec<Vec<f64>>> {
    let d = centre.len();
    if covariance.len() != d || covariance.iter().any(|r| r.len() != d) {
        return Err(ChimesError::invalid(
            "mcmc.init",
            format!("covariance is not {d} × {d}"),
        ));
    }
    if covariance.iter().flatten().any(|v| !v.is_finite()) {
        return Err(ChimesError::invalid(
            "mcmc.init",
            "the fit covariance has non-finite entries: use init = \"ball\"",
        ));
    }
    let m = nalgebra::DMatrix::from_fn(d, d, |i, j| 0.5 * (covariance[i][j] + covariance[j][i]));
    let eig = nalgebra::SymmetricEigen::new(m);
    // L = V √Λ₊, so L z ~ N(0, V Λ₊ Vᵀ)
    let l = nalgebra::DMatrix::from_fn(d, d, |i, k| {
        eig.eigenvectors[(i, k)] * eig.eigenvalues[k].max(0.0).sqrt()
    });
    place_walkers(centre, n_walkers, seed, 5, accept, |rng, shrink| {
        let z: Vec<f64> = (0..d).map(|_| standard_normal(rng)).collect();
        (0..d)
            .map(|i| centre[i] + shrink * (0..d).map(|k| l[(i, k)] * z[k]).sum::<f64>())
            .collect()
    })
}
