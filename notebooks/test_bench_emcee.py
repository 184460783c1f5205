"""The emcee side of `chimes bench mcmc` runs and samples the target it is given (means within 5 Monte
Carlo standard errors of the exact ones), so the benchmark compares like with like."""
import json
import pathlib
import subprocess
import sys

import numpy as np

HERE = pathlib.Path(__file__).parent


def test_bench_emcee_samples_the_given_gaussian(tmp_path):
    sd = np.array([1.0, 2.0, 0.5])
    cov = np.diag(sd**2)
    spec = {"mean": [0.5, -1.0, 2.0], "cov": cov.tolist(), "walkers": 16, "steps": 3000,
            "seed": 3, "start": [0.0, 0.0, 0.0], "start_sd": 0.1}
    p = tmp_path / "spec.json"
    p.write_text(json.dumps(spec))
    out = subprocess.run([sys.executable, str(HERE / "bench_emcee.py"), str(p)],
                         capture_output=True, text=True, check=True)
    res = json.loads(out.stdout)
    assert res["emcee_version"] == "3.1.6"
    for run in res["runs"]:
        n_eff = 16 * 3000 * 0.8 / max(run["tau"])
        for m, mu, s in zip(run["mean"], spec["mean"], sd):
            assert abs(m - mu) < 5 * s / np.sqrt(n_eff), (run["vectorize"], m, mu)
        assert 0.5 < run["acceptance"] < 0.8


def test_bench_emcee_panel_mode_calls_the_bindings_identically(tmp_path):
    """The panel-posterior mode samples the scenario's log-posterior through the chimes bindings: the
    per-walker (`log_posterior`) and the batched (`log_posterior_batch`) runs share the random state, so
    their chains -- and means -- must be identical if both calls evaluate the same function."""
    from conftest import FITS, import_chimes

    import_chimes()
    spec = {"scenario": str(FITS / "selene" / "fit.toml"), "walkers": 8, "steps": 150, "seed": 2,
            "start_frac": 1e-3}
    p = tmp_path / "spec.json"
    p.write_text(json.dumps(spec))
    out = subprocess.run([sys.executable, str(HERE / "bench_emcee.py"), str(p)],
                         capture_output=True, text=True, check=True)
    plain, batched = json.loads(out.stdout)["runs"]
    assert not plain["vectorize"] and batched["vectorize"]
    np.testing.assert_allclose(plain["mean"], batched["mean"], rtol=1e-12)
    assert plain["acceptance"] == batched["acceptance"]
    assert 0.02 < plain["acceptance"] < 0.95
