#!/usr/bin/env python3
"""Regenerate luts/gas_malkmus_6s_fit.csv: per-gas Malkmus line-shape parameter B0 (at 1013 hPa) and weak-line
scale c per 2.5-nm cell (centres 400, 402.5, ..., 2500 nm) that make the REPTRAN optical thickness
(luts/data/gas_tau_reptran_fine_hgrs.csv, samples 1 cm-1 apart) reproduce 6SV1.1's band-model transmittances
along slant and two-way paths (luts/data/gas_transmittance_6sv11_slant.csv, made by luts/scripts/sixs_gas_slant.py),
as cell means.

Model evaluated (the same as chimes::atmosphere::gas):
    T(path, bin) = mean_{samples i in the bin} exp(-sum_g M(c_g k_gi u_g, B_g)),
    M(x, B) = (pi B / 2) (sqrt(1 + 4 x / (pi B)) - 1)  (Malkmus 1967),  B = B0 p_eff / 1013 hPa,
with u the absorber amount along the path and p_eff its Curtis-Godson absorber-weighted pressure, computed here
exactly as chimes computes them (AFGL profiles, exponential within layers, H2O/O3 scaled to the 6S columns),
and (B0, c) those of the cell whose centre is nearest to sample i.
Why cell means of 0.5-nm samples: 6S's "monochromatic" gas transmittance is piecewise constant over its bands
(0.2-10 nm; e.g. one value over 759-761 nm in the O2 A band, where REPTRAN has no line), so only band averages
are comparable; one 6S sample per cell (the old calibration) fits 6S's sampling, not its band means.
Target per cell: the mean of 6S's five samples 0.5 nm apart within the cell; ours: the wavelength-uniform mean of
the REPTRAN samples nearest to that centre (thinned to <= 60 per cell for the parameter search; the reported
error uses all samples). Each 6S run gives three paths per gas: sun -> ground (1/mu_s), ground -> sensor
(1/mu_v; below the aircraft only) and the combined two-way path (counted twice); 14 cases x 3 paths are fitted
together per cell by least squares on T, on a (B0, c) grid refined three times. Gases are fitted in turn (H2O
first) on the product of the gases so far, as 6S multiplies per-gas band values: overlaps (H2O + CO2 at
2000 nm, H2O + O2 at 690/760 nm, H2O + CH4 at 2300 nm) are fitted as 6S treats them.
Run from the repository root:  python3 luts/scripts/fit_gas_malkmus.py   (numpy; ~1 min)
"""
import numpy as np

D = "luts/data/"
AVOGADRO = 6.02214076e23


def read(path):
    rows = [l.strip() for l in open(path) if l.strip() and not l.startswith("#")]
    return rows[0].split(","), [r.split(",") for r in rows[1:]]


# --- AFGL profiles and the chimes column integrals (src/atmosphere/profiles.rs) ---
ha, ra = read(D + "afgl1986_profiles.csv")
VMR = {"h2o": 4, "o3": 5, "n2o": 6, "co": 7, "ch4": 8, "co2": 9, "o2": 10}  # columns of PROF rows
PROF = {}
for name in sorted({x[0] for x in ra}):
    PROF[name] = np.array([x[1:] for x in ra if x[0] == name], float)  # z, p, T, n, vmr...


def level(P, z):
    """Profile.at: log-linear p, n, n*vmr between nodes."""
    zz = P[:, 0]
    z = min(max(z, zz[0]), zz[-1])
    i = min(max(np.searchsorted(zz, z, side="right"), 1), len(zz) - 1) - 1
    a, b = P[i], P[i + 1]
    w = (z - a[0]) / (b[0] - a[0])

    def lg(x, y):
        return np.exp(np.log(max(x, 1e-300)) * (1 - w) + np.log(max(y, 1e-300)) * w)

    n = lg(a[3], b[3])
    out = {"p": lg(a[1], b[1]), "n": n}
    for g, j in VMR.items():
        out[g] = lg(a[j] * a[3], b[j] * b[3]) / n
    return out


def integrate(P, z1, z2, f):
    """Profile.integrate: f exponential between nodes (result per cm)."""
    if z2 <= z1:
        return 0.0
    nodes = [z1] + [z for z in P[:, 0] if z1 < z < z2] + [z2]
    s = 0.0
    for za, zb in zip(nodes[:-1], nodes[1:]):
        fa, fb = f(level(P, za)), f(level(P, zb))
        dz = (zb - za) * 1e5
        if fa > 0 and fb > 0 and abs(fa - fb) > 1e-9 * fa:
            s += dz * (fa - fb) / np.log(fa / fb)
        else:
            s += dz * 0.5 * (fa + fb)
    return s


def column(P, g, z1, z2):
    return integrate(P, z1, z2, lambda l: l["n"] * l[g] * 1e-6)


US76 = PROF["us_standard_1976"]
TOP = US76[-1, 0]
REF = {g: column(US76, g, 0.0, TOP) for g in ("o2", "co2", "n2o", "co")}
MOLAR = {"h2o": 18.015, "o3": 47.998, "ch4": 16.043}


def segment(P, z1, z2, h2o_scale, o3_scale):
    """GasColumns::segment: (u, pu) per gas between z1 and z2 (CO2 at the profile's 330 ppm)."""
    out = {}
    for g in ("h2o", "o3", "ch4", "o2", "co2", "n2o", "co"):
        u = column(P, g, z1, z2)
        pu = integrate(P, z1, z2, lambda l: l["p"] * l["n"] * l[g] * 1e-6)
        if g in MOLAR:
            f = 1e4 * MOLAR[g] * 1e-3 / AVOGADRO * {"h2o": h2o_scale, "o3": o3_scale}.get(g, 1.0)
        else:
            f = 1.0 / REF[g]
        out[g] = (u * f, pu * f)
    return out


# 6S cases -> (AFGL profile, H2O g cm-2, O3 cm-atm): 6S built-in columns (6SV1.1 manual / Py6S)
ATM = {
    "MLS": ("midlatitude_summer", 2.93, 0.319),
    "SAS": ("subarctic_summer", 2.10, 0.480),
    "US62_h2o1.0": ("us_standard_1976", 1.0, 0.319),
    "US62_h2o2.0": ("us_standard_1976", 2.0, 0.319),
    "TRO": ("tropical", 4.117, 0.247),
    "MLW": ("midlatitude_winter", 0.853, 0.395),
    "SAW": ("subarctic_winter", 0.419, 0.480),
    "US62_h2o1.424": ("us_standard_1976", 1.424, 0.344),  # 6S's US62 defaults (only for the vertical check)
}


def paths(atm, sza, vza, zs):
    name, w, o = ATM[atm]
    P = PROF[name]
    h2o_scale = w / (column(P, "h2o", 0.0, TOP) * 18.015 / AVOGADRO)
    o3_scale = o / (column(P, "o3", 0.0, TOP) / 2.6867801e19)
    top = P[-1, 0]
    full = segment(P, 0.0, top, h2o_scale, o3_scale)
    below = full if zs < 0 else segment(P, 0.0, zs, h2o_scale, o3_scale)
    ms, mv = 1 / np.cos(np.radians(sza)), 1 / np.cos(np.radians(vza))
    res = {}
    for g in full:
        d = (ms * full[g][0], ms * full[g][1])
        u = (mv * below[g][0], mv * below[g][1])
        res[g] = {"down": d, "up": u, "total": (d[0] + u[0], d[1] + u[1])}
    return res


# --- data ---
h, r = read(D + "gas_tau_reptran_fine_hgrs.csv")
rep = np.array(r, float)
wl = rep[:, 0]
col = {n: rep[:, h.index(n)] for n in h[1:]}

hs, rs = read(D + "gas_transmittance_6sv11_slant.csv")
cases = []
for x in rs:
    if tuple(x[:4]) not in cases:
        cases.append(tuple(x[:4]))
six = {}
for c in cases:
    rows = sorted(([float(v) for v in x[4:]] for x in rs if tuple(x[:4]) == c), key=lambda v: v[0])
    six[c] = np.array(rows)
wl6 = six[cases[0]][:, 0]
case_paths = {c: paths(c[0], float(c[1]), float(c[2]), float(c[3])) for c in cases}

GASES = {"h2o": "tau_h2o", "co2": "tau_co2", "o2": "tau_o2", "ch4": "tau_ch4", "o3": "tau_o3",
         "n2o": "tau_n2o", "co": "tau_co"}
DIRS = ("down", "up", "total")
HALF = 1.25  # half width of a fit cell, nm (cells 2.5 nm wide, centred on 400, 402.5, ..., 2500 nm)
CENTRES = np.arange(400.0, 2500.0 + 1e-9, HALF * 2)
SUB = (-0.5, 0.0, 0.5)  # centres of the 1-nm sub-bins of a cell, relative to the cell centre, nm
import os  # noqa: E402  (experiment overrides: FIT_ALPHA, FIT_LAM_B, FIT_LAM_C, FIT_SWEEPS)
ALPHA = float(os.environ.get("FIT_ALPHA", 1.0))  # weight of the 1-nm sub-bin terms against the cell-mean term
LAM_B, LAM_C, LAM_0 = float(os.environ.get("FIT_LAM_B", 1e-7)), float(os.environ.get("FIT_LAM_C", 1e-7)), 1e-8  # smoothness of ln B0 and ln c between neighbouring cells; prior on ln c
LOGB = (np.log(1e-5), np.log(1e4))  # B0 search range; B0 = 1e4 is linear for every path here (x << pi B / 4)
LOGC = (np.log(0.1), np.log(10.0))
SWEEPS = int(os.environ.get("FIT_SWEEPS", 3))

# cell membership: nearest centre (ties to the lower one, as the Rust rule); wavelength-uniform weights (the
# sample spacing) for the cell means, plain means for the 1-nm sub-bins (as chimes' output bins)
owner = np.clip(np.searchsorted((CENTRES[1:] + CENTRES[:-1]) / 2, wl, side="left"), 0, len(CENTRES) - 1)
inside = np.abs(wl - CENTRES[owner]) <= HALF + 1e-9
wsample = np.gradient(wl)


def window_samples(max_per_window):
    """[cell, slot] sample indices, cell-mean weights and [sub-bin, cell, slot] 1-nm sub-bin weights; cells with
    more samples than max_per_window (REPTRAN is 1 cm-1 apart, ~150 samples per cell at 400 nm) are thinned to
    every n-th sample for the search."""
    members = [np.nonzero(inside & (owner == j))[0] for j in range(len(CENTRES))]
    members = [m[:: max(1, -(-len(m) // max_per_window))] for m in members]
    nmax = max(len(m) for m in members)
    idx = np.zeros((len(CENTRES), nmax), int)
    w = np.zeros((len(CENTRES), nmax))
    ws = np.zeros((len(SUB), len(CENTRES), nmax))
    for j, m in enumerate(members):
        idx[j, : len(m)] = m
        w[j, : len(m)] = wsample[m]
        for s, off in enumerate(SUB):
            b = CENTRES[j] + off
            ws[s, j, : len(m)] = (wl[m] >= b - 0.5) & (wl[m] < b + 0.5)
    ws /= np.maximum(ws.sum(axis=2, keepdims=True), 1e-300)
    return idx, w / np.maximum(w.sum(axis=1, keepdims=True), 1e-300), ws


IDX, W, WS = window_samples(60)
nmax = IDX.shape[1]

# 6S cell means: the 0.5-nm samples within (centre - 1.25, centre + 1.25), equal weights (each stands for 0.5 nm)
TW = np.zeros((len(CENTRES), len(wl6)))
for j, c in enumerate(CENTRES):
    TW[j, np.nonzero(np.abs(wl6 - c) < HALF)[0]] = 1.0 / np.count_nonzero(np.abs(wl6 - c) < HALF)
# 6S single samples at the sub-bin centres (6S's value at a wavelength is what a 1-nm output bin is compared to)
TS = np.zeros((len(SUB), len(CENTRES), len(wl6)))
for s, off in enumerate(SUB):
    for j, c in enumerate(CENTRES):
        i = np.nonzero(np.abs(wl6 - (c + off)) < 1e-6)[0]
        TS[s, j, i] = 1.0
SUBOK = TS.sum(axis=2) > 0  # [sub, cell]: 6S has that wavelength (not 399.5 / 2500.5)


def six_prod(gases, d_only=None):
    """[point, 6S wavelength] product of the per-gas 6S transmittances of gases."""
    out = []
    for c in cases:
        for d in DIRS:
            prod = np.ones(len(wl6))
            for g in gases:
                prod *= six[c][:, hs.index(f"t_{g}_{d}") - 4]
            out.append(prod)
    return np.array(out)


POINTS = [(c, d) for c in cases for d in DIRS]
# window cells per path: 6S's transmittance of all gases > 0.9 at every 0.5-nm sample of the cell. Only there do
# the 1-nm sub-bins enter the cost (the monochromatic comparisons are made in windows; inside bands a single
# (B0, c) per cell cannot follow 6S's piecewise-constant bands at 1 nm, and the cell means are what counts)
_all = np.array([[six[c][:, hs.index(f"t_all_{d}") - 4] for d in DIRS] for c in cases]).reshape(len(POINTS), -1)
WINDOW = np.array([[(_all[p][TW[j] > 0] > 0.9).all() for p in range(len(POINTS))] for j in range(len(CENTRES))])
TWO = np.array([d == "total" for _, d in POINTS])
DRY = float(os.environ.get("FIT_DRY", 3.0))
# two-way paths count double; the two dry atmospheres (midlatitude and subarctic winter, 0.4-0.9 g cm-2 H2O; 2 of
# the 14 cases) count DRY times, so that one (B0, c) per cell spreads its curve-of-growth error over the whole
# 0.4-8 g cm-2 range instead of favouring the twelve wetter cases (the error is systematic in saturated H2O
# cells: ours too opaque for dry paths, too transparent for wet ones)
WPT = (1.0 + TWO) * np.array([DRY if c[0] in ("MLW", "SAW") else 1.0 for c, _ in POINTS])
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
    OKa = SUBOK[:, active][:, :, None] * WINDOW[active][None, :, :]  # [sub, cell, point]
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
            cost = cost + ALPHA / len(SUB) * OKa[s, sel] * es * es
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
for g in GASES:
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
    """chimes' GasBins: plain mean of the samples in [l - w/2, l + w/2) (nearest sample if none)."""
    cs = np.concatenate([np.zeros((ts.shape[0], 1)), np.cumsum(ts, axis=1)], axis=1)
    a = np.searchsorted(wl, centres - width / 2, side="left")
    b = np.searchsorted(wl, centres + width / 2, side="left")
    near = np.clip(np.searchsorted(wl, centres), 0, len(wl) - 1)
    a2, b2 = np.where(b > a, a, near), np.where(b > a, b, near + 1)
    return (cs[:, b2] - cs[:, a2]) / (b2 - a2)


T_S = model_samples({g: amounts(g) for g in GASES})
T6 = six_prod(list(GASES))
one_nm = bins(T_S, wl6, 1.0)  # [point, wl6]: 1-nm bins centred on 6S's wavelengths
err_1nm = one_nm - T6
# cell means as fitted (wavelength-uniform mean of the samples of each cell) against 6S's cell means
cs_w = np.concatenate([np.zeros((T_S.shape[0], 1)), np.cumsum(T_S * wsample, axis=1)], axis=1)
cw = np.concatenate([[0.0], np.cumsum(wsample)])
lo = np.searchsorted(wl, CENTRES - HALF - 1e-9, side="left")
hi = np.searchsorted(wl, CENTRES + HALF + 1e-9, side="right")
err_cell = ((cs_w[:, hi] - cs_w[:, lo]) / (cw[hi] - cw[lo]) - (TW @ T6.T).T).T  # [cell, point]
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
with open("luts/gas_malkmus_6s_fit.csv", "w") as f:
    f.write("# Malkmus band-model correction of REPTRAN gas optical thickness per 2.5-nm cell (centres), fitted to 6SV1.1\n")
    f.write("# band-model transmittances along 42 slant and two-way paths (luts/data/gas_transmittance_6sv11_slant.csv: 14 cases x down/up/two-way):\n")
    f.write("# cell means of 0.5-nm samples and 1-nm sub-bins against 6S's value at their centre, with a smoothness penalty on ln B0, ln c\n")
    f.write("# generated by luts/scripts/fit_gas_malkmus.py from luts/data/gas_tau_reptran_fine_hgrs.csv\n")
    f.write("# T = mean_i exp(-sum_g M(c k_i u, B)), M(x,B) = (pi B/2)(sqrt(1+4x/(pi B))-1), B = b0 * p_eff/1013 hPa\n")
    f.write("# fit |T - T_6S| of 2.5-nm cell means over the 42 paths, gases cumulated in fit order (rms / max two-way / max): "
            + "; ".join(f"{g} {a:.4f}/{b:.4f}/{m:.4f}" for g, (a, b, m) in rms.items()) + "\n")
    f.write("# all gases: cell means rms %.4f, max two-way %.4f, max %.4f; 1-nm bins where 6S two-way T > 0.9: max |dT| %.4f, p99 %.4f, p95 %.4f\n"
            % ((np.sqrt((err_cell ** 2).mean()), np.abs(err_cell[:, TWO]).max(), np.abs(err_cell).max()) + WINDOW_STATS))
    f.write(",".join(names) + "\n")
    for j in range(len(CENTRES)):
        f.write(",".join(f"{out[n][j]:.6g}" for n in names) + "\n")
