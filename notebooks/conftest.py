"""Shared fixtures and helpers of the Python cross-checks that use the chimes bindings (`import chimes`, built from
crates/py with maturin, see the README's Python section).

Without the bindings those tests are skipped, unless CHIMES_REQUIRE_BINDINGS=1 (set by .ci/run), where a
missing module is an error: CI must not pass by skipping them."""
from __future__ import annotations

import importlib
import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
FITS = ROOT / "fits"
BIN = ROOT / "target" / "release" / "chimes"


def require(module: str):
    """Import `module` (the bindings `chimes`, or a pinned package of requirements.txt), or skip the test
    module; under CHIMES_REQUIRE_BINDINGS=1 (CI) a missing module is an error, not a skip."""
    if os.environ.get("CHIMES_REQUIRE_BINDINGS") == "1":
        return importlib.import_module(module)
    hint = "build: see README, section Python" if module == "chimes" else "pip install -r notebooks/requirements.txt"
    return pytest.importorskip(module, reason=f"{module} not installed ({hint})")


def import_chimes():
    """The bindings module, or a skip (an error when CHIMES_REQUIRE_BINDINGS=1)."""
    return require("chimes")


@pytest.fixture(scope="session")
def chimes_py():
    return import_chimes()


@pytest.fixture(scope="session")
def scenario(chimes_py, tmp_path_factory):
    """`scenario("selene/fit_tau.toml")`: the scenario loaded once per session, its LUT (if any) cached in
    a session directory, as `chimes fit --out DIR` caches it in DIR/cache."""
    cache = tmp_path_factory.mktemp("lut-cache")
    loaded = {}

    def load(rel: str):
        if rel not in loaded:
            loaded[rel] = chimes_py.Scenario.from_toml(str(FITS / rel), cache_dir=str(cache))
        return loaded[rel]

    return load


@pytest.fixture(scope="session")
def chimes_bin():
    if not BIN.exists():
        if os.environ.get("CHIMES_REQUIRE_BINDINGS") == "1":
            raise FileNotFoundError(f"{BIN} (cargo build --release)")
        pytest.skip("chimes release binary not built (cargo build --release)")
    return BIN
