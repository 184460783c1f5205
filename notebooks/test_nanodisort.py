"""Cross-check of chimes-rt (`chimes rt solve`) against cdisort 2.1.3 (PyPI `nanodisort`, GPL; used
only here, never linked) on random layered problems: fluxes within 1e-4 relative (or 1e-6 of the
incident flux), radiances within 0.5 % (or 1e-4 of incident/pi)."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("nanodisort")
sys.path.insert(0, str(Path(__file__).parent))
import nanodisort_driver as cd  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def chimes_rt(problems: list[dict], tmp_path: Path) -> list[dict]:
    path = tmp_path / "problems.json"
    path.write_text(json.dumps(problems))
    exe = ROOT / "target" / "release" / "chimes"
    cmd = [str(exe)] if exe.exists() else ["cargo", "run", "--release", "-q", "--"]
    out = subprocess.run(cmd + ["rt", "solve", str(path)], cwd=ROOT, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def random_problem(rng: np.random.Generator) -> dict:
    """A random problem whose absorption optical depth stays below 9: beyond 10, cdisort cuts the
    column off ("lyrcut": radiation below assumed zero, and no TMS correction above), an approximation
    chimes-rt does not make."""
    while True:
        p = _random_problem(rng)
        if sum((1 - l["ssa"]) * l["dtau"] for l in p["layers"]) < 9.0:
            return p


def _random_problem(rng: np.random.Generator) -> dict:
    nl = int(rng.integers(1, 6))
    nstr = int(rng.choice([4, 8, 12, 16, 24]))
    layers = []
    for _ in range(nl):
        kind = rng.choice(["isotropic", "rayleigh", "hg", "hg", "moments"])
        dtau = float(10 ** rng.uniform(-3, 1.3))
        ssa = float(rng.choice([1.0, rng.uniform(0.0, 1.0), rng.uniform(0.9, 1.0)]))
        if kind == "hg":
            phase = {"type": "hg", "g": float(rng.uniform(-0.3, 0.9))}
        elif kind == "moments":
            # a two-term HG mixture, expressed as explicit moments
            g1, g2, w = rng.uniform(0.5, 0.9), rng.uniform(-0.4, 0.1), rng.uniform(0.6, 0.95)
            k = np.arange(40)
            phase = {"type": "moments", "moments": (w * g1**k + (1 - w) * g2**k).tolist()}
        else:
            phase = {"type": str(kind)}
        layers.append({"dtau": dtau, "ssa": ssa, "phase": phase})
    total = sum(l["dtau"] for l in layers)
    bounds = np.cumsum([0.0] + [l["dtau"] for l in layers])
    utau = sorted(set([0.0, total] + [float(b) for b in bounds] + [float(rng.uniform(0, total))]))
    umu0 = float(rng.uniform(0.1, 1.0))
    return {
        "layers": layers,
        "nstr": nstr,
        "nmom": 32,
        "umu0": umu0,
        "phi0": 0.0,
        "fbeam": float(rng.choice([1.0, math.pi])),
        "fisot": float(rng.choice([0.0, 0.0, 0.1])),
        "albedo": float(rng.choice([0.0, 0.02, rng.uniform(0, 1), 1.0])),
        "utau": utau,
        "umu": [-0.93, -0.41, -0.12, 0.17, 0.55, 1.0],
        "phi": [0.0, 70.0, 180.0],
    }


def test_random_layered_problems_match_cdisort(tmp_path: Path) -> None:
    rng = np.random.default_rng(20261213)
    check_against_cdisort([random_problem(rng) for _ in range(40)], tmp_path)


def test_without_intensity_correction_matches_cdisort(tmp_path: Path) -> None:
    """`intensity_correction = false`: the plain delta-M radiances of both codes."""
    rng = np.random.default_rng(20261214)
    problems = [dict(random_problem(rng), intensity_correction=False) for _ in range(15)]
    check_against_cdisort(problems, tmp_path)


def check_against_cdisort(problems: list[dict], tmp_path: Path) -> None:
    ours = chimes_rt(problems, tmp_path)
    worst_flux, worst_rad = 0.0, 0.0
    for i, (p, o) in enumerate(zip(problems, ours)):
        r = cd.solve(p)
        incident = p["umu0"] * p["fbeam"] + math.pi * p["fisot"]
        for key in ("rfldir", "rfldn", "flup"):
            a, b = np.asarray(o[key]), np.asarray(r[key])
            err = np.abs(a - b) / np.maximum(np.abs(b), 1e-2 * incident)
            worst_flux = max(worst_flux, float(err.max()))
            assert np.all(np.abs(a - b) <= np.maximum(1e-4 * np.abs(b), 1e-6 * incident)), (i, key, a, b)
        a, b = np.asarray(o["uu"]), np.asarray(r["uu"])
        assert a.shape == b.shape
        floor = 1e-4 * incident / math.pi
        err = np.abs(a - b) / np.maximum(np.abs(b), floor)
        worst_rad = max(worst_rad, float(err.max()))
        assert err.max() < 5e-3, (i, float(err.max()))
    print(f"worst flux error {worst_flux:.2e}, worst radiance error {worst_rad:.2e}")
