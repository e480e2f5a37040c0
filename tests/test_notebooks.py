"""The notebooks under ``notebooks/`` run top to bottom in quick mode and are committed clean.

Quick mode: the notebooks read ``DRRAC_GYM_QUICK=1`` and shorten their runs. Every
``notebooks/*.ipynb`` is picked up, so a new notebook is tested without touching this file.
"""

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))


def execute_notebook(path: Path, cwd: Path, timeout: int = 600) -> nbformat.NotebookNode:
    """Execute the notebook at ``path`` in a fresh ``python3`` kernel with working directory
    ``cwd``; return it with its outputs. Raises ``nbclient.exceptions.CellExecutionError`` on the
    first failing cell."""
    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=timeout, kernel_name="python3",
                   resources={"metadata": {"path": str(cwd)}}).execute()
    return nb


def test_there_are_notebooks():
    assert {"01_two_link_singularity.ipynb", "02_puma560.ipynb"} <= {p.name for p in NOTEBOOKS}


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_runs_in_quick_mode(path, tmp_path, monkeypatch):
    monkeypatch.setenv("DRRAC_GYM_QUICK", "1")
    nb = execute_notebook(path, tmp_path)
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs
              if o.output_type == "error"]
    assert not errors


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_committed_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None, cell.source[:60]
