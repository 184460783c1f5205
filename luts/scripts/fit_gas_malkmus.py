#!/usr/bin/env python3
"""Regenerate luts/gas_malkmus_6s_fit.csv: per-gas Malkmus line-shape parameter B0 (at 1013 hPa) and
weak-line scale c, on 6S's 2.5 nm grid, that make the REPTRAN band-mean optical thickness
(luts/data/gas_tau_reptran_fine_hgrs.csv) reproduce 6SV1.1's vertical gas transmittances
(luts/data/gas_transmittance_6sv11_vertical.csv) for the six 6S atmospheres.

Model evaluated (the same as chimes::atmosphere::gas):
    T(u) = mean_i exp(-M(c k_i u, B)),   M(x, B) = (pi B / 2) (sqrt(1 + 4 x / (pi B)) - 1)   (Malkmus 1967)
with k_i the REPTRAN optical thickness per unit amount at the samples nearest to each 6S wavelength (2.5 nm
cells; the model uses the parameters of the nearest 6S wavelength for each sample), one (B0, c) per 10 nm
group of cells fitted to the group-mean transmittance, u the vertical amount, B = B0 p_eff / 1013 hPa (Curtis-Godson absorber-weighted pressure).
Run from the repository root:  python3 luts/scripts/fit_gas_malkmus.py   (needs numpy)
"""
import numpy as np

D = "luts/data/"


def read(path):
    rows = [l.strip() for l in open(path) if l.strip() and not l.startswith("#")]
    return rows[0].split(","), [r.split(",") for r in rows[1:]]


h, r = read(D + "gas_tau_reptran_fine_hgrs.csv")
rep = np.array(r, float)
wl = rep[:, 0]
col = {n: rep[:, h.index(n)] for n in h[1:]}

h6, r6 = read(D + "gas_transmittance_6sv11_vertical.csv")
atms6 = ["tropical", "midlat_summer", "midlat_winter", "subarctic_summer", "subarctic_winter", "us62"]
afgl = ["tropical", "midlatitude_summer", "midlatitude_winter", "subarctic_summer", "subarctic_winter", "us_standard_1976"]
six = {a: np.array([x[1:] for x in r6 if x[0] == a], float) for a in atms6}
wl6 = six["us62"][:, 0]

# 6S built-in columns (6SV1.1 manual / Py6S): H2O g cm-2, O3 cm-atm
H2O = dict(zip(atms6, [4.117, 2.930, 0.853, 2.100, 0.419, 1.424]))
O3 = dict(zip(atms6, [0.247, 0.319, 0.395, 0.480, 0.480, 0.344]))

ha, ra = read(D + "afgl1986_profiles.csv")
prof = {}
for a in afgl:
    m = np.array([x[1:] for x in ra if x[0] == a], float)
    prof[a] = dict(z=m[:, 0], p=m[:, 1], n=m[:, 3], h2o=m[:, 4], o3=m[:, 5], ch4=m[:, 8])


def integ(z, f):
    return np.trapezoid(f, z * 1e5)


def p_eff(a, vmr):
    P = prof[a]
    dens = P["n"] * (P[vmr] if vmr else 1.0)
    return integ(P["z"], dens * P["p"]) / integ(P["z"], dens)


def p_eff_o4(a):
    P = prof[a]
    return integ(P["z"], P["n"] ** 2 * P["p"]) / integ(P["z"], P["n"] ** 2)


def malkmus(x, B):
    if np.isinf(B):
        return x
    return np.pi * B / 2 * (np.sqrt(1 + 4 * x / (np.pi * B)) - 1)


# gas: (REPTRAN column, 6S column, amounts per atmosphere, effective pressure per atmosphere)
ch4_kg = {a6: integ(prof[a]["z"], prof[a]["n"] * prof[a]["ch4"] * 1e-6) * 1e4 * 16.04 / 6.02214e23 / 1e3 for a6, a in zip(atms6, afgl)}
gases = {
    "h2o": ("tau_h2o", "t_water", {a: 10 * H2O[a] for a in atms6}, {a6: p_eff(a, "h2o") for a6, a in zip(atms6, afgl)}),
    "o3": ("tau_o3", "t_ozone", {a: O3[a] * 0.021415 for a in atms6}, {a6: p_eff(a, "o3") for a6, a in zip(atms6, afgl)}),
    "ch4": ("tau_ch4", "t_ch4", ch4_kg, {a6: p_eff(a, None) for a6, a in zip(atms6, afgl)}),
    "o2": ("tau_o2", "t_oxygen", {a: 1.0 for a in atms6}, {a6: p_eff(a, None) for a6, a in zip(atms6, afgl)}),
    "co2": ("tau_co2", "t_co2", {a: 1.0 for a in atms6}, {a6: p_eff(a, None) for a6, a in zip(atms6, afgl)}),
    "n2o": ("tau_n2o", "t_no2", {a: 1.0 for a in atms6}, {a6: p_eff(a, None) for a6, a in zip(atms6, afgl)}),
    "co": ("tau_co", "t_co", {a: 1.0 for a in atms6}, {a6: p_eff(a, None) for a6, a in zip(atms6, afgl)}),
}

GROUP = 1  # 1 = per 2.5 nm cell (best match to 6S samples); 4 = 10 nm groups (smoother, 6S band means)
Bgrid = np.concatenate([np.logspace(-5, 3, 81), [np.inf]])
cgrid = np.logspace(np.log10(0.25), np.log10(4.0), 41)
out = {"wavelength_nm": wl6}
rms = {}
for g, (tcol, scol, amount, peff) in gases.items():
    k = col[tcol]
    si = h6.index(scol) - 1
    B0 = np.full(len(wl6), np.inf)
    C = np.ones(len(wl6))
    err = []
    # each REPTRAN sample belongs to its nearest 6S grid point (2.5 nm cells, the model's nearest-neighbour rule)
    owner = np.clip(np.searchsorted((wl6[1:] + wl6[:-1]) / 2, wl), 0, len(wl6) - 1)
    owner[np.abs(wl - wl6[owner]) > 1.25] = -1  # outside 6S's range: extrapolated with the end parameters
    amt = np.array([amount[a] for a in atms6])
    pe = np.array([peff[a] for a in atms6]) / 1013.0
    beta = np.where(np.isinf(Bgrid), 0.0, 1.0 / np.where(np.isinf(Bgrid), 1.0, Bgrid))
    # one (B0, c) per group of GROUP consecutive cells (10 nm): fitted to the group-mean transmittance, so the
    # parameters vary smoothly and 6S's sampling noise (single 10 cm-1 bands every 2.5 nm) averages out
    for j0 in range(0, len(wl6), GROUP):
        js = list(range(j0, min(j0 + GROUP, len(wl6))))
        t6 = np.array([np.mean([six[a][j, si] for j in js]) for a in atms6])
        cells = [k[owner == j] for j in js]
        cells = [ki for ki in cells if len(ki)]
        if not cells or max(ki.max() for ki in cells) <= 0 or t6.min() > 0.99999:
            continue
        tm = 0
        for ki in cells:
            x = cgrid[:, None, None] * amt[None, :, None] * ki[None, None, :]
            f = 4.0 / np.pi * beta[None, :, None, None] / pe[None, None, :, None]
            tau = 2 * x[:, None] / (1 + np.sqrt(1 + x[:, None] * f))
            tm = tm + np.exp(-tau).mean(axis=3) / len(cells)  # [c, B, atm]
        e = np.mean((tm - t6[None, None, :]) ** 2, axis=2) + 1e-4 * np.log(cgrid)[:, None] ** 2
        ic, ib = np.unravel_index(np.argmin(e), e.shape)
        for j in js:
            B0[j], C[j] = Bgrid[ib], cgrid[ic]
        err.append(np.sqrt(np.mean((tm[ic, ib] - t6) ** 2)))
    out["b0_" + g] = B0
    out["c_" + g] = C
    rms[g] = (np.mean(err) if err else 0.0, np.max(err) if err else 0.0)

names = list(out)
with open("luts/gas_malkmus_6s_fit.csv", "w") as f:
    f.write("# Malkmus band-model correction of REPTRAN band-mean gas optical thickness, fitted to 6SV1.1 vertical transmittances\n")
    f.write("# generated by luts/scripts/fit_gas_malkmus.py from luts/data/gas_tau_reptran_fine_hgrs.csv and luts/data/gas_transmittance_6sv11_vertical.csv\n")
    f.write("# T = mean_i exp(-M(c k_i u, B)), M(x,B) = (pi B/2)(sqrt(1+4x/(pi B))-1), B = b0 * p_eff/1013 hPa; b0 = inf means linear (no saturation)\n")
    f.write("# fit rms of the 10-nm mean T over the 6 atmospheres (mean / max over 10-nm groups): " + "; ".join(f"{g} {a:.4f}/{m:.4f}" for g, (a, m) in rms.items()) + "\n")
    f.write(",".join(names) + "\n")
    for j in range(len(wl6)):
        f.write(",".join(("inf" if np.isinf(out[n][j]) else f"{out[n][j]:.6g}") for n in names) + "\n")
print(rms)
