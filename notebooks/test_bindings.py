"""The Python bindings are the chimes objects, not a copy: what `import chimes` returns equals what the
`chimes` CLI writes for the same input (fit.json and spectra.csv of `chimes fit`, the CSV of
`chimes atmosphere`), and bad input raises `chimes.ChimesError` with the place of the error."""
from __future__ import annotations

import csv
import json
import subprocess

import numpy as np
import pytest

from conftest import FITS

SCENARIO = "selene/fit_tau.toml"


def test_fit_and_panel_radiance_equal_chimes_fit(scenario, chimes_bin, tmp_path):
    sc = scenario(SCENARIO)
    out = tmp_path / "fit"
    subprocess.run([str(chimes_bin), "fit", str(FITS / SCENARIO), "--out", str(out), "--quiet"],
                   check=True, capture_output=True)
    report = json.loads((out / "fit.json").read_text())
    res = sc.fit()
    x_cli = [report["parameters"][n] for n in sc.names]
    # same deterministic solver on the same LUT: the same point, bit for bit
    assert res["parameters"] == x_cli, (res["parameters"], x_cli)
    assert res["objective"] == report["objective"]
    assert sc.objective(x_cli) == report["objective"]
    assert sc.chi2(x_cli) == pytest.approx(report["chi2"], rel=1e-12)
    assert sc.nrmse(x_cli) == pytest.approx(report["nrmse_fit"], rel=1e-12)
    rows = list(csv.DictReader(line for line in (out / "spectra.csv").read_text().splitlines()
                               if not line.startswith("#")))
    model = sc.panel_radiance(x_cli)
    wl = sc.band_centres_nm
    for panel in sc.panel_names:
        used = np.array([r[f"used_{panel}"] == "1" for r in rows])
        fitted = np.array([float(r[f"fitted_{panel}_w_m2_sr_um"]) for r in rows])
        cli_wl = np.array([float(r["wavelength_nm"]) for r in rows])
        idx = sc.used_bands[panel]
        assert np.array_equal(np.flatnonzero(used), idx)
        np.testing.assert_allclose(cli_wl, wl, rtol=1e-12)
        np.testing.assert_allclose(fitted[idx], model[panel][idx], rtol=1e-12)


def test_atmosphere_columns_equal_chimes_atmosphere(chimes_py, chimes_bin, tmp_path):
    out = tmp_path / "atm.csv"
    subprocess.run([str(chimes_bin), "atmosphere", "selene", "--out", str(out), "--lambertian", "0.02,0.99"],
                   check=True, capture_output=True)
    with out.open() as f:
        rows = list(csv.DictReader(f))
    atm = chimes_py.atmosphere("selene", lambertian=[0.02, 0.99])
    assert list(atm) == list(rows[0]), (list(atm), list(rows[0]))
    for key, values in atm.items():
        assert isinstance(values, np.ndarray) and values.shape == (len(rows),)
        cli = np.array([float(r[key]) for r in rows])
        np.testing.assert_allclose(values, cli, rtol=5e-9, atol=0, err_msg=key)  # CSV prints 10 digits


def test_bad_input_raises_chimes_error(chimes_py, scenario, tmp_path):
    sc = scenario(SCENARIO)
    with pytest.raises(chimes_py.ChimesError, match="2 free parameters"):
        sc.objective([0.5])
    with pytest.raises(chimes_py.ChimesError, match="non-finite"):
        sc.objective([float("nan"), 0.01])
    assert sc.log_posterior([10.0, 0.01]) == -np.inf  # outside the prior support: model not evaluated
    bad = tmp_path / "bad.toml"
    bad.write_text((FITS / SCENARIO).read_text().replace("[objective]", "[objective]\nkindd = 1"))
    with pytest.raises(chimes_py.ChimesError, match="kindd"):
        chimes_py.Scenario.from_toml(str(bad))


def test_fit_settings_override_the_scenario(chimes_py, scenario):
    sc = scenario(SCENARIO)
    assert sc.solver_settings["method"] == "global-local"
    res = sc.fit(method="nelder-mead", max_iters=50)
    assert res["solver"] == "nelder-mead" and res["names"] == sc.names
    assert sc.objective(res["parameters"]) == res["objective"]
    with pytest.raises(chimes_py.ChimesError, match="max_iter"):
        sc.fit(max_iter=5)
    with pytest.raises(chimes_py.ChimesError, match="simplex"):
        sc.fit(method="simplex")
