#!/usr/bin/env python3
"""Regenerate luts/gas_malkmus_6s_intervals.csv: per-gas Malkmus parameters B0 (at 1013 hPa) and weak-line scale c
per 10 cm-1 interval of 6S's band model, fitted so that the mean of REPTRAN's ten 1-cm-1 samples of that interval
reproduces 6SV1.1's per-gas band value of the same interval along training paths that are NOT the Selene paths
tested by tests/atmosphere_vs_6s.rs.

What a 6S value is (luts/scripts/gas_model.py): a 6S run at l uses the 10 cm-1 interval [k, k + 10) cm-1 holding
1e7 / lg, lg = l snapped to 6S's 2.5-nm grid. Every interval hit by a grid point 400, 402.5, ..., 2500 nm is one
row of the table (all intervals above 1581 nm, where 10 cm-1 > 2.5 nm; one interval per 2.5 nm below). The model
(chimes::atmosphere::gas) gives every REPTRAN sample the parameters of its own interval if it is a row, else those
of the nearest row (in wavenumber); 6S has no value for the intervals between its grid points below 1581 nm.

Model, per gas g and interval j (10 REPTRAN samples i):
    T_gj(path) = mean_i exp(-M(c k_gi u, B)),  M(x, B) = (pi B / 2)(sqrt(1 + 4 x / (pi B)) - 1)  (Malkmus 1967),
    B = B0 p_eff / 1013 hPa,
u the absorber amount of the path and p_eff its Curtis-Godson pressure, computed as chimes computes them (AFGL
profiles scaled to 6S's H2O and O3 columns). Fitted per gas against 6S's per-gas values (6S multiplies its
per-gas band values; chimes multiplies per sample, which differs by < 2 % in 10-nm means where two gases
overlap, 2370 nm). Least squares on T over the training paths, every atmosphere weighted equally, with a
1e-8 (ln c)^2 prior (weak cells determine c k only); grid search B0 1e-5..1e4, c 0.05..20, then refined.
Gases that REPTRAN has but 6S does not (6S T = 1 on every path) are switched off there (c = 0).

Training paths (fit): 6S's vertical transmittances of six atmospheres (luts/data/gas_transmittance_6sv11_vertical.csv,
sun at zenith, one way) and the cases of luts/data/gas_transmittance_6sv11_slant.csv other than the tested ones:
SZA 60 / VZA 30 with the aircraft at 0.944 km (MLS, SAS, US62 at 1 and 2 g cm-2, tropical; down, up, two-way),
SZA 0 with a satellite sensor (MLS, tropical, subarctic winter), and the Selene geometry for tropical and
midlatitude winter. Held out (printed as the generalisation test): MLS, SAS, US62 1.0 and 2.0 at the Selene
geometry (SZA 37.5, nadir, sensor 0.944 km), the paths of tests/atmosphere_vs_6s.rs.

Usage (repository root; numpy; ~1 min):  python3 luts/scripts/fit_gas_malkmus_intervals.py
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gas_model import (GASES, K, SAMPLE_INTERVAL, interval_members, malkmus_tau, paths,  # noqa: E402
                       sixs_grid_nm, sixs_interval_cm, slant_table, vertical_table, VERTICAL_NAMES)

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
LAM_C = 1e-8


def fit_gas(g):
    """(B0, c) per interval row for gas g: least squares on the per-gas interval means over TRAIN."""
    k = K[g][MIDX]  # [row, 10]
    amt = np.array([p[2][g][0] for p in TRAIN])
    pe = np.array([p[2][g][1] / p[2][g][0] / 1013.0 if p[2][g][0] > 0 else 1.0 for p in TRAIN])
    t6 = np.array([p[3][g] for p in TRAIN]).T  # [row, path]
    ok = np.isfinite(t6)
    t6 = np.where(ok, t6, 1.0)
    w = ok * WPT[None, :]
    has_k = k.max(axis=1) > 0
    absorbs6 = (np.where(ok, t6, 1.0) < 0.99995).any(axis=1)
    active = np.nonzero(has_k & absorbs6)[0]
    B0 = np.full(len(ROWS), 1e4)
    C = np.where(has_k & ~absorbs6, 0.0, 1.0)
    if len(active) == 0:
        return B0, C
    ka, ta, wa = k[active], t6[active], w[active]

    def cost(lb, lc):
        x = np.exp(lc)[:, None, None] * amt[None, :, None] * ka[:, None, :]
        tau = malkmus_tau(x, np.exp(-lb)[:, None, None], pe[None, :, None])
        e = np.exp(-tau).mean(axis=2) - ta
        return (wa * e * e).sum(axis=1) / np.maximum(wa.sum(axis=1), 1e-300) + LAM_C * lc ** 2

    n = len(active)
    bb, bc = np.full(n, LOGB[1]), np.zeros(n)
    best = cost(bb, bc)
    for vb in np.linspace(*LOGB, 15):
        for vc in np.linspace(*LOGC, 21):
            e = cost(np.full(n, vb), np.full(n, vc))
            m = e < best
            best[m], bb[m], bc[m] = e[m], vb, vc
    for db, dc in ((0.5, 0.15), (0.17, 0.05), (0.06, 0.017), (0.02, 0.006)):
        b0, c0 = bb.copy(), bc.copy()
        for ib in range(-3, 4):
            for ic in range(-3, 4):
                vb = np.clip(b0 + ib * db, *LOGB)
                vc = np.clip(c0 + ic * dc, *LOGC)
                e = cost(vb, vc)
                m = e < best
                best[m], bb[m], bc[m] = e[m], vb[m], vc[m]
    B0[active], C[active] = np.exp(bb), np.exp(bc)
    return B0, C


PAR = {}
for g in GASES:
    PAR[g] = fit_gas(g)


def model_all(pth):
    """All-gas transmittance per interval row (mean over its 10 samples of the per-sample product, as chimes)."""
    tau = np.zeros(MIDX.shape)
    for g in GASES:
        u, pu = pth[g]
        if u <= 0:
            continue
        B0, C = PAR[g]
        x = C[:, None] * K[g][MIDX] * u
        tau += malkmus_tau(x, (1.0 / B0)[:, None], pu / u / 1013.0)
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
    f.write("# T = mean_i exp(-M(c k_i u, B)), M(x,B) = (pi B/2)(sqrt(1+4x/(pi B))-1), B = b0 * p_eff/1013 hPa; c = 0: gas switched off (6S has none)\n")
    f.write("# interval T of all gases vs 6S: training rms %.4f max %.4f; held-out Selene paths rms %.4f p95 %.4f max %.4f\n"
            % (np.sqrt((eT ** 2).mean()), eT.max(), np.sqrt((eH ** 2).mean()), np.percentile(eH, 95), eH.max()))
    names = [f"{p}_{g}" for g in ("h2o", "o3", "ch4", "o2", "co2", "n2o", "co") for p in ("b0", "c")]
    f.write("wavenumber_lo_cm1,wavelength_nm," + ",".join(names) + "\n")
    for j, k in enumerate(ROWS):
        vals = []
        for n in names:
            p, g = n.split("_")
            vals.append(PAR[g][0][j] if p == "b0" else PAR[g][1][j])
        f.write("%d,%.4f," % (k, 1e7 / (k + 5)) + ",".join(f"{v:.6g}" for v in vals) + "\n")
print("wrote", OUT, len(ROWS), "intervals")
