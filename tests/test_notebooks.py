"""Every notebook in notebooks/ runs top to bottom in its small setting (FULL = False); a failing cell fails.

Each notebook is executed with nbclient in a fresh python3 kernel started in notebooks/ (as Jupyter
starts it; the notebooks find the repository root themselves), with its run folders under a
temporary directory (SPHWARP_NOTEBOOK_OUT). Together they take about 2.5 minutes on a 2-core CPU
(3 with a cold Warp kernel cache). The executed copies are written next to the run folders, for a
look after a failure.
"""

import os
import time
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
CELL_TIMEOUT_S = 900  # one cell at most [s]; the longest small-setting cell takes about two minutes


def test_notebooks_exist():
    assert {"01_wave_flume.ipynb", "02_calibration.ipynb", "03_stability.ipynb"} <= {p.name for p in NOTEBOOKS}


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_is_committed_small_and_clean(path):
    """The first code cell sets FULL = False, and no cell carries outputs."""
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and "FULL = False" in code[0].source
    assert all(not c.outputs and c.execution_count is None for c in code)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
@pytest.mark.slow
def test_notebook_runs(path, tmp_path, monkeypatch):
    nb = nbformat.read(path, as_version=4)
    monkeypatch.setenv("SPHWARP_NOTEBOOK_OUT", str(tmp_path))
    monkeypatch.delenv("MPLBACKEND", raising=False)  # the notebooks use the inline backend
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    client = nbclient.NotebookClient(
        nb, timeout=CELL_TIMEOUT_S, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    )
    start = time.perf_counter()
    try:
        client.execute()
    finally:
        nbformat.write(nb, tmp_path / path.name)
        print(f"{path.name}: {time.perf_counter() - start:.1f} s; executed copy in {tmp_path / path.name}")
