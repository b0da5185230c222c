"""Execute every shipped notebook (issue 7): no error, no warning, no stored outputs.

Each notebook is run with nbclient in a ``python3`` kernel whose working directory is
``notebooks/`` (the notebooks find ``plants/`` and ``designs/`` through a helper cell that
walks up to the repository root), with ``MPLBACKEND=Agg``.  The first code cell of every
notebook turns warnings into errors (``warnings.simplefilter("error")``), and the outputs
are searched for stderr streams that mention a warning, so a warning fails the test like
an exception does.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK_DIR = ROOT / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))
# public API only: a notebook must not define model code (classes, or functions other than
# the path helper of the setup cell)
_DEF = re.compile(r"^\s*(class|def)\s+(\w+)", re.M)
_ALLOWED_DEFS = {"repo_root"}
TIMEOUT_PER_CELL = 300  # s: the slowest cell (a nonlinear run or an LMI map) takes well under 60 s


def _read(path: Path):
    return nbformat.read(path, as_version=4)


def test_the_three_notebooks_are_shipped():
    names = {p.name for p in NOTEBOOKS}
    assert {"01-reproduce-abzug-1996.ipynb", "02-design-a-yaw-damper.ipynb",
            "03-schedule-and-certify.ipynb"} <= names


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_is_stored_clean(path):
    nb = _read(path)
    nbformat.validate(nb)
    assert nb.metadata["kernelspec"]["name"] == "python3"
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, "a notebook without code"
    for c in code:
        assert not c.get("outputs"), f"{path.name}: stored outputs in cell {c.get('id')}"
        assert c.get("execution_count") is None, f"{path.name}: stored execution count"
        for kind, name in _DEF.findall(c.source):
            assert name in _ALLOWED_DEFS, f"{path.name}: notebook defines {kind} {name} (use the library)"
    first = code[0].source
    assert 'warnings.simplefilter("error")' in first, "the first code cell must turn warnings into errors"


def _warning_outputs(nb) -> list[str]:
    found = []
    for c in nb.cells:
        for out in c.get("outputs", []):
            if out.get("output_type") == "stream" and out.get("name") == "stderr" and "Warning" in out.get("text", ""):
                found.append(out["text"])
            if out.get("output_type") == "error":
                found.append(f"{out.get('ename')}: {out.get('evalue')}")
    return found


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes(path, tmp_path, monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    # the kernel inherits the environment; keep its scratch files out of the tree
    monkeypatch.setenv("MPLCONFIGDIR", str(tmp_path / "mpl"))
    nb = _read(path)
    client = nbclient.NotebookClient(nb, timeout=TIMEOUT_PER_CELL, kernel_name="python3",
                                     resources={"metadata": {"path": str(NOTEBOOK_DIR)}},
                                     allow_errors=False)
    client.execute()
    problems = _warning_outputs(nb)
    assert not problems, f"{path.name} wrote warnings or errors:\n" + "\n".join(problems)
    # nothing written into the tree by the notebook (outputs go to a temporary folder)
    assert os.listdir(NOTEBOOK_DIR) and not list(NOTEBOOK_DIR.glob("*-out*"))
