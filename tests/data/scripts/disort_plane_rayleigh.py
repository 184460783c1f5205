#!/usr/bin/env python3
"""Independent reference for 6SV1.1's AOT -> 0 jump: aircraft-level Rayleigh path reflectance from cdisort.

The pure-Rayleigh column of the Selene geometry (SZA 37.5 deg, nadir view, sensor at 0.944 km, black ground at
sea level) is solved by cdisort 2.1.3 (PyPI `nanodisort`, GPL, driven through notebooks/nanodisort_driver.py;
never linked into chimes) with 6S's own optical depths: for each atmosphere and wavelength of
tests/data/sixs_plane_aot0_jump.csv the Rayleigh optical depth of the whole column and below the aircraft are
taken from 6S's AOT-0 rows of tests/data/sixs_main_tables.csv (6S "optical depth total / plane"). The column is
two conservative layers (above / below the aircraft; a homogeneous Rayleigh column needs no finer layering)
with the Rayleigh phase function of depolarisation factor 0.0279 (6S's value), chi_2 = (1 - d)/(2 + d)/5.
Output: path reflectance rho = pi I_up(sensor, nadir) / (mu_s F0), no gas absorption (6S "reflectance I").
DISORT is scalar; 6SV1.1 is vector: the difference that makes is part of what the comparison shows.

Usage: python3 tests/data/scripts/disort_plane_rayleigh.py > tests/data/disort_plane_rayleigh_selene.csv (~5 s)
"""
import csv
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "notebooks"))
from nanodisort_driver import solve  # noqa: E402

DEPOL = 0.0279
MU_S = math.cos(math.radians(37.5))
CASE = {"MLS": "MLS_aot0", "SAS": "SAS_aot0", "US62wv1": "US62wv1_aot0", "US62wv2": "US62wv2_aot0"}


def table(path):
    return list(csv.DictReader(line for line in open(path) if not line.startswith("#")))


def rho_path(tau_total, tau_below, nstr=32):
    chi2 = (1 - DEPOL) / (2 + DEPOL) / 5
    phase = {"type": "moments", "moments": [1.0, 0.0, chi2]}
    above = tau_total - tau_below
    p = {
        "layers": [{"dtau": above, "ssa": 1.0, "phase": phase}, {"dtau": tau_below, "ssa": 1.0, "phase": phase}],
        "nstr": nstr, "nmom": nstr, "utau": [above], "umu": [1.0], "phi": [0.0],
        "fbeam": 1.0, "umu0": MU_S, "phi0": 0.0, "albedo": 0.0,
    }
    i_up = solve(p)["uu"][0][0][0]
    return math.pi * i_up / MU_S


def main():
    six = {(r["case_id"], float(r["wavelength_nm"])): r for r in table(ROOT / "tests/data/sixs_main_tables.csv")}
    jump = table(ROOT / "tests/data/sixs_plane_aot0_jump.csv")
    print("# cdisort 2.1.3 (nanodisort 0.3.0) Rayleigh path reflectance at the aircraft (0.944 km), Selene geometry,")
    print("# with 6S's Rayleigh optical depths (see tests/data/scripts/disort_plane_rayleigh.py). nstr 32 and 16.")
    print("atmosphere,wavelength_nm,tau_rayleigh_total,tau_rayleigh_below_sensor,rho_path_disort,rho_path_disort_nstr16")
    for j in jump:
        r = six[(CASE[j["atmosphere"]], float(j["wavelength_nm"]))]
        tt, tb = float(r["tau_rayleigh_total"]), float(r["tau_rayleigh_below_sensor"])
        print(f"{j['atmosphere']},{j['wavelength_nm']},{tt},{tb},{rho_path(tt, tb):.6g},{rho_path(tt, tb, 16):.6g}")


if __name__ == "__main__":
    main()
