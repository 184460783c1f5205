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

# cell membership: nearest centre (ties to the lower one, as the Rust rule); wavelength-uniform weights (the
# sample spacing), as output bins average REPTRAN's 1 cm-1 samples
owner = np.clip(np.searchsorted((CENTRES[1:] + CENTRES[:-1]) / 2, wl, side="left"), 0, len(CENTRES) - 1)
inside = np.abs(wl - CENTRES[owner]) <= HALF + 1e-9
wsample = np.gradient(wl)


def window_samples(max_per_window):
    """[window, slot] sample indices and weights; windows with more samples than max_per_window (REPTRAN is
    1 cm-1 apart, ~600 samples per 10 nm at 400 nm) are thinned to every n-th sample for the search."""
    members = [np.nonzero(inside & (owner == j))[0] for j in range(len(CENTRES))]
    members = [m[:: max(1, -(-len(m) // max_per_window))] for m in members]
    nmax = max(len(m) for m in members)
    idx = np.zeros((len(CENTRES), nmax), int)
    w = np.zeros((len(CENTRES), nmax))
    for j, m in enumerate(members):
        idx[j, : len(m)] = m
        w[j, : len(m)] = wsample[m]
    return idx, w / np.maximum(w.sum(axis=1, keepdims=True), 1e-300)


IDX, W = window_samples(60)  # thinned: the (B0, c) search
IDX_ALL, W_ALL = window_samples(10**6)  # all samples: the reported error
nmax = IDX.shape[1]

# 6S cell means: the 0.5-nm samples within (centre - 1.25, centre + 1.25), equal weights (each stands for 0.5 nm)
TW = np.zeros((len(CENTRES), len(wl6)))
for j, c in enumerate(CENTRES):
    idx = np.nonzero(np.abs(wl6 - c) < HALF)[0]
    TW[j, idx] = 1.0 / len(idx)


def six_mean(gases_so_far):
    """[window, point] 6S window mean of the product of the per-gas transmittances of gases_so_far."""
    out = []
    for c in cases:
        for j, d in enumerate(DIRS):
            prod = np.ones(len(wl6))
            for g in gases_so_far:
                prod *= six[c][:, hs.index(f"t_{g}_{d}") - 4]
            out.append(TW @ prod)
    return np.array(out).T


POINTS = [(c, d) for c in cases for d in DIRS]
tau_prev = np.zeros((len(CENTRES), len(POINTS), nmax))  # optical depth of the gases already fitted


def malkmus_tau(k, logb, logc, amt, pe):
    """k [win, s]; logb, logc [win]; amt, pe [point] -> tau [win, point, s]."""
    c = np.exp(logc)[:, None, None]
    beta = np.where(logb > 20, 0.0, np.exp(-np.minimum(logb, 20)))[:, None, None]
    x = c * amt[None, :, None] * k[:, None, :]
    f = 4.0 / np.pi * beta / pe[None, :, None]
    return 2 * x / (1 + np.sqrt(1 + x * f))


def fit_gas(g, done):
    global tau_prev
    k = np.maximum(col[GASES[g]], 0.0)[IDX] * (W > 0)
    amt = np.array([case_paths[c][g][d][0] for c, d in POINTS])
    pe = np.array([case_paths[c][g][d][1] / case_paths[c][g][d][0] / 1013.0 if case_paths[c][g][d][0] > 0 else 1.0
                   for c, d in POINTS])
    target = six_mean(done + [g])
    solo = six_mean([g])
    active = np.nonzero((k.max(axis=1) > 0) & (solo.min(axis=1) < 0.99995))[0]
    wpt = 1.0 + np.array([d == "total" for _, d in POINTS])  # two-way paths count double
    Ka, Wa, Ta, Pa = k[active], W[active], target[active], tau_prev[active]

    def model(logb, logc):
        tau = malkmus_tau(Ka, logb, logc, amt, pe)
        return (np.exp(-(tau + Pa)) * Wa[:, None, :]).sum(axis=2)

    def cost(logb, logc):
        e = model(logb, logc) - Ta
        return (wpt * e * e).mean(axis=1) + 1e-6 * logc ** 2

    n = len(active)
    best_b, best_c = np.zeros(n), np.zeros(n)
    best = cost(best_b, best_c)
    for lb in list(np.linspace(np.log(1e-5), np.log(1e3), 13)) + [25.0]:
        for lc in np.linspace(np.log(0.1), np.log(10.0), 13):
            e = cost(np.full(n, lb), np.full(n, lc))
            m = e < best
            best[m], best_b[m], best_c[m] = e[m], lb, lc
    for db, dc in ((0.5, 0.13), (0.17, 0.045), (0.06, 0.015)):
        b0, c0 = best_b.copy(), best_c.copy()
        for ib in range(-3, 4):
            for ic in range(-3, 4):
                lb = np.where(b0 > 20, b0, b0 + ib * db)
                lc = c0 + ic * dc
                e = cost(lb, lc)
                m = e < best
                best[m], best_b[m], best_c[m] = e[m], lb[m], lc[m]
    B0 = np.full(len(CENTRES), np.inf)
    C = np.ones(len(CENTRES))
    # cells where REPTRAN has this gas but 6S has none (T = 1 on every path): absorption switched off (c = 0)
    C[(k.max(axis=1) > 0) & (solo.min(axis=1) >= 0.99995)] = 0.0
    B0[active] = np.where(best_b > 20, np.inf, np.exp(best_b))
    C[active] = np.exp(best_c)
    tau_prev[active] += malkmus_tau(Ka, best_b, best_c, amt, pe)
    err = np.abs(model(best_b, best_c) - Ta) if n else np.zeros((1, len(POINTS)))
    two = np.array([d == "total" for _, d in POINTS])
    return B0, C, (float(np.sqrt((err ** 2).mean())), float(err[:, two].max()), float(err.max()))


out = {"wavelength_nm": CENTRES}
rms = {}
done = []
for g in GASES:
    B0, C, st = fit_gas(g, done)
    done.append(g)
    out["b0_" + g], out["c_" + g] = B0, C
    rms[g] = st
    print(g, "rms %.4f, max two-way %.4f, max %.4f (cell-mean T of the gases so far)" % st, flush=True)

# error of the full model (all gases, every REPTRAN sample) per window and path, against 6S's product of all gases
tau_all = np.zeros((len(CENTRES), len(POINTS), IDX_ALL.shape[1]))
for g in GASES:
    k = np.maximum(col[GASES[g]], 0.0)[IDX_ALL] * (W_ALL > 0)
    amt = np.array([case_paths[c][g][d][0] for c, d in POINTS])
    pe = np.array([case_paths[c][g][d][1] / case_paths[c][g][d][0] / 1013.0 if case_paths[c][g][d][0] > 0 else 1.0
                   for c, d in POINTS])
    lb = np.where(np.isinf(out["b0_" + g]), 25.0, np.log(np.where(np.isinf(out["b0_" + g]), 1.0, out["b0_" + g])))
    tau_all += malkmus_tau(k, lb, np.log(np.maximum(out["c_" + g], 1e-300)), amt, pe)
final = (np.exp(-tau_all) * W_ALL[:, None, :]).sum(axis=2)
err_all = final - six_mean(list(GASES))
two = np.array([d == "total" for _, d in POINTS])
print("all gases: cell-mean T rms %.4f, max two-way %.4f, max %.4f" % (np.sqrt((err_all ** 2).mean()),
      np.abs(err_all[:, two]).max(), np.abs(err_all).max()))
for j in np.argsort(-np.abs(err_all[:, two]).max(axis=1))[:8]:
    print("  worst two-way cell %g nm: %+.4f" % (CENTRES[j], err_all[j, two][np.argmax(np.abs(err_all[j, two]))]))

names = ["wavelength_nm"] + [f"{p}_{g}" for g in ("h2o", "o3", "ch4", "o2", "co2", "n2o", "co") for p in ("b0", "c")]
with open("luts/gas_malkmus_6s_fit.csv", "w") as f:
    f.write("# Malkmus band-model correction of REPTRAN gas optical thickness per 2.5-nm cell (centres), fitted to 6SV1.1\n")
    f.write("# band-model cell means (0.5-nm samples) along slant and two-way paths (luts/data/gas_transmittance_6sv11_slant.csv: 14 cases x down/up/two-way)\n")
    f.write("# generated by luts/scripts/fit_gas_malkmus.py from luts/data/gas_tau_reptran_fine_hgrs.csv\n")
    f.write("# T = mean_i exp(-sum_g M(c k_i u, B)), M(x,B) = (pi B/2)(sqrt(1+4x/(pi B))-1), B = b0 * p_eff/1013 hPa; b0 = inf means linear\n")
    f.write("# fit |T - T_6S| of 2.5-nm cell means over the 42 paths, gases cumulated in fit order (rms / max two-way / max): "
            + "; ".join(f"{g} {a:.4f}/{b:.4f}/{m:.4f}" for g, (a, b, m) in rms.items()) + "\n")
    f.write("# all gases: rms %.4f, max two-way %.4f, max %.4f\n" % (np.sqrt((err_all ** 2).mean()),
            np.abs(err_all[:, two]).max(), np.abs(err_all).max()))
    f.write(",".join(names) + "\n")
    for j in range(len(CENTRES)):
        f.write(",".join(("inf" if np.isinf(out[n][j]) else f"{out[n][j]:.6g}") for n in names) + "\n")
