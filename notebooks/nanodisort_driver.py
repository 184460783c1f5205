"""Run cdisort (via the GPL `nanodisort` binding) on a problem in the JSON layout of
`chimes rt solve` (the `inputs` object of ../shared/refs/disort records).

Used only by the Python cross-checks and the `chimes bench rt` benchmark; never linked into chimes.
As a script: reads a list of problems as JSON on stdin, prints the outputs (and `--time N [T]` the shortest
solve time in seconds over at least N repeats and T seconds) as JSON on stdout.
"""
from __future__ import annotations

import json
import sys
import time

import numpy as np

try:
    import nanodisort as nd
except ImportError:  # pragma: no cover - reported by the callers
    nd = None


def moments_of(phase: dict, nmom: int) -> np.ndarray:
    """Legendre moments chi_0..chi_nmom of a phase record (same conventions as chimes-rt)."""
    out = np.zeros(nmom + 1)
    t = phase["type"]
    if t == "isotropic":
        out[0] = 1.0
    elif t == "rayleigh":
        out[0] = 1.0
        if nmom >= 2:
            out[2] = 0.1
    elif t == "hg":
        out[:] = phase["g"] ** np.arange(nmom + 1)
    elif t in ("moments", "haze_l", "cloud_c1"):
        m = np.asarray(phase["moments"], dtype=float)[: nmom + 1]
        out[: len(m)] = m
    else:
        raise ValueError(f"unknown phase type {t}")
    return out


def build_state(p: dict):
    """A ready-to-solve DisortState for problem `p`."""
    s = nd.DisortState()
    nl = len(p["layers"])
    nmom = int(p.get("nmom") or p["nstr"])
    umu = list(p.get("umu") or [])
    phi = list(p.get("phi") or [])
    s.nstr = p["nstr"]
    s.nlyr = nl
    s.nmom = nmom
    s.ntau = len(p["utau"])
    s.usrtau = True
    s.usrang = len(umu) > 0
    s.onlyfl = len(umu) == 0
    s.numu = len(umu)
    s.nphi = max(len(phi), 1)
    s.lamber = True
    s.planck = False
    s.quiet = True
    s.intensity_correction = bool(p.get("intensity_correction", True))
    s.old_intensity_correction = bool(p.get("old_intensity_correction", True))
    s.allocate()
    s.dtauc = np.array([l["dtau"] for l in p["layers"]], dtype=float)
    s.ssalb = np.array([l["ssa"] for l in p["layers"]], dtype=float)
    pm = np.stack([moments_of(l["phase"], nmom) for l in p["layers"]], axis=1)
    s.pmom = pm
    s.utau = np.array(p["utau"], dtype=float)
    if umu:
        s.umu = np.array(umu, dtype=float)
    s.phi = np.array(phi if phi else [0.0], dtype=float)
    s.fbeam = float(p["fbeam"])
    s.umu0 = float(p["umu0"])
    s.phi0 = float(p.get("phi0", 0.0))
    s.fisot = float(p.get("fisot", 0.0))
    s.albedo = float(p.get("albedo", 0.0))
    s.accur = 0.0
    return s


def outputs(s) -> dict:
    out = {k: np.asarray(getattr(s, k)).tolist() for k in ("rfldir", "rfldn", "flup", "uavg")}
    if s.usrang:
        uu = np.asarray(s.uu)  # cdisort layout [iu][lu][j] (numu, ntau, nphi)
        out["uu"] = uu.tolist()
    else:
        out["uu"] = []
    return out


def solve(p: dict) -> dict:
    s = build_state(p)
    s.solve()
    return outputs(s)


def time_solve(p: dict, reps: int, min_time_s: float = 0.0) -> float:
    """Shortest time of one solve over at least `reps` repeats and `min_time_s` seconds (the same rule as
    chimes' side of `chimes bench rt`)."""
    s = build_state(p)
    ts = []
    start = time.perf_counter()
    while len(ts) < reps or time.perf_counter() - start < min_time_s:
        t0 = time.perf_counter()
        s.solve()
        ts.append(time.perf_counter() - t0)
    return float(np.min(ts))  # the minimum rejects preempted solves


def main() -> None:
    reps, min_time_s = 0, 0.0
    if len(sys.argv) in (3, 4) and sys.argv[1] == "--time":
        reps = int(sys.argv[2])
        if len(sys.argv) == 4:
            min_time_s = float(sys.argv[3])
    if nd is None:
        print(json.dumps({"error": "nanodisort is not importable"}))
        return
    problems = json.load(sys.stdin)
    res = []
    for p in problems:
        r = solve(p)
        if reps:
            r["time_s"] = time_solve(p, reps, min_time_s)
        res.append(r)
    print(json.dumps(res))


if __name__ == "__main__":
    main()
