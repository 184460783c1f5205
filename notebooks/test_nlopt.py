"""Cross-check of the `chimes fit` optimum against nlopt (LN_BOBYQA, LN_SBPLX, GN_DIRECT_L and GN_CRS2_LM,
each global one polished with LN_BOBYQA) on the scenarios of fits/. nlopt minimises the very objective
chimes minimises, through the bindings (`chimes.Scenario.objective`).

Tolerances (both must hold, else the test fails and prints both optima):
* objective: |f_chimes − f_nlopt| ≤ 1e-6 · |f_nlopt| (issue 7);
* parameters, compared in the well-conditioned parameterisation (cloud optical depth δ of eq. 25, R):
  |Δ| ≤ 0.01 σ, σ the Gauss–Newton standard error at the optimum (`Scenario.identifiability`), i.e. the two
  optima are the same point to 1 % of the statistical uncertainty the panels leave. In the (Cw, R)
  parameterisation the optimum is a valley (correlation ≈ −1) and points far apart along it are equally
  good, so (Cw, R) is mapped to (δ, R) before comparing.
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from conftest import FITS

nlopt = pytest.importorskip("nlopt")

# Fast scenarios of fits/ (LUT-backed; see fits/README.md): (δ, R) and the degenerate (Cw, R).
SCENARIOS = ["selene/fit_tau.toml", "selene/fit.toml"]
ALGORITHMS = ["LN_BOBYQA", "LN_SBPLX", "GN_DIRECT_L", "GN_CRS2_LM"]
REL_OBJECTIVE = 1e-6
PARAM_SIGMA = 0.01

CW, R, DELTA, REFF = ("cloud.liquid_water_g_m3", "cloud.thickness_km", "cloud.optical_depth",
                      "cloud.effective_radius_um")


def well_conditioned(chimes_py, sc, x, cov=None):
    """(names, values, covariance) with Cw replaced by δ = optical_depth(Cw, R, r) (eq. 25, computed by
    chimes); the covariance is carried over with the Jacobian of that map (δ is linear in Cw and in R)."""
    names = list(sc.names)
    x = np.asarray(x, dtype=float)
    w = x.copy()
    jac = np.eye(len(x))
    if CW in names and R in names:
        i, j = names.index(CW), names.index(R)
        if REFF in names:
            r = x[names.index(REFF)]
        else:
            r = tomllib.loads(Path(sc.path).read_text())["cloud"]["effective_radius_um"]
        w[i] = chimes_py.optical_depth(x[i], x[j], r)
        jac[i, i], jac[i, j] = w[i] / x[i], w[i] / x[j]
        names[i] = DELTA
    return names, w, None if cov is None else jac @ np.asarray(cov) @ jac.T


def nlopt_minimise(sc, algorithm: str, x0, seed: int = 1):
    """nlopt on the chimes objective inside the scenario's bounds; global algorithms are polished with
    LN_BOBYQA from their best point. Returns (x, f, evaluations)."""
    lo = np.array([b[0] for b in sc.bounds])
    hi = np.array([b[1] for b in sc.bounds])
    nlopt.srand(seed)

    def run(alg, start, maxeval):
        o = nlopt.opt(alg, sc.dim)
        o.set_lower_bounds(lo)
        o.set_upper_bounds(hi)
        o.set_min_objective(lambda x, grad: sc.objective(x))
        o.set_xtol_abs(list(1e-10 * (hi - lo)))
        o.set_xtol_rel(1e-12)
        o.set_ftol_rel(1e-14)
        o.set_ftol_abs(1e-16)
        o.set_maxeval(maxeval)
        x = o.optimize(list(start))
        return np.array(x), o.last_optimum_value(), o.get_numevals()

    alg = getattr(nlopt, algorithm)
    if algorithm.startswith("GN_"):
        xg, _, ng = run(alg, x0, 3000)
        x, f, n = run(nlopt.LN_BOBYQA, xg, 20000)
        return x, f, ng + n
    return run(alg, x0, 20000)


@pytest.fixture(scope="module")
def chimes_optima(scenario):
    """chimes fit (the scenario's own method and settings) per scenario: (x, f, result, Gauss–Newton
    covariance at the optimum)."""
    out = {}
    for rel in SCENARIOS:
        sc = scenario(rel)
        res = sc.fit()
        cov = sc.identifiability(res["parameters"])["covariance"]
        out[rel] = (np.array(res["parameters"]), res["objective"], res, cov)
    return out


@pytest.mark.parametrize("algorithm", ALGORITHMS)
@pytest.mark.parametrize("rel", SCENARIOS)
def test_chimes_fit_matches_nlopt(chimes_py, scenario, chimes_optima, rel, algorithm):
    sc = scenario(rel)
    xc, fc, res, cov = chimes_optima[rel]
    xn, fn, evals = nlopt_minimise(sc, algorithm, sc.start)
    # The two optima in (δ, R) and the statistical uncertainty there.
    names, wc, wcov = well_conditioned(chimes_py, sc, xc, cov)
    _, wn, _ = well_conditioned(chimes_py, sc, xn)
    sigma = np.sqrt(np.diag(wcov))
    rel_f = (fc - fn) / abs(fn)
    report = (f"{rel} {algorithm}: chimes ({res['solver']}, {res['evaluations']} evaluations) "
              f"x={xc.tolist()} f={fc:.15g}; nlopt ({evals} evaluations) x={xn.tolist()} f={fn:.15g}; "
              f"relative objective difference (chimes − nlopt)/nlopt = {rel_f:+.3e}; "
              f"in {names}: chimes {wc.tolist()} nlopt {wn.tolist()} σ {sigma.tolist()} "
              f"Δ/σ = {((wc - wn) / sigma).tolist()}")
    print(report)
    assert abs(rel_f) <= REL_OBJECTIVE, report
    assert np.all(np.abs(wc - wn) <= PARAM_SIGMA * sigma), report
