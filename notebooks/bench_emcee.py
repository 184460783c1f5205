"""Python emcee 3.1.6 on the same targets as `chimes bench mcmc`, which calls this script in the same run
and prints both timings side by side.

Usage: python notebooks/bench_emcee.py SPEC.json  ->  one JSON object on stdout.

SPEC.json (written by `chimes bench mcmc`) is one of two targets:
- {"mean": [...], "cov": [[...]], "walkers": 32, "steps": 5000, "seed": 1, "start": [...], "start_sd": 0.1}:
  the same unnormalised Gaussian -1/2 (x - mu)^T C^-1 (x - mu) as chimes::mcmc::targets::GaussianTarget;
- {"scenario": "fits/selene/fit.toml", "no_lut": false, "walkers": 32, "steps": 3000, "seed": 1,
  "start_frac": 1e-3}: the panel posterior of a fit scenario, evaluated by the chimes Python bindings
  (crates/py, `pip install ./crates/py`) -- the very function `chimes mcmc` samples, not a re-implementation;
  walkers start in a ball of start_frac x (bound width) around the scenario's start.
emcee is timed twice: with its default one-call-per-walker log-probability (the like-for-like comparison) and
with `vectorize=True` (one call per half-ensemble, emcee's fastest mode).
"""

import json
import sys
import time

import emcee
import numpy as np


def gaussian_target(spec, rng, walkers, vectorize):
    """Start ensemble and log-probability of the Gaussian target."""
    mean = np.asarray(spec["mean"], dtype=float)
    prec = np.linalg.inv(np.asarray(spec["cov"], dtype=float))
    p0 = np.asarray(spec["start"], dtype=float) + spec["start_sd"] * rng.standard_normal((walkers, mean.size))
    if vectorize:
        def log_prob(x):
            d = x - mean
            return -0.5 * np.einsum("ij,jk,ik->i", d, prec, d)
    else:
        def log_prob(x):
            d = x - mean
            return -0.5 * d @ prec @ d
    return p0, log_prob


def panel_target(spec, rng, walkers, vectorize):
    """Start ensemble and log-posterior of a fit scenario's panels, through the chimes bindings."""
    import chimes

    sc = chimes.Scenario.from_toml(spec["scenario"], no_lut=bool(spec.get("no_lut", False)))
    lo, hi = (np.asarray(b, dtype=float) for b in zip(*sc.bounds))
    start = np.asarray(sc.start, dtype=float)
    p0 = start + spec["start_frac"] * (hi - lo) * rng.standard_normal((walkers, start.size))
    p0 = np.clip(p0, lo, hi)
    log_prob = sc.log_posterior_batch if vectorize else sc.log_posterior
    return p0, log_prob


def finite_or_none(v):
    """A float for JSON, or None (null) where emcee gives NaN/inf, e.g. the tau of a very short chain."""
    v = float(v)
    return v if np.isfinite(v) else None


def run(spec, vectorize):
    walkers, steps = int(spec["walkers"]), int(spec["steps"])
    rng = np.random.default_rng(int(spec["seed"]))
    target = panel_target if "scenario" in spec else gaussian_target
    p0, log_prob = target(spec, rng, walkers, vectorize)
    sampler = emcee.EnsembleSampler(walkers, p0.shape[1], log_prob, vectorize=vectorize)
    sampler.random_state = np.random.RandomState(int(spec["seed"])).get_state()
    t0, c0 = time.perf_counter(), time.process_time()
    sampler.run_mcmc(p0, steps, progress=False)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    burn = steps // 5
    tau = sampler.get_autocorr_time(discard=burn, quiet=True)
    flat = sampler.get_chain(discard=burn, flat=True)
    return {
        "vectorize": vectorize,
        "wall_s": wall,
        "cpu_s": cpu,
        "samples_per_s": walkers * steps / wall,
        "acceptance": float(np.mean(sampler.acceptance_fraction)),
        "tau": [finite_or_none(t) for t in tau],
        "mean": [finite_or_none(v) for v in flat.mean(axis=0)],
        "sd": [finite_or_none(v) for v in flat.std(axis=0, ddof=1)],
    }


def main():
    import warnings

    warnings.simplefilter("ignore")
    with open(sys.argv[1]) as f:
        spec = json.load(f)
    out = {"emcee_version": emcee.__version__, "numpy_version": np.__version__,
           "runs": [run(spec, False), run(spec, True)]}
    json.dump(out, sys.stdout)
    print()


if __name__ == "__main__":
    main()
