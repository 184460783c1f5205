"""Cross-check of the `chimes fit` optimum against nlopt (LN_BOBYQA, LN_SBPLX, GN_DIRECT_L and GN_CRS2_LM,
each global one polished with LN_BOBYQA) on the scenarios of fits/. nlopt minimises the very objective
chimes minimises, through the bindings (`chimes.Scenario.objective`); chimes runs the scenario's own method.

The chimes optimum is compared with nlopt's best (lowest objective over the four algorithms); every
algorithm's result is printed. Tolerances (both must hold, else the test fails and prints both optima):
* objective: |f_chimes − f_nlopt| ≤ 1e-6 · f_nlopt (issue 7), and chimes no worse than nlopt's best by more
  than 1e-8 relative (100 × the default Nelder–Mead tolerance, relative to the objective; an absolute
  tolerance once stopped chimes 6e-7 short in the Cw·R valley, which this bound catches);
* parameters, in the well-conditioned parameterisation (cloud optical depth δ of eq. 25, R; a (Cw, R)
  scenario is mapped to (δ, R), since along its Cw·R valley far-apart points are equally good): the two
  optima lie within the same 1e-6 level set of the objective, ½ Δᵀ H Δ ≤ 4 · 1e-6 · f (each optimum within
  1e-6 of the minimum allows twice that distance, hence 4), H the central-difference Hessian of the
  objective in (δ, R) at the chimes optimum. For scale, the printed Δ/σ uses the Gauss–Newton standard
  error σ (`Scenario.identifiability`) carried to (δ, R).
The LUT the scenario fits on is checked the same way against nlopt on the direct model.
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from conftest import require

nlopt = require("nlopt")

# Fast scenarios of fits/ (LUT-backed; see fits/README.md): (δ, R) and the degenerate (Cw, R).
SCENARIOS = ["selene/fit_tau.toml", "selene/fit.toml"]
ALGORITHMS = ["LN_BOBYQA", "LN_SBPLX", "GN_DIRECT_L", "GN_CRS2_LM"]
REL_OBJECTIVE = 1e-6
REL_WORSE = 1e-8

CW, R, DELTA, REFF = ("cloud.liquid_water_g_m3", "cloud.thickness_km", "cloud.optical_depth",
                      "cloud.effective_radius_um")


def cw_r_reff(chimes_py, sc, x):
    """(index of Cw, index of R, droplet effective radius r in µm) of a scenario freeing Cw and R."""
    names = list(sc.names)
    if REFF in names:
        r = x[names.index(REFF)]
    else:
        r = tomllib.loads(Path(sc.path).read_text())["cloud"]["effective_radius_um"]
    return names.index(CW), names.index(R), r


def well_conditioned(chimes_py, sc, x, cov=None):
    """(names, values, covariance) with Cw replaced by δ = optical_depth(Cw, R, r) (eq. 25, computed by
    chimes); the covariance is carried over with the Jacobian of that map (δ is linear in Cw and in R)."""
    names = list(sc.names)
    x = np.asarray(x, dtype=float)
    w = x.copy()
    jac = np.eye(len(x))
    if CW in names and R in names:
        i, j, r = cw_r_reff(chimes_py, sc, x)
        w[i] = chimes_py.optical_depth(x[i], x[j], r)
        jac[i, i], jac[i, j] = w[i] / x[i], w[i] / x[j]
        names[i] = DELTA
    return names, w, None if cov is None else jac @ np.asarray(cov) @ jac.T


def nlopt_minimise(sc, algorithm: str, x0, seed: int = 1):
    """nlopt on the chimes objective inside the scenario's bounds; global algorithms are polished with
    LN_BOBYQA from their best point. Returns (x, f, evaluations, note). The best point evaluated is kept
    by the objective wrapper, so an nlopt RoundoffLimited stop (which returns no point) keeps it."""
    lo = np.array([b[0] for b in sc.bounds])
    hi = np.array([b[1] for b in sc.bounds])
    nlopt.srand(seed)
    best = {"f": np.inf, "x": None, "n": 0}

    def f(x, grad):
        v = sc.objective(x)
        best["n"] += 1
        if v < best["f"]:
            best["f"], best["x"] = v, np.array(x)
        return v

    def run(alg, start, maxeval, xtol_rel, ftol_rel):
        o = nlopt.opt(alg, sc.dim)
        o.set_lower_bounds(lo)
        o.set_upper_bounds(hi)
        o.set_min_objective(f)
        o.set_xtol_abs(list(1e-10 * (hi - lo)))
        o.set_xtol_rel(xtol_rel)
        o.set_ftol_rel(ftol_rel)
        o.set_ftol_abs(1e-16)
        o.set_maxeval(maxeval)
        try:
            o.optimize(list(start))
            return ""
        except nlopt.RoundoffLimited:
            return f"{nlopt.algorithm_name(alg)}: roundoff-limited stop, best point kept; "

    alg = getattr(nlopt, algorithm)
    note = ""
    if algorithm.startswith("GN_"):
        note += run(alg, x0, 3000, 1e-8, 1e-12)
        note += run(nlopt.LN_BOBYQA, best["x"], 20000, 1e-12, 1e-14)
    else:
        note += run(alg, x0, 20000, 1e-12, 1e-14)
    return best["x"], best["f"], best["n"], note


def hessian_well_conditioned(chimes_py, sc, x, rel_step=1e-3):
    """Central-difference Hessian of the scenario objective as a function of the (δ, R) parameters at the
    native point `x` (δ → Cw through chimes' eq. 25 when the scenario frees Cw)."""
    names, w, _ = well_conditioned(chimes_py, sc, x)
    lo = np.array([b[0] for b in sc.bounds])
    hi = np.array([b[1] for b in sc.bounds])
    native = list(sc.names)

    def to_native(wv):
        y = np.array(wv, dtype=float)
        if CW in native and R in native:
            i, j = native.index(CW), native.index(R)
            _, _, r = cw_r_reff(chimes_py, sc, x)
            y[i] = wv[i] / chimes_py.optical_depth(1.0, wv[j], r)
        return y

    def g(wv):
        return sc.objective(to_native(wv))

    _, wlo, _ = well_conditioned(chimes_py, sc, lo)
    _, whi, _ = well_conditioned(chimes_py, sc, hi)
    h = rel_step * np.abs(whi - wlo)
    n = len(w)
    H = np.zeros((n, n))
    for a in range(n):
        for b in range(n):
            ea, eb = np.eye(n)[a] * h[a], np.eye(n)[b] * h[b]
            H[a, b] = (g(w + ea + eb) - g(w + ea - eb) - g(w - ea + eb) + g(w - ea - eb)) / (4 * h[a] * h[b])
    return H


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


@pytest.mark.parametrize("rel", SCENARIOS)
def test_chimes_fit_matches_nlopt_best(chimes_py, scenario, rel):
    sc = scenario(rel)
    res = sc.fit()
    xc, fc = np.array(res["parameters"]), res["objective"]
    cov = sc.identifiability(xc)["covariance"]
    names, wc, wcov = well_conditioned(chimes_py, sc, xc, cov)
    sigma = np.sqrt(np.diag(wcov))
    H = hessian_well_conditioned(chimes_py, sc, xc)
    lines = [f"{rel}: chimes {res['solver']} ({res['evaluations']} evaluations) x={xc.tolist()} "
             f"f={fc:.15g}; in {names}: {wc.tolist()}, σ = {sigma.tolist()}"]
    runs = {}
    for algorithm in ALGORITHMS:
        xn, fn, evals, note = nlopt_minimise(sc, algorithm, sc.start)
        _, wn, _ = well_conditioned(chimes_py, sc, xn)
        d = wc - wn
        runs[algorithm] = (fn, wn, d)
        lines.append(f"  nlopt {algorithm:12s} ({evals:5d} evaluations) x={xn.tolist()} f={fn:.15g} "
                     f"(chimes − nlopt)/nlopt = {(fc - fn) / fn:+.3e}; Δ/σ = {(d / sigma).round(4).tolist()}; "
                     f"½ΔᵀHΔ/f = {0.5 * d @ H @ d / fc:.2e} {note}")
    best = min(runs, key=lambda a: runs[a][0])
    fn, wn, d = runs[best]
    level = 0.5 * d @ H @ d / fc
    lines.append(f"  nlopt best: {best}; relative objective difference {(fc - fn) / fn:+.3e} (tolerance 1e-6), "
                 f"½ΔᵀHΔ/f = {level:.2e} (tolerance {4 * REL_OBJECTIVE:.0e})")
    report = "\n".join(lines)
    print(report)
    assert abs(fc - fn) <= REL_OBJECTIVE * fn, report
    assert fc - fn <= REL_WORSE * fn, report
    assert level <= 4 * REL_OBJECTIVE, report


def test_lut_optimum_is_the_direct_model_optimum(chimes_py, scenario):
    """The scenario fits on a LUT; LN_BOBYQA on the direct (embedded) model, started at the chimes optimum,
    finds the direct model's optimum: the LUT optimum must lie in its 1e-6 level set as well."""
    rel = "selene/fit_tau.toml"
    sc = scenario(rel)
    direct = chimes_py.Scenario.from_toml(str(sc.path), no_lut=True)
    res = sc.fit()
    xc = np.array(res["parameters"])
    lo = np.array([b[0] for b in sc.bounds])
    hi = np.array([b[1] for b in sc.bounds])
    o = nlopt.opt(nlopt.LN_BOBYQA, sc.dim)
    o.set_lower_bounds(lo)
    o.set_upper_bounds(hi)
    o.set_min_objective(lambda x, grad: direct.objective(x))
    o.set_initial_step(list(0.01 * (hi - lo)))
    o.set_xtol_rel(1e-8)
    o.set_ftol_rel(1e-12)
    o.set_maxeval(300)
    xd = np.array(o.optimize(list(xc)))
    fd, fc = o.last_optimum_value(), direct.objective(xc)
    d = xc - xd
    H = hessian_well_conditioned(chimes_py, sc, xc)
    level = 0.5 * d @ H @ d / fd
    report = (f"{rel}: LUT optimum {xc.tolist()} (direct objective {fc:.15g}); direct optimum {xd.tolist()} "
              f"f={fd:.15g} ({o.get_numevals()} evaluations); relative difference {(fc - fd) / fd:+.3e}; "
              f"½ΔᵀHΔ/f = {level:.2e}")
    print(report)
    assert (fc - fd) <= REL_OBJECTIVE * fd, report
    assert level <= 4 * REL_OBJECTIVE, report
