#!/usr/bin/env python3
"""Regularised slant-path refit of the gas band model, and its evaluation against 6S (NOT the shipped table).

Fits per-gas Malkmus parameters B0 (at 1013 hPa) and weak-line scale c per 2.5-nm cell (centres 400, 402.5, ...,
2500 nm), the parameters of chimes::atmosphere::gas, so that the REPTRAN optical thickness
(luts/data/gas_tau_reptran_fine_hgrs.csv, samples 1 cm-1 apart) reproduces 6SV1.1's band-model transmittances
along 42 slant and two-way paths (luts/data/gas_transmittance_6sv11_slant.csv, made by luts/scripts/sixs_gas_slant.py;
14 cases x sun->ground, ground->sensor, two-way). The shipped table, luts/gas_malkmus_6s_fit.csv, is still the
vertical fit of luts/scripts/fit_gas_malkmus.py: every variant of this refit tried so far misses one of the 2 %
p95 limits of tests/atmosphere_vs_6s.rs by 0.006-0.04 % (docs/atmosphere.md, "Slant-path refit").

Model (the same as chimes::atmosphere::gas):
    T(path, bin) = mean over the bin of exp(-sum_g M(c_g k_gi u_g, B_g)),
    M(x, B) = (pi B / 2) (sqrt(1 + 4 x / (pi B)) - 1)  (Malkmus 1967),  B = B0 p_eff / 1013 hPa,
u the absorber amount along the path and p_eff its Curtis-Godson pressure, computed as chimes computes them.
Cost per cell and gas (gases fitted in turn, H2O first, on the product of the gases so far, as 6S multiplies
per-gas band values), least squares on T over the 42 paths (two-way counted twice, each atmosphere counted
once however many cases it has):
  * the cell mean against 6S's mean of its 0.5-nm samples in the cell;
  * in window cells (6S T of all gases > 0.9 at every sample of the cell, per path) the three 1-nm sub-bins
    (centre -0.5, 0, +0.5 nm) and the whole cell against 6S's single value at their centre (weights FIT_ALPHA,
    FIT_GAMMA; default 1): a monochromatic comparison is a 1-nm output bin against one 6S run, and 6S's 10 cm-1
    band at 1650 nm holds CH4 lines that REPTRAN puts outside the 1-nm bin (without these terms the two-way T
    of that bin is 0.986 against 6S's 0.966);
  * optional half-cell terms against 6S's means over the half cells (FIT_BETA, default 0: they made the
    10-nm in-band means worse);
  * a smoothness penalty FIT_LAM_B (ln B0_j - ln B0_j+-1)^2 + FIT_LAM_C (ln c_j - ln c_j+-1)^2 (default 1e-7
    each, in units of T^2) and 1e-8 (ln c)^2, solved by red-black Gauss-Seidel sweeps (FIT_SWEEPS, 3) of
    per-cell grid searches (B0 1e-5..1e4, c 0.1..10): it fixes (B0, c) where the data do not (weak cells: T
    depends on c only; windows: neither is determined).
Printed: cell-mean error, 1-nm bins against 6S in windows (6S two-way T > 0.9 within +-2.5 nm) overall and per
range, the vertical check of tests/atmosphere_optics.rs, the in-band 10-nm windows and the 10-nm-grid window
rows of tests/atmosphere_vs_6s.rs (gas part only). Output bins are evaluated as overlap-weighted means (each
REPTRAN sample standing for the interval between the midpoints to its neighbours); chimes' GasBins takes the
plain mean of the samples inside a bin, which differs by up to ~5 % in 10-nm means at 2400-2500 nm.

Usage (repository root; numpy; ~2.5 min):
    python3 luts/scripts/fit_gas_malkmus_slant.py [OUT.csv]      refit, write the table to OUT.csv if given
    FIT_LOAD=luts/gas_malkmus_6s_fit.csv python3 luts/scripts/fit_gas_malkmus_slant.py   evaluate a table
"""
import sys

import numpy as np

sys.path.insert(0, __import__("os").path.dirname(__import__("os").path.abspath(__file__)))
from gas_model import D, paths, read, slant_table  # noqa: E402  (AFGL profiles and path amounts as chimes computes them)


# --- data ---
h, r = read(D + "gas_tau_reptran_fine_hgrs.csv")
rep = np.array(r, float)
wl = rep[:, 0]
col = {n: rep[:, h.index(n)] for n in h[1:]}

six, six_cols = slant_table()
cases = list(six)
wl6 = six[cases[0]][:, 0]
case_paths = {c: paths(c[0], float(c[1]), float(c[2]), float(c[3])) for c in cases}

GASES = {"h2o": "tau_h2o", "co2": "tau_co2", "o2": "tau_o2", "ch4": "tau_ch4", "o3": "tau_o3",
         "n2o": "tau_n2o", "co": "tau_co"}
DIRS = ("down", "up", "total")
HALF = 1.25  # half width of a fit cell, nm (cells 2.5 nm wide, centred on 400, 402.5, ..., 2500 nm)
CENTRES = np.arange(400.0, 2500.0 + 1e-9, HALF * 2)
import os  # noqa: E402  (overrides: FIT_ALPHA, FIT_BETA, FIT_GAMMA, FIT_LAM_B, FIT_LAM_C, FIT_SWEEPS, FIT_LOAD)
ALPHA = float(os.environ.get("FIT_ALPHA", 1.0))  # weight of the 1-nm sub-bin terms (window cells)
BETA = float(os.environ.get("FIT_BETA", 0.0))  # weight of the half-cell terms (all cells)
GAMMA = float(os.environ.get("FIT_GAMMA", 1.0))  # weight of the whole cell against 6S's sample at its centre
HALF_ = 1.25
# sub-intervals of a cell (nm from its centre), their kind and weight against the cell-mean term:
#  "mean": half cells, against 6S's overlap-weighted mean over the same interval (every 10-nm window
#          [c0 - 5, c0 + 5], c0 a multiple of 10, is 8 half cells, so these make its mean follow 6S);
#  "sample": 1-nm bins, against 6S's single value at their centre, in window cells only (what the
#          monochromatic comparisons of the tests do: a 1-nm output bin against one 6S run)
SUB = [(-1.25, 0.0, "mean", BETA / 2), (0.0, 1.25, "mean", BETA / 2)] + [
    (o - 0.5, o + 0.5, "sample", ALPHA / 3) for o in (-0.5, 0.0, 0.5)] + [(-HALF_, HALF_, "sample", GAMMA)]
LAM_B, LAM_C, LAM_0 = float(os.environ.get("FIT_LAM_B", 1e-7)), float(os.environ.get("FIT_LAM_C", 1e-7)), 1e-8  # smoothness of ln B0 and ln c between neighbouring cells; prior on ln c
LOGB = (np.log(1e-5), np.log(1e4))  # B0 search range; B0 = 1e4 is linear for every path here (x << pi B / 4)
LOGC = (np.log(0.1), np.log(10.0))
SWEEPS = int(os.environ.get("FIT_SWEEPS", 3))

# cell membership: nearest centre (ties to the lower one, as the Rust rule); wavelength-uniform weights (the
# sample spacing) for the cell means, plain means for the 1-nm sub-bins (as chimes' output bins)
owner = np.clip(np.searchsorted((CENTRES[1:] + CENTRES[:-1]) / 2, wl, side="left"), 0, len(CENTRES) - 1)
inside = np.abs(wl - CENTRES[owner]) <= HALF + 1e-9
# each REPTRAN sample stands for its interval [EDGE[i], EDGE[i + 1]] (midpoints to its neighbours), and every
# mean over wavelength is an overlap-weighted mean, as chimes::atmosphere::gas::GasBins computes it
EDGE = np.concatenate([[wl[0] - 0.5 * (wl[1] - wl[0])], 0.5 * (wl[1:] + wl[:-1]), [wl[-1] + 0.5 * (wl[-1] - wl[-2])]])


def overlap(i, lo, hi):
    """Length of sample i's interval inside [lo, hi]."""
    return np.maximum(np.minimum(EDGE[i + 1], hi) - np.maximum(EDGE[i], lo), 0.0)


def window_samples(max_per_window):
    """[cell, slot] sample indices, cell-mean weights and [sub-bin, cell, slot] 1-nm sub-bin weights; cells with
    more samples than max_per_window (REPTRAN is 1 cm-1 apart, ~150 samples per cell at 400 nm) are thinned to
    every n-th sample for the search."""
    full = [np.nonzero(inside & (owner == j))[0] for j in range(len(CENTRES))]
    members = [m[:: max(1, -(-len(m) // max_per_window))] for m in full]
    nmax = max(len(m) for m in members)
    idx = np.zeros((len(CENTRES), nmax), int)
    w = np.zeros((len(CENTRES), nmax))
    ws = np.zeros((len(SUB), len(CENTRES), nmax))
    for j, m in enumerate(members):
        idx[j, : len(m)] = m
        c = CENTRES[j]
        # thinned cells (dense samples) stand for their neighbours: weights by sample spacing there
        # cell means: over the intervals of the samples the cell owns (their parameters are the cell's)
        w[j, : len(m)] = np.diff(EDGE)[m] if len(m) == len(full[j]) else np.gradient(wl)[m]
        for s, (lo, hi, _, _) in enumerate(SUB):
            ws[s, j, : len(m)] = (overlap(m, c + lo, c + hi) if len(m) == len(full[j])
                                  else np.gradient(wl)[m] * ((wl[m] >= c + lo) & (wl[m] < c + hi)))
    ws /= np.maximum(ws.sum(axis=2, keepdims=True), 1e-300)
    return idx, w / np.maximum(w.sum(axis=1, keepdims=True), 1e-300), ws


IDX, W, WS = window_samples(60)
nmax = IDX.shape[1]

# 6S cell means: the 0.5-nm samples within (centre - 1.25, centre + 1.25), equal weights (each stands for 0.5 nm)
TW = np.zeros((len(CENTRES), len(wl6)))
for j, c in enumerate(CENTRES):
    TW[j, np.nonzero(np.abs(wl6 - c) < HALF)[0]] = 1.0 / np.count_nonzero(np.abs(wl6 - c) < HALF)
# 6S targets of the sub-intervals: overlap-weighted means of its 0.5-nm samples (each standing for +-0.25 nm), or
# its single sample at the centre
TS = np.zeros((len(SUB), len(CENTRES), len(wl6)))
SUBOK = np.zeros((len(SUB), len(CENTRES)), bool)  # 6S covers the interval (not below 400 / above 2500 nm)
for s, (lo, hi, kind, _) in enumerate(SUB):
    for j, c in enumerate(CENTRES):
        if kind == "sample":
            i = np.nonzero(np.abs(wl6 - (c + 0.5 * (lo + hi))) < 1e-6)[0]
            TS[s, j, i] = 1.0
            SUBOK[s, j] = len(i) == 1
        else:
            ov = np.maximum(np.minimum(wl6 + 0.25, c + hi) - np.maximum(wl6 - 0.25, c + lo), 0.0)
            SUBOK[s, j] = abs(ov.sum() - (hi - lo)) < 1e-6
            TS[s, j] = ov / max(ov.sum(), 1e-300)


def six_prod(gases, d_only=None):
    """[point, 6S wavelength] product of the per-gas 6S transmittances of gases."""
    out = []
    for c in cases:
        for d in DIRS:
            prod = np.ones(len(wl6))
            for g in gases:
                prod *= six[c][:, six_cols.index(f"t_{g}_{d}")]
            out.append(prod)
    return np.array(out)


POINTS = [(c, d) for c in cases for d in DIRS]
# window cells per path: 6S's transmittance of all gases > 0.9 at every 0.5-nm sample of the cell. Only there do
# the 1-nm sub-bins enter the cost (the monochromatic comparisons are made in windows; inside bands a single
# (B0, c) per cell cannot follow 6S's piecewise-constant bands at 1 nm, and the cell means are what counts)
_all = np.array([[six[c][:, six_cols.index(f"t_all_{d}")] for d in DIRS] for c in cases]).reshape(len(POINTS), -1)
WINDOW = np.array([[(_all[p][TW[j] > 0] > 0.9).all() for p in range(len(POINTS))] for j in range(len(CENTRES))])
# cells whose centre 6S sample has T > 0.9 on that path (the criterion of the monochromatic test rows)
CENTRE_WINDOW = np.array([_all[:, np.argmin(np.abs(wl6 - c))] > 0.9 for c in CENTRES])
TWO = np.array([d == "total" for _, d in POINTS])
# two-way paths count double, and every atmosphere counts the same however many cases it has (MLS and tropical
# three, the dry midlatitude and subarctic winter one each): one (B0, c) per cell then spreads its curve-of-growth
# error over the whole 0.4-8 g cm-2 H2O range instead of favouring the wetter cases (the error is systematic in
# saturated H2O cells: ours too opaque for dry paths, too transparent for wet ones), and 6S's ozone, whose
# absorption per cm-atm differs between its atmospheres, is fitted evenly across 0.25-0.48 cm-atm
NCASE = {a: sum(1 for c in cases if c[0] == a) for a in {c[0] for c in cases}}
WPT = (1.0 + TWO) * np.array([1.0 / NCASE[c[0]] for c, _ in POINTS])
tau_prev = np.zeros((len(CENTRES), len(POINTS), nmax))  # optical depth of the gases already fitted


def malkmus_tau(k, logb, logc, amt, pe):
    """k [cell, s]; logb, logc [cell]; amt, pe [point] -> tau [cell, point, s]."""
    c = np.exp(logc)[:, None, None]
    beta = np.exp(-logb)[:, None, None]
    x = c * amt[None, :, None] * k[:, None, :]
    f = 4.0 / np.pi * beta / pe[None, :, None]
    return 2 * x / (1 + np.sqrt(1 + x * f))


def amounts(g):
    amt = np.array([case_paths[c][g][d][0] for c, d in POINTS])
    pe = np.array([case_paths[c][g][d][1] / case_paths[c][g][d][0] / 1013.0 if case_paths[c][g][d][0] > 0 else 1.0
                   for c, d in POINTS])
    return amt, pe


def fit_gas(g, done):
    """(B0, c) per cell for gas g on top of the gases already fitted: least squares on the cell means and 1-nm
    sub-bins of T over the 42 paths, plus a smoothness penalty on ln B0 and ln c between neighbouring cells
    (red-black Gauss-Seidel sweeps of per-cell grid searches), which fixes (B0, c) where the data do not
    (weak cells: T depends on c only; windows: neither is well determined)."""
    k = np.maximum(col[GASES[g]], 0.0)[IDX] * (W > 0)
    amt, pe = amounts(g)
    prod = six_prod(done + [g])
    tc = (TW @ prod.T)  # [cell, point]
    ts = np.einsum("sjw,pw->sjp", TS, prod)
    solo = TW @ six_prod([g]).T
    active = np.nonzero((k.max(axis=1) > 0) & (solo.min(axis=1) < 0.99995))[0]
    n = len(active)
    Ka, Wa, Pa = k[active], W[active], tau_prev[active]
    WSa, TCa, TSa = WS[:, active], tc[active], ts[:, active]
    OKa = SUBOK[:, active][:, :, None] * np.array(
        [(WINDOW[active] if hi - lo < 2 * HALF - 1e-9 else CENTRE_WINDOW[active]) if kind == "sample"
         else np.ones_like(WINDOW[active]) for lo, hi, kind, _ in SUB])
    OKa = OKa * np.array([wt for _, _, _, wt in SUB])[:, None, None]  # [sub, cell, point] weights
    # neighbours within the active set (cells next to each other on the grid)
    pos = {j: a for a, j in enumerate(active)}
    left = np.array([pos.get(j - 1, -1) for j in active], int)
    right = np.array([pos.get(j + 1, -1) for j in active], int)

    def data_cost(sel, logb, logc):
        tau = malkmus_tau(Ka[sel], logb, logc, amt, pe)
        e = np.exp(-(tau + Pa[sel]))
        ec = (e * Wa[sel][:, None, :]).sum(axis=2) - TCa[sel]
        cost = ec * ec
        for s in range(len(SUB)):
            es = (e * WSa[s, sel][:, None, :]).sum(axis=2) - TSa[s, sel]
            cost = cost + OKa[s, sel] * es * es
        return (WPT * cost).mean(axis=1)

    def cost(sel, logb, logc, lb, lc, smooth):
        e = data_cost(sel, logb, logc) + LAM_0 * logc ** 2
        if smooth:
            for nb in (left[sel], right[sel]):
                m = nb >= 0
                e = e + m * (LAM_B * (logb - lb[nb]) ** 2 + LAM_C * (logc - lc[nb]) ** 2)
        return e

    def search(sel, lb, lc, smooth):
        m_ = len(sel)
        bb, bc = lb[sel].copy(), lc[sel].copy()
        best = cost(sel, bb, bc, lb, lc, smooth)
        for vb in np.linspace(*LOGB, 13):
            for vc in np.linspace(*LOGC, 13):
                e = cost(sel, np.full(m_, vb), np.full(m_, vc), lb, lc, smooth)
                m = e < best
                best[m], bb[m], bc[m] = e[m], vb, vc
        for db, dc in ((0.4, 0.1), (0.13, 0.033), (0.045, 0.011)):
            b0, c0 = bb.copy(), bc.copy()
            for ib in range(-3, 4):
                for ic in range(-3, 4):
                    vb = np.clip(b0 + ib * db, *LOGB)
                    vc = np.clip(c0 + ic * dc, *LOGC)
                    e = cost(sel, vb, vc, lb, lc, smooth)
                    m = e < best
                    best[m], bb[m], bc[m] = e[m], vb[m], vc[m]
        return bb, bc

    lb, lc = np.full(n, LOGB[1]), np.zeros(n)
    allc = np.arange(n)
    lb, lc = search(allc, lb, lc, False)
    for _ in range(SWEEPS):
        for parity in (0, 1):
            sel = allc[active % 2 == parity]
            lb[sel], lc[sel] = search(sel, lb, lc, True)
    B0 = np.full(len(CENTRES), 1e4)
    C = np.ones(len(CENTRES))
    # cells where REPTRAN has this gas but 6S has none (T = 1 on every path): absorption switched off (c = 0)
    C[(k.max(axis=1) > 0) & (solo.min(axis=1) >= 0.99995)] = 0.0
    B0[active], C[active] = np.exp(lb), np.exp(lc)
    tau_prev[active] += malkmus_tau(Ka, lb, lc, amt, pe)
    e = np.exp(-(tau_prev[active]))
    err = np.abs((e * Wa[:, None, :]).sum(axis=2) - TCa) if n else np.zeros((1, len(POINTS)))
    return B0, C, (float(np.sqrt((err ** 2).mean())), float(err[:, TWO].max()), float(err.max()))


out = {"wavelength_nm": CENTRES}
rms = {}
done = []
LOAD = os.environ.get("FIT_LOAD")  # evaluate a parameter table instead of fitting (its own cell centres)
if LOAD:
    hl, rl = read(LOAD)
    tab = np.array([[float(v) for v in x] for x in rl])
    for g in GASES:
        for pre in ("b0_", "c_"):
            out[pre + g] = np.interp(CENTRES, tab[:, 0], tab[:, hl.index(pre + g)])
            out[pre + g] = np.where(np.isnan(out[pre + g]), 1e4, out[pre + g])
    GASES_FIT = []
else:
    GASES_FIT = list(GASES)
for g in GASES_FIT:
    B0, C, st = fit_gas(g, done)
    done.append(g)
    out["b0_" + g], out["c_" + g] = B0, C
    rms[g] = st
    print(g, "rms %.4f, max two-way %.4f, max %.4f (cell-mean T of the gases so far)" % st, flush=True)


# --- error of the full model (all gases, every REPTRAN sample with its own cell's parameters, as chimes) ---
def model_samples(paths_list):
    """[path, sample] transmittance of all gases at every REPTRAN sample; paths_list: per gas (amt, pe) arrays."""
    tau = 0.0
    for g in GASES:
        k = np.maximum(col[GASES[g]], 0.0)
        amt, pe = paths_list[g]
        b, c = out["b0_" + g][owner], out["c_" + g][owner]
        x = c[None, :] * amt[:, None] * k[None, :]
        tau = tau + 2 * x / (1 + np.sqrt(1 + x * 4.0 / np.pi / b[None, :] / pe[:, None]))
    return np.exp(-tau)


def bins(ts, centres, width):
    """chimes' GasBins: overlap-weighted mean of the samples over [l - w/2, l + w/2] (clipped to the table)."""
    F = np.concatenate([np.zeros((ts.shape[0], 1)), np.cumsum(ts * np.diff(EDGE), axis=1)], axis=1)
    lo = np.clip(centres - width / 2, EDGE[0], EDGE[-1])
    hi = np.clip(centres + width / 2, EDGE[0], EDGE[-1])
    return np.array([(np.interp(hi, EDGE, f) - np.interp(lo, EDGE, f)) for f in F]) / (hi - lo)


T_S = model_samples({g: amounts(g) for g in GASES})
T6 = six_prod(list(GASES))
one_nm = bins(T_S, wl6, 1.0)  # [point, wl6]: 1-nm bins centred on 6S's wavelengths
err_1nm = one_nm - T6
# cell means as fitted (wavelength-uniform mean of the samples of each cell) against 6S's cell means
_wi = np.diff(EDGE)
_num = np.array([np.bincount(owner[inside], weights=(t * _wi)[inside], minlength=len(CENTRES)) for t in T_S])
_den = np.bincount(owner[inside], weights=_wi[inside], minlength=len(CENTRES))
err_cell = (_num / np.maximum(_den, 1e-300) - (TW @ T6.T).T).T  # [cell, point], over the samples each cell owns
print("all gases: cell-mean T rms %.4f, max two-way %.4f, max %.4f" % (np.sqrt((err_cell ** 2).mean()),
      np.abs(err_cell[:, TWO]).max(), np.abs(err_cell).max()))
for j in np.argsort(-np.abs(err_cell[:, TWO]).max(axis=1))[:6]:
    print("  worst two-way cell %g nm: %+.4f" % (CENTRES[j], err_cell[j, TWO][np.argmax(np.abs(err_cell[j, TWO]))]))
# windows: 1-nm bins where 6S's two-way T > 0.9 (the monochromatic comparisons of the tests)
# (a window sample: 6S's two-way T > 0.9 at every 6S sample within +-2.5 nm, i.e. not at a 6S band edge, where
# 6S's bands, piecewise constant over 0.2-10 nm, and REPTRAN's 1-cm-1 lines do not line up)
edge = np.ones_like(T6, bool)
for sh in range(-5, 6):
    edge &= np.roll(T6, sh, axis=1) > 0.9
win = edge & TWO[:, None] & (wl6[None, :] > 403) & (wl6[None, :] < 2497)
aw = np.abs(err_1nm[win])
WINDOW_STATS = (float(aw.max()), float(np.percentile(aw, 99)), float(np.percentile(aw, 95)))
print("windows (6S two-way T > 0.9 within +-2.5 nm), 1-nm bins vs 6S samples: max |dT| %.4f, p99 %.4f, p95 %.4f"
      % WINDOW_STATS)
for lo_nm, hi_nm in ((400, 700), (700, 1000), (1000, 1300), (1450, 1780), (1600, 1700), (1950, 2500)):
    m = win & (wl6[None, :] >= lo_nm) & (wl6[None, :] <= hi_nm)
    if m.any():
        i = np.argmax(np.abs(np.where(m, err_1nm, 0)))
        p, w_ = np.unravel_index(i, err_1nm.shape)
        print("  %4d-%4d nm: max |dT| %.4f (%s %g nm: ours %.4f, 6S %.4f)" % (lo_nm, hi_nm, np.abs(err_1nm[m]).max(),
              "/".join(str(x) for x in POINTS[p][0][:3]), wl6[w_], one_nm[p, w_], T6[p, w_]))
sel = [i for i, (c, d) in enumerate(POINTS) if c[0] == "MLS" and c[1] == "37.5" and d == "total"][0]
for w_ in (1650.0, 2200.0):
    i = int(np.argmin(np.abs(wl6 - w_)))
    print("  MLS Selene two-way at %g nm: 1-nm bin %.4f, 2.5-nm bin %.4f, 6S %.4f" % (w_, one_nm[sel, i],
          bins(T_S[sel:sel + 1], np.array([w_]), 2.5)[0, 0], T6[sel, i]))

# the vertical check of tests/atmosphere_optics.rs: 2.5-nm bins on 6S's vertical grid, 10-nm means (4 cells)
hv, rv = read(D + "gas_transmittance_6sv11_vertical.csv")
worst_v = 0.0
for name6, atm in (("midlat_summer", "MLS"), ("subarctic_winter", "SAW"), ("tropical", "TRO"), ("us62", "US62_h2o1.424")):
    rows = np.array([[float(v) for v in x[1:]] for x in rv if x[0] == name6])
    pv = paths(atm, 0.0, 0.0, -1.0)
    tv = model_samples({g: (np.array([pv[g]["down"][0]]), np.array([pv[g]["down"][1] / max(pv[g]["down"][0], 1e-300) / 1013.0]))
                        for g in GASES})
    ours = bins(tv, rows[:, 0], 2.5)[0]
    t6v = rows[:, hv.index("t_global_gas") - 1]
    n4 = len(ours) // 4 * 4
    d = np.abs(ours[:n4].reshape(-1, 4).mean(axis=1) - t6v[:n4].reshape(-1, 4).mean(axis=1))
    d = np.concatenate([d, [abs(ours[n4:].mean() - t6v[n4:].mean())]]) if n4 < len(ours) else d
    worst_v = max(worst_v, d.max())
    print("vertical %s: 10-nm mean |dT| %.4f, worst %.4f at %g nm" % (name6, d.mean(), d.max(), rows[4 * np.argmax(d), 0]))
print("vertical worst 10-nm |dT| %.4f" % worst_v)

names = ["wavelength_nm"] + [f"{p}_{g}" for g in ("h2o", "o3", "ch4", "o2", "co2", "n2o", "co") for p in ("b0", "c")]
with open(sys.argv[1] if len(sys.argv) > 1 else os.devnull, "w") as f:
    f.write("# Malkmus band-model correction of REPTRAN gas optical thickness per 2.5-nm cell (centres), fitted to 6SV1.1\n")
    f.write("# band-model transmittances along 42 slant and two-way paths (luts/data/gas_transmittance_6sv11_slant.csv: 14 cases x down/up/two-way):\n")
    f.write("# cell means of 0.5-nm samples and 1-nm sub-bins against 6S's value at their centre, with a smoothness penalty on ln B0, ln c\n")
    f.write("# generated by luts/scripts/fit_gas_malkmus_slant.py from luts/data/gas_tau_reptran_fine_hgrs.csv\n")
    f.write("# T = mean_i exp(-sum_g M(c k_i u, B)), M(x,B) = (pi B/2)(sqrt(1+4x/(pi B))-1), B = b0 * p_eff/1013 hPa\n")
    f.write("# fit |T - T_6S| of 2.5-nm cell means over the 42 paths, gases cumulated in fit order (rms / max two-way / max): "
            + "; ".join(f"{g} {a:.4f}/{b:.4f}/{m:.4f}" for g, (a, b, m) in rms.items()) + "\n")
    f.write("# all gases: cell means rms %.4f, max two-way %.4f, max %.4f; 1-nm bins where 6S two-way T > 0.9: max |dT| %.4f, p99 %.4f, p95 %.4f\n"
            % ((np.sqrt((err_cell ** 2).mean()), np.abs(err_cell[:, TWO]).max(), np.abs(err_cell).max()) + WINDOW_STATS))
    f.write(",".join(names) + "\n")
    for j in range(len(CENTRES)):
        f.write(",".join(f"{out[n][j]:.6g}" for n in names) + "\n")

# the in-band windows of tests/atmosphere_vs_6s.rs (MLS, Selene geometry): 10-nm means of the two-way gas T,
# ours from 1-nm bins c0-5 ... c0+5 (half weight at the ends), 6S the trapezoid mean of its 0.5-nm samples; the
# white-panel radiance there is ~ proportional to this T, so these ratios are the gas part of that test's errors
_, ri = read("tests/data/sixs_inband_10nm_mls_aot0p2.csv")
inband = sorted({float(x[0]) for x in ri})
ratio = []
for c0 in inband:
    ws = np.arange(c0 - 5.0, c0 + 5.0 + 1e-9, 1.0)
    wt = np.where(np.abs(ws - c0) > 4.5, 0.5, 1.0)
    ours = (bins(T_S[sel:sel + 1], ws, 1.0)[0] * wt).sum() / wt.sum()
    m = (wl6 >= c0 - 5 - 1e-9) & (wl6 <= c0 + 5 + 1e-9)
    t6w = np.trapezoid(T6[sel, m], wl6[m]) / 10.0
    ratio.append(ours / t6w - 1)
ratio = np.array(ratio)
print("in-band windows (MLS Selene two-way gas T, 10-nm means): %d of %d within 5 %%, worst: %s" % (
      (np.abs(ratio) < 0.05).sum(), len(ratio),
      ", ".join("%g %+.3f" % (inband[i], ratio[i]) for i in np.argsort(-np.abs(ratio))[:6])))

# the monochromatic rows of tests/atmosphere_vs_6s.rs (6S every 10 nm, Tg > 0.9 at lambda and lambda +- 10 nm,
# Selene geometry, MLS / SAS / US62 at 1 and 2 g cm-2): relative error of our two-way gas T averaged as that test
# averages its 1-nm bins (lambda - 1, lambda, lambda + 1: [lambda - 1.5, lambda + 1.5]) against 6S's sample
rel = []
for i, (c, d) in enumerate(POINTS):
    if c[1:] != ("37.5", "0.0", "0.944") or d != "total" or c[0] not in ("MLS", "SAS", "US62_h2o1.0", "US62_h2o2.0"):
        continue
    for w in np.arange(410.0, 2491.0, 10.0):
        js = [int(np.argmin(np.abs(wl6 - x))) for x in (w - 10, w, w + 10)]
        if min(T6[i, js]) > 0.9:
            rel.append((abs(bins(T_S[i:i + 1], np.array([w]), 3.0)[0, 0] / T6[i, js[1]] - 1), c[0], w))
rel.sort(reverse=True)
ra = np.array([r[0] for r in rel])
print("10-nm grid, 6S Tg > 0.9 at +-10 nm (%d rows): |dT/T| p95 %.4f, > 1 %%: %d, > 1.5 %%: %d, worst %s" % (
      len(ra), np.percentile(ra, 95), (ra > 0.01).sum(), (ra > 0.015).sum(),
      ", ".join("%s %g %.3f" % (a, w, e) for e, a, w in rel[:8])))
for w in [float(x) for x in os.environ.get("FIT_PROBE", "").split(",") if x]:
    j = int(np.argmin(np.abs(wl6 - w)))
    print("probe %g nm (two-way, 3-nm mean vs 6S sample):" % w, " ".join(
        "%s%s:%.4f/%.4f" % (c[0][:6], c[1][:2], bins(T_S[i:i + 1], np.array([w]), 3.0)[0, 0], T6[i, j])
        for i, (c, d) in enumerate(POINTS) if d == "total" and c[3] == "0.944"))
