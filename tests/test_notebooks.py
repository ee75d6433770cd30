"""Every notebook in notebooks/ runs top to bottom in its small setting (FULL = False); a failing cell fails.

Each notebook is executed with nbclient in a fresh python3 kernel started in notebooks/ (as Jupyter
starts it; ``sphwarp.notebook.setup`` moves to the checkout of the imported package), with its run folders under a
temporary directory (SPHWARP_NOTEBOOK_OUT). Executed one by one they took 81 s (01), 50 s (02),
103 s (03) and 123-146 s (04) on a 2-core CPU shared with other work (nbclient, warm Warp kernel cache). The
executed copies are written next to the run folders, for a look after a failure.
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
    assert {"01_wave_flume.ipynb", "02_calibration.ipynb", "03_stability.ipynb", "04_waves_3d.ipynb"} <= {
        p.name for p in NOTEBOOKS}


NOTEBOOK_MAX_BYTES = 150_000  # a notebook file with its stored outputs
IMAGE_MAX_BYTES = 40_000  # one stored figure, base64 (sphwarp.notebook.show: low dpi, palette PNG)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_is_committed_small_and_clean(path):
    """The first code cell sets FULL = False; the stored outputs (of that small setting, so that the
    notebook reads on GitHub without running) are small, free of errors and of this machine's paths."""
    assert path.stat().st_size < NOTEBOOK_MAX_BYTES, f"{path.name}: {path.stat().st_size} bytes"
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and "FULL = False" in code[0].source
    for cell in code:
        for out in cell.outputs:
            assert out.output_type != "error", f"{path.name}: a stored error: {out.get('ename')}"
            for mime, data in out.get("data", {}).items():
                if mime.startswith("image/"):
                    assert len(data) < IMAGE_MAX_BYTES, f"{path.name}: a {len(data)}-byte {mime} output"
            text = out.get("text", "") + str(out.get("data", {}).get("text/plain", ""))
            assert str(ROOT) not in text and "/tmp/" not in text, f"{path.name}: a local path in {text[:200]!r}"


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
