"""Hard cases (benchmarks/hard_cases.py): a few corners of the paper's Table 1 box on the CPU, and the file checker.

The corners run the short flume of configs/flume/hard_cases.yaml at H/dp = 3.5 (3 170 particles), the
cheap half of the box; the whole sweep (32 corners, 2 s each) is a benchmark, run on the GPU. Every
run here must end `completed` or `unstable` with a diagnosis, and its folder must pass the same
check as the sweep's (strict JSON, no NaN in run.h5).
"""

import json
import math

import h5py
import numpy as np
import pytest

from benchmarks.hard_cases import (
    CONFIG,
    Corner,
    check_run_folder,
    corner_overrides,
    corners,
    run_corner,
    summary_row,
    table,
)

WAVE_H = 0.08  # wave.H of configs/flume/hard_cases.yaml [m]


def _run(corner, tmp_path, tmax, **extra):
    ov = corner_overrides(corner, WAVE_H, tmax=tmax, wall_limit=120.0, extra=extra)
    return run_corner(CONFIG, corner, tmp_path / corner.name, ov, "cpu")


def test_corners_are_the_box():
    """32 distinct corners, every parameter at both bounds of Table 1; --only-hdp picks a half."""
    cs = corners()
    assert len(cs) == 32 and len({c.name for c in cs}) == 32
    for field, bounds in [("h_dp", (3.5, 12.5)), ("coefsound", (10, 30)), ("alpha", (0.001, 0.03)),
                          ("coefh", (0.5, 2.0)), ("cfl", (0.1, 0.5))]:
        assert sorted({getattr(c, field) for c in cs}) == list(bounds)
    assert len(corners(3.5)) == 16 and all(c.h_dp == 3.5 for c in corners(3.5))
    with pytest.raises(ValueError):
        corners(7.0)
    ov = corner_overrides(Corner(12.5, 30, 0.03, 2.0, 0.1), WAVE_H)
    assert ov["dp"] == pytest.approx(0.0064) and ov["physics.cfl"] == 0.1


@pytest.mark.characterisation
@pytest.mark.slow
def test_stable_corner_completes(tmp_path):
    """coefsound 10, alpha 0.03, coefh 2.0, CFL 0.1 (the most dissipative, best-resolved corner at
    the cheaper sound speed) runs 0.3 s to the end with no particle excluded and no dt raised to
    dt_min. F_T needs one wave period (1.23 s) of gauge data in its window, more than this test
    affords: it must be None with the reason. F_S is moved to t_bar = 0.3 s over x in [0.2, 2.2] m:
    there the wave has only started at the piston, so the profile is nearly still water against a
    full Stokes wave and F_S must be finite and close to 1 (still water scores exactly 1); the band
    [0.7, 1.3] fails a gauge that reads nonsense or a surface that blew up.

    Characterisation: that this corner stays stable is an observed outcome of the current solver, not a
    reference; the test pins it so that a change of the stability envelope shows."""
    c = Corner(3.5, 10.0, 0.03, 2.0, 0.1)
    row = _run(c, tmp_path, 0.3, **{"objectives.t_bar": 0.3})
    assert row["status"] == "completed", row["reason"]
    assert row["sim_time"] == pytest.approx(0.3, abs=2e-3)
    assert row["particles_excluded"] == 0 and row["dt_raised_to_min"] == 0
    assert row["F_S"] is not None and math.isfinite(row["F_S"]) and 0.7 < row["F_S"] < 1.3, row
    assert row["F_T"] is None and "less than one period" in row["F_T_reason"]
    assert check_run_folder(row["folder"]) == []


@pytest.mark.characterisation
@pytest.mark.slow
def test_unstable_corner_is_diagnosed(tmp_path):
    """coefsound 30, alpha 0.001, coefh 0.5, CFL 0.5 blows up: with h = 0.71 dp the kernel barely
    reaches the nearest neighbours, the boundary stops repelling and fluid particles leave the
    domain; the run stops once more than 1 % of them are excluded (observed on the CPU: 27 of 2142
    left the domain at t = 0.62 s, step 5293). The test asserts the diagnosis, not the exact step:
    status unstable before tmax = 0.8 s, a reason naming the count and the cause, the causes in
    summary.json adding up to the excluded count, and data so far intact in files that pass the check.

    Characterisation: that this corner blows up, and by particles leaving the domain, is observed behaviour
    pinned so that the diagnosis path has a real unstable run to work on; no reference says it must."""
    c = Corner(3.5, 30.0, 0.001, 0.5, 0.5)
    row = _run(c, tmp_path, 0.8)
    assert row["status"] == "unstable", (row["status"], row["reason"])
    assert row["sim_time"] < 0.8
    n_fluid = row["particles_fluid"]
    assert row["particles_excluded"] > 0.01 * n_fluid
    assert sum(row["exclusion_causes"].values()) == row["particles_excluded"]
    assert "excluded" in row["reason"] and "left domain" in row["reason"], row["reason"]
    assert row["exclusion_causes"]["left_domain"] > 0
    assert check_run_folder(row["folder"]) == []
    with h5py.File(tmp_path / c.name / "run.h5", "r") as f:  # the series up to the stop is there
        t = f["diagnostics/time"][()]
        assert t[-1] == pytest.approx(row["sim_time"]) and len(t) > 10
    assert "unstable" in table([row])


def _good_folder(path):
    path.mkdir()
    (path / "summary.json").write_text(json.dumps({"status": "completed", "reason": "", "metrics": {"F_S": 0.5}}))
    with h5py.File(path / "run.h5", "w") as f:
        f["diagnostics/time"] = np.linspace(0, 1, 5)
        f["diagnostics/steps"] = np.arange(5)
    return path


def test_checker_catches_nan_and_crashes(tmp_path):
    """The checker must fail each kind of bad folder it is there to find (else the sweep proves nothing):
    NaN / Infinity in summary.json, NaN in any float dataset (nested too), status failed or running,
    unstable without a reason, a metric that raised, a missing or unreadable run.h5."""
    good = _good_folder(tmp_path / "good")
    assert check_run_folder(good) == []

    def bad(name, summary=None, h5=None, text=None):
        p = _good_folder(tmp_path / name)
        if summary is not None:
            (p / "summary.json").write_text(json.dumps(summary))
        if text is not None:
            (p / "summary.json").write_text(text)
        if h5 is not None:
            h5(p / "run.h5")
        return check_run_folder(p)

    assert any("strict JSON" in s for s in bad("nan_json", text='{"status": "completed", "F_S": NaN}'))
    assert any("strict JSON" in s for s in bad("inf_json", text='{"status": "completed", "F_S": -Infinity}'))
    assert any("'failed'" in s for s in bad("failed", {"status": "failed", "reason": "RuntimeError: x"}))
    assert any("'running'" in s for s in bad("running", {"status": "running", "reason": ""}))
    assert any("without a reason" in s for s in bad("noreason", {"status": "unstable", "reason": ""}))
    assert any("metric raised" in s for s in bad("metric", {"status": "completed", "metrics": {"error": "E"}}))

    def nan_h5(p):
        with h5py.File(p, "a") as f:
            f["gauges/x_bar/elevation"] = np.array([0.0, np.nan, 0.01])

    assert any("gauges/x_bar/elevation: 1 of 3" in s for s in bad("nan_h5", h5=nan_h5))
    assert any("cannot be read" in s for s in bad("junk_h5", h5=lambda p: p.write_bytes(b"not hdf5")))
    assert any("run.h5: missing" in s for s in bad("no_h5", h5=lambda p: p.unlink()))


def test_table_reports_a_crash_as_failed(tmp_path):
    """A row that crashed (no summary from the run) is shown with its status and fails the check column."""
    from benchmarks.hard_cases import _crash_row, check_rows

    c = Corner(3.5, 10, 0.001, 0.5, 0.5)
    rows = check_rows([_crash_row(c, tmp_path / c.name, "crashed", "the worker process died (exit code -11)")])
    assert rows[0]["problems"] and "crashed" in rows[0]["problems"][0]
    out = table(rows)
    assert "crashed" in out and "FAIL" in out and "exit code -11" in out
    ok = summary_row(c, tmp_path, {"status": "completed", "particles_fluid": 1, "particles_boundary": 2})
    assert ok["particles"] == 3 and ok["F_S"] is None
