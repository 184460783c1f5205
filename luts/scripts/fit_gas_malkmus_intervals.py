#!/usr/bin/env python3
"""Regenerate luts/gas_malkmus_6s_intervals.csv: per-gas Malkmus parameters B0 (at 1013 hPa), weak-line scale c and
band-strength temperature coefficient a per 10 cm-1 interval of 6S's band model, fitted so that the mean of REPTRAN's ten 1-cm-1 samples of that interval
reproduces 6SV1.1's per-gas band value of the same interval along training paths that are NOT the Selene paths
tested by tests/atmosphere_vs_6s.rs.

What a 6S value is (luts/scripts/gas_model.py): a 6S run at l uses the 10 cm-1 interval [k, k + 10) cm-1 holding
1e7 / lg, lg = l snapped to 6S's 2.5-nm grid. Every interval hit by a grid point 400, 402.5, ..., 2500 nm is one
row of the table (all intervals above 1581 nm, where 10 cm-1 > 2.5 nm; one interval per 2.5 nm below). The model
(chimes::atmosphere::gas) gives every REPTRAN sample the parameters of its own interval if it is a row, else those
of the nearest row (in wavenumber); 6S has no value for the intervals between its grid points below 1581 nm.

Model, per gas g and interval j (10 REPTRAN samples i):
    T_gj(path) = mean_i exp(-M(c exp(a (T_eff - 250 K)) k_gi u, B)),
    M(x, B) = (pi B / 2)(sqrt(1 + 4 x / (pi B)) - 1)  (Malkmus 1967),  B = B0 p_eff / 1013 hPa,
u the absorber amount of the path, p_eff and T_eff its absorber-weighted (Curtis-Godson) pressure and
temperature, computed as chimes computes them (AFGL profiles scaled to 6S's H2O and O3 columns). The
temperature term stands for 6S's band-strength scaling phi = exp(a3 (T - 250) + a4 (T - 250)^2): without it
the residuals sort by atmosphere (tropical too transparent, winter too opaque); FIT_TEMPERATURE=0 fits a = 0. Fitted per gas against 6S's per-gas values (6S multiplies its
per-gas band values; chimes multiplies per sample, which differs by < 2 % in 10-nm means where two gases
overlap, 2370 nm). Least squares on T over the training paths, every atmosphere weighted equally, with a
1e-8 (ln c)^2 and a 1e-6 (a / 0.01 K^-1)^2 prior (weak cells determine c k only); grid search B0 1e-5..1e4,
c 0.05..20, a -0.04..0.04 K^-1, then refined.
Gases that REPTRAN has but 6S does not (6S T = 1 on every path) are switched off there (c = 0).

Training paths (fit): 6S's vertical transmittances of six atmospheres (luts/data/gas_transmittance_6sv11_vertical.csv,
sun at zenith, one way) and the cases of luts/data/gas_transmittance_6sv11_slant.csv other than the tested ones:
SZA 60 / VZA 30 with the aircraft at 0.944 km (MLS, SAS, US62 at 1 and 2 g cm-2, tropical; down, up, two-way),
SZA 0 with a satellite sensor (MLS, tropical, subarctic winter), and the Selene geometry for tropical and
midlatitude winter. Held out (printed as the generalisation test): MLS, SAS, US62 1.0 and 2.0 at the Selene
geometry (SZA 37.5, nadir, sensor 0.944 km), the paths of tests/atmosphere_vs_6s.rs.

Usage (repository root; numpy; ~30 s):  python3 luts/scripts/fit_gas_malkmus_intervals.py
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gas_model import (GASES, K, T_REF_K, VERTICAL_NAMES, interval_members, malkmus_tau,  # noqa: E402
                       paths, sixs_interval_cm, slant_table, vertical_table)

OUT = "luts/gas_malkmus_6s_intervals.csv"
GRID = np.arange(400.0, 2500.0 + 1e-9, 2.5)
TESTED = {("MLS", "37.5", "0.0", "0.944"), ("SAS", "37.5", "0.0", "0.944"),
          ("US62_h2o1.0", "37.5", "0.0", "0.944"), ("US62_h2o2.0", "37.5", "0.0", "0.944")}
DIRS = ("down", "up", "total")

# the intervals: every one 6S's 2.5-nm grid hits, in decreasing wavenumber (increasing wavelength)
ROWS = np.array(sorted(set(sixs_interval_cm(GRID)), reverse=True))
MEMBERS = [interval_members(k) for k in ROWS]
assert all(len(m) == 10 for m in MEMBERS), "REPTRAN samples are 1 cm-1 apart: ten per 10 cm-1 interval"
MIDX = np.array(MEMBERS)  # [interval, 10]
ROW_OF = {k: j for j, k in enumerate(ROWS)}

# --- targets: (atmosphere, path label, {gas: (u, pu)}, {gas: 6S T per interval row (nan = no data)}) ---
six, hs = slant_table()
vert, hv = vertical_table()


def per_interval(wl, t):
    """6S values at wavelengths wl -> one value per interval row (mean of duplicates; nan where none)."""
    s = np.zeros(len(ROWS))
    n = np.zeros(len(ROWS))
    for l, v in zip(wl, t):
        j = ROW_OF.get(sixs_interval_cm(l))
        if j is not None:
            s[j] += v
            n[j] += 1
    return np.where(n > 0, s / np.maximum(n, 1), np.nan)


def gather(select_tested):
    out = []
    for c, a in six.items():
        if (c in TESTED) != select_tested:
            continue
        pth = paths(c[0], float(c[1]), float(c[2]), float(c[3]))
        for d in DIRS:
            if d == "up" and float(c[3]) < 0 and float(c[2]) == 0.0 and float(c[1]) == 0.0:
                pass  # satellite, sun at zenith: up = down, kept (same weight as any path)
            t = {g: per_interval(a[:, 0], a[:, hs.index(f"t_{g}_{d}")]) for g in GASES}
            t["all"] = per_interval(a[:, 0], a[:, hs.index(f"t_all_{d}")])
            out.append((c[0], "/".join(c[1:]) + " " + d, {g: pth[g][d] for g in list(GASES) + ["o4"]}, t))
    if not select_tested:
        cols6 = {"h2o": "t_water", "o2": "t_oxygen", "co2": "t_co2", "o3": "t_ozone", "ch4": "t_ch4",
                 "n2o": "t_no2", "co": "t_co"}
        for name, a in vert.items():
            atm = VERTICAL_NAMES[name]
            pth = paths(atm, 0.0, 0.0, -1.0)
            t = {g: per_interval(a[:, 0], a[:, hv.index(cols6[g])]) for g in GASES}
            t["all"] = per_interval(a[:, 0], a[:, hv.index("t_global_gas")])
            out.append((atm, "vertical", {g: pth[g]["down"] for g in list(GASES) + ["o4"]}, t))
    return out


TRAIN = gather(False)
TEST = gather(True)
ATMS = sorted({p[0] for p in TRAIN})
WPT = np.array([1.0 / sum(1 for q in TRAIN if q[0] == p[0]) for p in TRAIN])  # atmospheres weighted equally

LOGB = (np.log(1e-5), np.log(1e4))
LOGC = (np.log(0.05), np.log(20.0))
# band-strength temperature coefficient a (1/K): k_eff = c k exp(a (T_eff - 250 K)), T_eff the absorber-weighted
# temperature of the path (FIT_TEMPERATURE=0: a = 0, the two-parameter model)
TEMPERATURE = os.environ.get("FIT_TEMPERATURE", "1") != "0"
ARANGE = (-0.04, 0.04) if TEMPERATURE else (0.0, 0.0)
LAM_C, LAM_A = 1e-8, 1e-6  # priors on (ln c)^2 and (a / 0.01 K^-1)^2, in units of T^2


def path_terms(g, plist):
    u = np.array([p[2][g][0] for p in plist])
    ok = u > 0
    pe = np.where(ok, np.array([p[2][g][1] for p in plist]) / np.where(ok, u, 1.0) / 1013.0, 1.0)
    te = np.where(ok, np.array([p[2][g][2] for p in plist]) / np.where(ok, u, 1.0) - T_REF_K, 0.0)
    return u, pe, te


def fit_gas(g):
    """(B0, c, a) per interval row for gas g: least squares on the per-gas interval means over TRAIN."""
    k = K[g][MIDX]  # [row, 10]
    amt, pe, te = path_terms(g, TRAIN)
    t6 = np.array([p[3][g] for p in TRAIN]).T  # [row, path]
    ok = np.isfinite(t6)
    t6 = np.where(ok, t6, 1.0)
    w = ok * WPT[None, :]
    has_k = k.max(axis=1) > 0
    absorbs6 = (t6 < 0.99995).any(axis=1)
    active = np.nonzero(has_k & absorbs6)[0]
    B0 = np.full(len(ROWS), 1e4)
    C = np.where(has_k & ~absorbs6, 0.0, 1.0)
    A = np.zeros(len(ROWS))
    if len(active) == 0:
        return B0, C, A
    ka, ta, wa = k[active], t6[active], w[active]

    def cost(lb, lc, va):
        x = np.exp(lc[:, None] + va[:, None] * te[None, :])[:, :, None] * amt[None, :, None] * ka[:, None, :]
        tau = malkmus_tau(x, np.exp(-lb)[:, None, None], pe[None, :, None])
        e = np.exp(-tau).mean(axis=2) - ta
        return ((wa * e * e).sum(axis=1) / np.maximum(wa.sum(axis=1), 1e-300) + LAM_C * lc ** 2
                + LAM_A * (va / 0.01) ** 2)

    n = len(active)
    bb, bc, ba = np.full(n, LOGB[1]), np.zeros(n), np.zeros(n)
    best = cost(bb, bc, ba)
    for vb in np.linspace(*LOGB, 13):
        for vc in np.linspace(*LOGC, 17):
            for va in np.linspace(*ARANGE, 9 if TEMPERATURE else 1):
                e = cost(np.full(n, vb), np.full(n, vc), np.full(n, va))
                m = e < best
                best[m], bb[m], bc[m], ba[m] = e[m], vb, vc, va
    da0 = (ARANGE[1] - ARANGE[0]) / 8
    for db, dc, da in ((0.5, 0.15, da0 / 3), (0.17, 0.05, da0 / 9), (0.06, 0.017, da0 / 27), (0.02, 0.006, da0 / 81)):
        b0, c0, a0 = bb.copy(), bc.copy(), ba.copy()
        for ib in range(-3, 4):
            for ic in range(-3, 4):
                for ia in (range(-3, 4) if TEMPERATURE else [0]):
                    vb = np.clip(b0 + ib * db, *LOGB)
                    vc = np.clip(c0 + ic * dc, *LOGC)
                    va = np.clip(a0 + ia * da, *ARANGE)
                    e = cost(vb, vc, va)
                    m = e < best
                    best[m], bb[m], bc[m], ba[m] = e[m], vb[m], vc[m], va[m]
    B0[active], C[active], A[active] = np.exp(bb), np.exp(bc), ba
    return B0, C, A


PAR = {}
for g in GASES:
    PAR[g] = fit_gas(g)


def gas_tau(pth, g):
    """[row, 10] optical depth of gas g on a path (the chimes model)."""
    u, pu, tu = pth[g]
    if u <= 0:
        return np.zeros(MIDX.shape)
    B0, C, A = PAR[g]
    x = (C * np.exp(A * (tu / u - T_REF_K)))[:, None] * K[g][MIDX] * u
    return malkmus_tau(x, (1.0 / B0)[:, None], pu / u / 1013.0)


def model_all(pth):
    """All-gas transmittance per interval row (mean over its 10 samples of the per-sample product, as chimes)."""
    tau = np.zeros(MIDX.shape)
    for g in GASES:
        tau += gas_tau(pth, g)
    u4 = pth["o4"][0]
    tau += K["o4"][MIDX] * u4
    return np.exp(-tau).mean(axis=1)


def report(name, plist):
    errs = []
    for atm, lab, pth, t in plist:
        e = model_all(pth) - t["all"]
        errs.append(e[np.isfinite(e)])
    e = np.abs(np.concatenate(errs))
    print("%s: %d paths, interval T (all gases) |dT| rms %.4f, p95 %.4f, p99 %.4f, max %.4f"
          % (name, len(plist), np.sqrt((e ** 2).mean()), np.percentile(e, 95), np.percentile(e, 99), e.max()))
    return e


eT = report("training", TRAIN)
eH = report("held out (Selene, tested)", TEST)
for atm, lab, pth, t in TEST:
    if lab.endswith("total"):
        e = model_all(pth) - t["all"]
        j = np.nanargmax(np.abs(e))
        print("  %s %s: max |dT| %.4f at %.2f nm (ours %.4f, 6S %.4f)"
              % (atm, lab, abs(e[j]), 1e7 / (ROWS[j] + 5), model_all(pth)[j], t["all"][j]))

with open(OUT, "w") as f:
    f.write("# Malkmus band-model correction of REPTRAN gas optical thickness per 10 cm-1 interval of 6S's band model, fitted to 6SV1.1\n")
    f.write("# generated by luts/scripts/fit_gas_malkmus_intervals.py from luts/data/gas_tau_reptran_fine_hgrs.csv,\n")
    f.write("# luts/data/gas_transmittance_6sv11_vertical.csv and luts/data/gas_transmittance_6sv11_slant.csv (all but the Selene paths tested by tests/atmosphere_vs_6s.rs)\n")
    f.write("# interval [wavenumber_lo_cm1, wavenumber_lo_cm1 + 10) cm-1 (the rows are the intervals 6S's 2.5-nm grid 400-2500 nm uses); wavelength_nm = 1e7 / (lo + 5)\n")
    f.write("# T = mean_i exp(-M(c exp(a (T_eff - 250 K)) k_i u, B)), M(x,B) = (pi B/2)(sqrt(1+4x/(pi B))-1), B = b0 * p_eff/1013 hPa,\n")
    f.write("# p_eff, T_eff the absorber-weighted pressure and temperature of the path; a in 1/K; c = 0: gas switched off (6S has none)\n")
    f.write("# interval T of all gases vs 6S: training rms %.4f max %.4f; held-out Selene paths rms %.4f p95 %.4f max %.4f\n"
            % (np.sqrt((eT ** 2).mean()), eT.max(), np.sqrt((eH ** 2).mean()), np.percentile(eH, 95), eH.max()))
    names = [f"{p}_{g}" for g in ("h2o", "o3", "ch4", "o2", "co2", "n2o", "co") for p in ("b0", "c", "a")]
    f.write("wavenumber_lo_cm1,wavelength_nm," + ",".join(names) + "\n")
    for j, k in enumerate(ROWS):
        vals = []
        for n in names:
            p, g = n.split("_")
            vals.append(PAR[g][{"b0": 0, "c": 1, "a": 2}[p]][j])
        f.write("%d,%.4f," % (k, 1e7 / (k + 5)) + ",".join(f"{v:.6g}" for v in vals) + "\n")
print("wrote", OUT, len(ROWS), "intervals")
