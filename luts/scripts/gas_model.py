"""Shared pieces of the gas band-model scripts: the chimes gas model (chimes::atmosphere::gas) evaluated on
numpy arrays, the absorber amounts of a path as chimes computes them (src/atmosphere/profiles.rs,
GasColumns::segment), the 6S tables, and 6S's band support.

6S's band support (6SV1.1, ABSTRA): a monochromatic 6S run at wavelength l first snaps l to its 2.5-nm grid
(lg = 2.5 * round(l / 2.5): every value of luts/data/gas_transmittance_6sv11_slant.csv is the same for all
0.5-nm samples that snap to one grid point), then takes the 10 cm-1 interval [10 k, 10 k + 10) cm-1 that holds
v = 1e7 / lg (iv = int(v / 5) * 5, inu = (iv - ivli) / 10 + 1 with ivli multiples of 10). So a 6S gas value at l
is the band value of that interval: 1709.40-1712.33 nm for l = 1710 nm, 2427.18-2433.09 nm for 2430 nm. REPTRAN
fine samples are 1 cm-1 apart at half-integer wavenumbers, so every such interval holds exactly ten of them.
"""
import numpy as np

D = "luts/data/"
AVOGADRO = 6.02214076e23
GASES = {"h2o": "tau_h2o", "co2": "tau_co2", "o2": "tau_o2", "ch4": "tau_ch4", "o3": "tau_o3",
         "n2o": "tau_n2o", "co": "tau_co"}


def read(path):
    rows = [l.strip() for l in open(path) if l.strip() and not l.startswith("#")]
    return rows[0].split(","), [r.split(",") for r in rows[1:]]


def sixs_grid_nm(l_nm):
    """6S's 2.5-nm grid point a monochromatic run at l_nm uses."""
    return 2.5 * np.floor(np.asarray(l_nm, float) / 2.5 + 0.5)


def sixs_interval_cm(l_nm):
    """Lower wavenumber (cm-1) of the 10 cm-1 interval 6S evaluates at l_nm: [k, k + 10)."""
    v = 1e7 / sixs_grid_nm(l_nm)
    return 10.0 * np.floor(v / 10.0 + 1e-9)


def sixs_interval_nm(l_nm):
    """(lo, hi) in nm of the 10 cm-1 interval 6S evaluates at l_nm."""
    k = sixs_interval_cm(l_nm)
    return 1e7 / (k + 10.0), 1e7 / k


# --- REPTRAN ---
_h, _r = read(D + "gas_tau_reptran_fine_hgrs.csv")
_rep = np.array(_r, float)
WL = _rep[:, 0]
NU = 1e7 / WL
K = {g: np.maximum(_rep[:, _h.index(c)], 0.0) for g, c in GASES.items()}
K["o4"] = np.maximum(_rep[:, _h.index("tau_o4")], 0.0)
# the 10 cm-1 interval each REPTRAN sample lies in (lower wavenumber)
SAMPLE_INTERVAL = 10.0 * np.floor(NU / 10.0)


def interval_members(k_cm):
    """Indices of the REPTRAN samples in the interval [k_cm, k_cm + 10) cm-1."""
    return np.nonzero(SAMPLE_INTERVAL == k_cm)[0]


# --- AFGL profiles and the chimes column integrals (src/atmosphere/profiles.rs) ---
_ha, _ra = read(D + "afgl1986_profiles.csv")
VMR = {"h2o": 4, "o3": 5, "n2o": 6, "co": 7, "ch4": 8, "co2": 9, "o2": 10}  # columns of PROF rows
PROF = {}
for _name in sorted({x[0] for x in _ra}):
    PROF[_name] = np.array([x[1:] for x in _ra if x[0] == _name], float)  # z, p, T, n, vmr...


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
    out = {"p": lg(a[1], b[1]), "n": n, "T": a[2] * (1 - w) + b[2] * w}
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
REF_O4 = integrate(US76, 0.0, TOP, lambda l: l["n"] ** 2)
MOLAR = {"h2o": 18.015, "o3": 47.998, "ch4": 16.043}


def segment(P, z1, z2, h2o_scale, o3_scale):
    """GasColumns::segment: (u, pu, tu) per gas between z1 and z2 (CO2 at the profile's 330 ppm): the amount and
    its integrals weighted by pressure (hPa) and by temperature (K), for the Curtis-Godson p_eff and T_eff."""
    out = {}
    for g in ("h2o", "o3", "ch4", "o2", "co2", "n2o", "co"):
        u = column(P, g, z1, z2)
        pu = integrate(P, z1, z2, lambda l: l["p"] * l["n"] * l[g] * 1e-6)
        tu = integrate(P, z1, z2, lambda l: l["T"] * l["n"] * l[g] * 1e-6)
        if g in MOLAR:
            f = 1e4 * MOLAR[g] * 1e-3 / AVOGADRO * {"h2o": h2o_scale, "o3": o3_scale}.get(g, 1.0)
        else:
            f = 1.0 / REF[g]
        out[g] = (u * f, pu * f, tu * f)
    out["o4"] = (integrate(P, z1, z2, lambda l: l["n"] ** 2) / REF_O4,
                 integrate(P, z1, z2, lambda l: l["p"] * l["n"] ** 2) / REF_O4,
                 integrate(P, z1, z2, lambda l: l["T"] * l["n"] ** 2) / REF_O4)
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
    "US62_h2o1.424": ("us_standard_1976", 1.424, 0.344),  # 6S's US62 defaults (vertical table)
}
VERTICAL_NAMES = {"tropical": "TRO", "midlat_summer": "MLS", "midlat_winter": "MLW",
                  "subarctic_summer": "SAS", "subarctic_winter": "SAW", "us62": "US62_h2o1.424"}


def paths(atm, sza, vza, zs):
    """{gas: {"down", "up", "total": (u, pu, tu)}} for a target at sea level, sensor at zs km (< 0: satellite)."""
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
        d = tuple(ms * x for x in full[g])
        u = tuple(mv * x for x in below[g])
        res[g] = {"down": d, "up": u, "total": tuple(a + b for a, b in zip(d, u))}
    return res


T_REF_K = 250.0  # reference temperature of the band-strength correction exp(a (T_eff - T_REF_K))


def malkmus_tau(x, beta0, pe_rel):
    """Malkmus optical depth 2x / (1 + sqrt(1 + 4 x beta / pi)), beta = beta0 / (p_eff / 1013 hPa)."""
    return 2 * x / (1 + np.sqrt(1 + x * 4.0 / np.pi * beta0 / pe_rel))


# --- 6S tables ---
def slant_table():
    """{(atm, sza, vza, zs): array [wavelength, columns...]} and the column names (from wavelength_nm on)."""
    hs, rs = read(D + "gas_transmittance_6sv11_slant.csv")
    cases = []
    for x in rs:
        if tuple(x[:4]) not in cases:
            cases.append(tuple(x[:4]))
    six = {}
    for c in cases:
        rows = sorted(([float(v) for v in x[4:]] for x in rs if tuple(x[:4]) == c), key=lambda v: v[0])
        six[c] = np.array(rows)
    return six, hs[4:]


def vertical_table():
    """{6S atmosphere name: array [wavelength, columns...]} and the column names (from wavelength_nm on)."""
    hv, rv = read(D + "gas_transmittance_6sv11_vertical.csv")
    out = {}
    for name in VERTICAL_NAMES:
        out[name] = np.array([[float(v) for v in x[1:]] for x in rv if x[0] == name])
    return out, hv[1:]
