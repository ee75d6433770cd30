"""A run folder damaged between a run and its resume, a folder that cannot be written, a kill -9, and the
scene build's bounded distance query.

A resume checks every file it continues (run.h5's rows and run identity, each ParaView frame's size)
against what the checkpoint recorded before anything in the folder changes; each refusal is one line
naming the file and what to do (exit 2 from the CLI), never a run that goes on without rows or frames.
"""

from __future__ import annotations

import errno
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
import scipy.spatial
import yaml
from helpers import base_tank

import sphwarp.io.hdf5 as hdf5_module
from sphwarp.api import build_scene, derive, load_config
from sphwarp.cli import main
from sphwarp.io.checkpoint import CheckpointError, read_checkpoint
from sphwarp.io.resume_files import check_run_files
from sphwarp.run import run_case

ROOT = Path(__file__).resolve().parents[2]


# --- the scene build's fluid-boundary distance query ---------------------------------------------------------

def test_bounded_distance_query_builds_the_same_scene(monkeypatch):
    """The bounded query keeps exactly the particles of an unbounded one (fluid blocks reaching into the tank's
    walls and a beach, so particles are dropped at and near the 0.75 dp limit)."""
    cfg = load_config(base_tank(
        fluid=[{"min": [-0.03, 0.0], "max": [0.43, 0.21]}],
        boundaries=[{"type": "tank", "min": [0.0, 0.0], "max": [0.4, 0.4], "layers": 3},
                    {"type": "polygon", "points": [[0.2, 0.0], [0.4, 0.15], [0.4, 0.0]], "layers": 2}]))
    bounded = build_scene(cfg, derived=derive(cfg))
    calls = []

    class Unbounded(scipy.spatial.cKDTree):
        def query(self, x, k=1, **kw):  # the fluid-boundary query unbounded (the water column's keeps its own)
            if kw.get("distance_upper_bound") == 0.75 * cfg.dp:
                calls.append(kw.pop("distance_upper_bound"))
            return super().query(x, k=k, **kw)

    monkeypatch.setattr(scipy.spatial, "cKDTree", Unbounded)
    unbounded = build_scene(cfg, derived=derive(cfg))
    assert calls  # the build asks for a bound
    assert bounded.n_fluid == unbounded.n_fluid and bounded.n_fluid < 21 * 23  # some were dropped
    for name in ("positions", "types", "body", "density"):
        np.testing.assert_array_equal(getattr(bounded, name), getattr(unbounded, name), err_msg=name)


# --- a run folder damaged before its resume ------------------------------------------------------------------




OUT = {"frame_interval": 0.01, "plot": False, "progress": False, "checkpoint_interval": 0.02,
       "diagnostics_interval": 0.002}


def _tank(**over):
    return base_tank(**{"tmax": 0.04, "output": dict(OUT), **over})


@pytest.fixture(scope="module")
def stopped(tmp_path_factory):
    """A tank run to 0.04 s with frames and checkpoints, and its config file (the one to resume from)."""
    base = tmp_path_factory.mktemp("stopped")
    cfg_path = base / "tank.yaml"
    cfg_path.write_text(yaml.safe_dump(_tank()))
    s = run_case(_tank(), base / "run", device="cpu")
    assert s["status"] == "completed"
    return base / "run", cfg_path


def _rows(folder: Path) -> int:
    with h5py.File(folder / "run.h5", "r") as f:
        return len(f["diagnostics/time"])


def _resume(folder: Path, cfg_path: Path, capsys, tmax="0.06"):
    rc = main(["run", str(cfg_path), "--out", str(folder), "--resume", "--tmax", tmax, "--quiet", "--device", "cpu"])
    out, err = capsys.readouterr()
    return rc, err.strip().splitlines(), out


def _copy(stopped, tmp_path) -> Path:
    folder = tmp_path / "run"
    shutil.copytree(stopped[0], folder)
    return folder


def _cut_series(folder: Path, rows: int) -> None:
    with h5py.File(folder / "run.h5", "a") as f:
        f.visititems(lambda _, o: o.resize(rows, axis=0)
                     if isinstance(o, h5py.Dataset) and o.maxshape and o.maxshape[0] is None else None)


def _truncate(path: Path, size=None) -> None:
    data = path.read_bytes()
    path.write_bytes(data[:len(data) // 2 if size is None else size])


DAMAGE = {
    "run.h5 empty": ("run.h5", lambda d: _truncate(d / "run.h5", 0), "empty (0 bytes)"),
    "run.h5 truncated": ("run.h5", lambda d: _truncate(d / "run.h5"), "truncated or damaged"),
    "run.h5 older": ("run.h5", lambda d: _cut_series(d, 3), "holds 3 rows of diagnostics, the checkpoint expects"),
    "run.h5 deleted": ("run.h5", lambda d: (d / "run.h5").unlink(), "missing"),
    "frame deleted": ("particles_00002.vtp", lambda d: (d / "particles_00002.vtp").unlink(), "missing"),
    "frame truncated": ("particles_00002.vtp", lambda d: _truncate(d / "particles_00002.vtp"), "truncated"),
}


@pytest.mark.parametrize("case", list(DAMAGE))
def test_a_damaged_file_is_refused_naming_it(stopped, tmp_path, capsys, case):
    name, damage, says = DAMAGE[case]
    folder = _copy(stopped, tmp_path)
    damage(folder)
    before = {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}
    rc, err, _ = _resume(folder, stopped[1], capsys)
    assert rc == 2 and len(err) == 1, err
    assert f"{folder / name}:" in err[0] and says in err[0] and "--overwrite" in err[0], err[0]
    assert {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()} == before  # nothing changed


def test_the_run_h5_of_another_run_is_refused(stopped, tmp_path, capsys):
    other = tmp_path / "other"
    run_case(_tank(name="other_tank", tmax=0.06), other, device="cpu")  # more rows than the checkpoint expects
    folder = _copy(stopped, tmp_path)
    shutil.copy(other / "run.h5", folder / "run.h5")
    rc, err, _ = _resume(folder, stopped[1], capsys)
    assert rc == 2 and len(err) == 1 and f"{folder / 'run.h5'}: the run.h5 of another run" in err[0], err


def test_the_run_h5_of_another_run_is_refused_without_run_id(stopped, tmp_path, capsys):
    """A checkpoint from before run ids: the run.h5's config tells the other run."""
    other = tmp_path / "other"
    run_case(_tank(dp=0.025, tmax=0.06), other, device="cpu")
    folder = _copy(stopped, tmp_path)
    shutil.copy(other / "run.h5", folder / "run.h5")
    ck = {k: v for k, v in read_checkpoint(folder).items() if k not in ("run_id", "frame_sizes")}
    with pytest.raises(CheckpointError, match="another run .*dp"):
        check_run_files(folder, ck)


@pytest.mark.parametrize("name", ["particles.pvd", "summary.json"])
@pytest.mark.parametrize("how", ["deleted", "truncated"])
def test_a_derived_file_is_rewritten_with_a_line(stopped, tmp_path, capsys, name, how):
    """particles.pvd (the checkpoint's frame list) and summary.json (its status and restarts) are rebuilt."""
    folder = _copy(stopped, tmp_path)
    if how == "deleted":
        (folder / name).unlink()
    else:
        _truncate(folder / name)
    rc, err, _ = _resume(folder, stopped[1], capsys)
    if name == "summary.json" and how == "truncated":
        assert rc == 0  # rewritten at the start as always
    else:
        assert rc == 0 and any(line.startswith(f"warning: {folder / name}:") for line in err), err
    assert _rows(folder) == 31
    pvd = (folder / "particles.pvd").read_text()
    assert pvd.count("<DataSet") == 7 and all((folder / f"particles_{i:05d}.vtp").is_file() for i in range(7))


def test_a_read_only_folder_is_refused(stopped, tmp_path, capsys, monkeypatch):
    folder = _copy(stopped, tmp_path)
    access = os.access
    monkeypatch.setattr(os, "access", lambda p, m, *a, **k: False if m & os.W_OK and Path(p) == folder
                        else access(p, m, *a, **k))
    rc, err, _ = _resume(folder, stopped[1], capsys)
    assert rc == 2 and len(err) == 1 and f"--out {folder}: read-only" in err[0], err


# --- a full disk during a run --------------------------------------------------------------------------------

def _full_after(monkeypatch, target: str, allowed: int):
    """`target` (vtp: the frames; h5: run.h5's flushes) raises ENOSPC after `allowed` writes."""
    count = {"n": 0}
    if target == "h5":
        flush = hdf5_module.RunFile._flush

        def full(self, pending):
            count["n"] += 1
            if count["n"] > allowed:
                raise OSError(errno.ENOSPC, "No space left on device")
            return flush(self, pending)

        monkeypatch.setattr(hdf5_module.RunFile, "_flush", full)
    else:
        import sphwarp.io.vtk as vtk_module

        write = vtk_module.write_vtp

        def full_vtp(path, *a, **k):
            count["n"] += 1
            if count["n"] > allowed:
                raise vtk_module.with_filename(OSError(errno.ENOSPC, "No space left on device"), path)
            return write(path, *a, **k)

        monkeypatch.setattr(vtk_module, "write_vtp", full_vtp)


@pytest.mark.parametrize("target, file", [("vtp", "particles_00003.vtp"), ("h5", "run.h5")])
def test_a_full_disk_stops_the_run_where_it_got_to(tmp_path, capsys, monkeypatch, target, file):
    cfg_path = tmp_path / "tank.yaml"
    cfg_path.write_text(yaml.safe_dump(_tank(tmax=0.06)))
    _full_after(monkeypatch, target, 3 if target == "vtp" else 2)
    folder = tmp_path / "run"
    rc = main(["run", str(cfg_path), "--out", str(folder), "--quiet", "--device", "cpu"])
    out, _ = capsys.readouterr()
    assert rc == 2, out
    line = out.splitlines()[0]
    assert line.startswith("failed: ") and "the disk is full" in line and f"writing {file} failed" in line, line
    ck_time = read_checkpoint(folder)["solver"]["time"]
    assert f"the last checkpoint (t = {ck_time:.4g} s) is kept" in line and "--resume" in line
    steps = int(line.split()[1])
    assert steps > 0 and f"(step {steps})" in line
    monkeypatch.undo()
    rc, err, _ = _resume(folder, cfg_path, capsys, tmax="0.06")  # space freed: it goes on from the checkpoint
    assert rc == 0, err
    reference = tmp_path / "reference"
    run_case(_tank(tmax=0.06), reference, device="cpu")
    with h5py.File(folder / "run.h5", "r") as a, h5py.File(reference / "run.h5", "r") as b:
        assert set(a["diagnostics"]) == set(b["diagnostics"])
        for k in b["diagnostics"]:
            np.testing.assert_array_equal(a["diagnostics"][k][()], b["diagnostics"][k][()], err_msg=k)


# --- kill -9 between flushes ---------------------------------------------------------------------------------

def test_kill_9_after_a_checkpoint_resumes_exactly_or_refuses_naming_the_file(tmp_path, capsys):
    """A run killed (SIGKILL) once its first checkpoint exists: run.h5 holds at least the rows that checkpoint
    counts (flushed and fsynced before it), so --resume continues to the uninterrupted run's series and state,
    or, if the kill damaged a file, refuses naming it."""
    cfg_path = tmp_path / "tank.yaml"
    cfg_path.write_text(yaml.safe_dump(_tank(tmax=20.0)))  # far longer than the test waits
    folder = tmp_path / "run"
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.Popen([sys.executable, "-m", "sphwarp", "run", str(cfg_path), "--out", str(folder), "--quiet",
                             "--device", "cpu"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        while not (folder / "checkpoint.npz").exists():  # appears whole (os.replace)
            assert proc.poll() is None, proc.stderr.read().decode()
            time.sleep(0.005)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.kill()
        proc.wait()
    t_ck = read_checkpoint(folder)["solver"]["time"]
    tmax = f"{t_ck + 0.03:.6g}"
    rc, err, _ = _resume(folder, cfg_path, capsys, tmax=tmax)
    if rc == 2:  # the kill hit a write: the file is named
        assert len(err) == 1 and str(folder) in err[0] and ("run.h5" in err[0] or ".vtp" in err[0]), err
        return
    assert rc == 0, err
    reference = tmp_path / "reference"
    run_case(_tank(tmax=float(tmax)), reference, device="cpu")
    a, b = read_checkpoint(folder)["solver"], read_checkpoint(reference)["solver"]
    assert a["steps"] == b["steps"]
    for k in b["arrays"]:
        np.testing.assert_array_equal(a["arrays"][k], b["arrays"][k], err_msg=k)
    with h5py.File(folder / "run.h5", "r") as fa, h5py.File(reference / "run.h5", "r") as fb:
        for k in fb["diagnostics"]:
            np.testing.assert_array_equal(fa["diagnostics"][k][()], fb["diagnostics"][k][()], err_msg=k)
    assert (folder / "particles.pvd").read_text().count("<DataSet") == (
        reference / "particles.pvd").read_text().count("<DataSet")
