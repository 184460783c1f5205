"""Cross-check of `chimes mcmc` against Python emcee 3.1.6 on the same posterior: the panel log-posterior
of a fit scenario, evaluated for emcee through the bindings (`chimes.Scenario.log_posterior`, the very
function `chimes mcmc` samples: ln prior + ln L, ln L = −χ²/2 of the panel residuals).

Scenario: fits/selene/fit_tau.toml, (cloud optical depth δ, R), LUT-backed (µs per evaluation), well
conditioned (correlation ≈ 0.45). Both samplers use 32 walkers started in a ball of sd 1e-3 × bound
width around the chimes fit optimum (the `chimes mcmc` default), the stretch move (a = 2), and the same
number of steps; emcee calls the batch form `log_posterior_batch` (vectorize=True) to save
Python overhead; the first DISCARD steps are dropped from both chains.

Agreement (independent chains, so differences are compared with the combined Monte Carlo error):
* posterior mean: |m_c − m_e| ≤ 4 √(se_c² + se_e²), se = sd √(τ / N) (τ-corrected MCSE, N = walkers × kept steps);
* posterior sd: |s_c − s_e| ≤ 4 √(se_c² + se_e²), se = sd √(τ / (2N)) (MCSE of a Gaussian sd);
* integrated autocorrelation time (emcee's estimator, c = 5, on each chain; chimes' own value from
  summary.json): |τ_c − τ_e| ≤ 0.2 τ_e.
"""
from __future__ import annotations

import json
import subprocess
import time

import numpy as np
import pytest

from conftest import FITS, require

emcee = require("emcee")

SCENARIO = "selene/fit_tau.toml"
WALKERS, STEPS, SEED = 32, 8000, 1
DISCARD = 1000
K_SIGMA = 4.0
TAU_REL = 0.2


def run_chimes(chimes_bin, out):
    t0 = time.perf_counter()
    subprocess.run([str(chimes_bin), "mcmc", str(FITS / SCENARIO), "--out", str(out), "--steps", str(STEPS),
                    "--walkers", str(WALKERS), "--seed", str(SEED), "--quiet"], check=True, capture_output=True)
    wall = time.perf_counter() - t0
    summary = json.loads((out / "summary.json").read_text())
    chain = np.load(out / "chain.npy")  # [steps, walkers, params] as emcee's get_chain()
    log_prob = np.load(out / "log_prob.npy")  # [steps, walkers]
    return chain, log_prob, summary, wall


def run_emcee(sc, centre):
    lo = np.array([b[0] for b in sc.bounds])
    hi = np.array([b[1] for b in sc.bounds])
    rng = np.random.default_rng(SEED)
    p0 = centre + 1e-3 * (hi - lo) * rng.standard_normal((WALKERS, sc.dim))
    p0 = np.clip(p0, lo, hi)
    sampler = emcee.EnsembleSampler(WALKERS, sc.dim, sc.log_posterior_batch, vectorize=True)
    sampler.random_state = np.random.RandomState(SEED).get_state()
    t0 = time.perf_counter()
    sampler.run_mcmc(p0, STEPS, progress=False)
    return sampler, time.perf_counter() - t0


def test_emcee_and_chimes_mcmc_sample_the_same_posterior(scenario, chimes_bin, tmp_path):
    assert emcee.__version__ == "3.1.6"
    sc = scenario(SCENARIO)
    chain_c, log_prob_c, summary, wall_c = run_chimes(chimes_bin, tmp_path / "mcmc")
    assert chain_c.shape == (STEPS, WALKERS, sc.dim)
    # emcee samples the posterior chimes mcmc sampled: same value at the points of the chimes chain
    pts = chain_c[::STEPS // 20].reshape(-1, sc.dim)
    np.testing.assert_allclose(sc.log_posterior_batch(pts), log_prob_c[::STEPS // 20].ravel(), rtol=1e-12)
    assert [p["name"] for p in summary["parameters"]] == list(sc.names)
    centre = np.array(summary["reference"])  # the fit optimum chimes mcmc centred its ball on
    sampler, wall_e = run_emcee(sc, centre)
    chain_e = sampler.get_chain()

    n = WALKERS * (STEPS - DISCARD)
    flat_c = chain_c[DISCARD:].reshape(-1, sc.dim)
    flat_e = chain_e[DISCARD:].reshape(-1, sc.dim)
    tau_c_summary = np.array([p["tau"] for p in summary["parameters"]])
    tau_c = emcee.autocorr.integrated_time(chain_c[DISCARD:], c=5, quiet=True)
    tau_e = sampler.get_autocorr_time(discard=DISCARD, c=5, quiet=True)
    mean_c, mean_e = flat_c.mean(0), flat_e.mean(0)
    sd_c, sd_e = flat_c.std(0, ddof=1), flat_e.std(0, ddof=1)
    se_mean = np.sqrt(sd_c**2 * tau_c / n + sd_e**2 * tau_e / n)
    se_sd = np.sqrt(sd_c**2 * tau_c / (2 * n) + sd_e**2 * tau_e / (2 * n))
    lines = [f"chimes mcmc {wall_c:.2f} s wall (fit included), emcee {wall_e:.2f} s; "
             f"acceptance chimes {summary['acceptance_mean']:.4f} emcee {np.mean(sampler.acceptance_fraction):.4f}"]
    for i, name in enumerate(sc.names):
        lines.append(
            f"{name}: mean chimes {mean_c[i]:.8g} emcee {mean_e[i]:.8g} (Δ = {(mean_c[i] - mean_e[i]) / se_mean[i]:+.2f} MCSE); "
            f"sd chimes {sd_c[i]:.6g} emcee {sd_e[i]:.6g} (Δ = {(sd_c[i] - sd_e[i]) / se_sd[i]:+.2f} MCSE); "
            f"tau chimes {tau_c_summary[i]:.2f} (emcee estimator on the chimes chain {tau_c[i]:.2f}) "
            f"emcee {tau_e[i]:.2f} (Δ = {100 * (tau_c_summary[i] - tau_e[i]) / tau_e[i]:+.1f} %)")
    report = "\n".join(lines)
    print(report)
    assert STEPS - DISCARD > 50 * max(tau_c.max(), tau_e.max()), report
    assert np.all(np.abs(mean_c - mean_e) <= K_SIGMA * se_mean), report
    assert np.all(np.abs(sd_c - sd_e) <= K_SIGMA * se_sd), report
    assert np.all(np.abs(tau_c_summary - tau_e) <= TAU_REL * tau_e), report
    # chimes' summary.json statistics are those of its own chain (its burn-in and thinning)
    b, t = summary["burn_in"], summary["thin"]
    own = chain_c[b::t].reshape(-1, sc.dim)
    for i, p in enumerate(summary["parameters"]):
        assert p["mean"] == pytest.approx(own[:, i].mean(), rel=1e-9, abs=1e-15), report
