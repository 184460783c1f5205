"""The walkthrough notebook (notebooks/walkthrough.ipynb) runs top to bottom with nbclient on the chimes
bindings and renders its figures (an image/png output per plotting cell); the copy in git carries no
outputs."""
from __future__ import annotations

from pathlib import Path

import pytest

from conftest import require

nbformat = require("nbformat")
nbclient = require("nbclient")

NOTEBOOK = Path(__file__).with_name("walkthrough.ipynb")
# Figures: fit + residuals, corner plot, radiance sensitivity, objective maps.
MIN_FIGURES = 4


def test_committed_notebook_has_no_outputs():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    dirty = [i for i, c in enumerate(nb.cells)
             if c.cell_type == "code" and (c.get("outputs") or c.get("execution_count"))]
    assert not dirty, f"cells {dirty} carry outputs: strip them before committing"


def test_walkthrough_runs_and_renders_figures(chimes_py):
    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                     resources={"metadata": {"path": str(NOTEBOOK.parent)}})
    client.execute()
    pngs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
            if "image/png" in o.get("data", {})]
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors, errors
    assert len(pngs) >= MIN_FIGURES, f"{len(pngs)} figures rendered, expected {MIN_FIGURES}"
    for o in pngs:
        import base64
        data = base64.b64decode(o["data"]["image/png"])
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
