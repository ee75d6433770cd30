"""Resume after kill -9: no finished design is run again, the archive holds each design once."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from calib.analytic import SPACE, pareto5
from calib.archive import design_key, read_archive
from calib.config import parse_config
from calib.workflow import calibrate

REPO = Path(__file__).resolve().parents[2]
CONFIG = {
    "evaluator": "test_calib_resume:logged",
    "phase1": {"population": 10, "generations": 6},
    "phase2": {"population": 20, "generations": 20, "restarts": 0},
    "phase3": {"iterations": 2},
}


def logged(params, *, log, delay_s=0.0):
    """pareto5, appending each finished call's parameters to ``log``."""
    result = pareto5(params, delay_s=delay_s)
    with open(log, "a") as handle:
        handle.write(json.dumps(params) + "\n")
    return result


logged.in_process = True


def _calls(log: Path) -> list[str]:
    return [design_key(np.array([p[n] for n in SPACE.names])) for p in map(json.loads, log.read_text().splitlines())]


@pytest.mark.slow
def test_resume_after_kill_runs_no_finished_design_again(tmp_path):
    reference = calibrate(
        parse_config({**CONFIG, "evaluator_options": {"log": str(tmp_path / "ref.log")}}), tmp_path / "ref"
    )
    expected = read_archive(tmp_path / "ref" / "archive.h5")

    log, out = tmp_path / "calls.log", tmp_path / "out"
    config = tmp_path / "calib.yaml"
    config.write_text(yaml.safe_dump({**CONFIG, "evaluator_options": {"log": str(log), "delay_s": 0.03}}))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(Path(__file__).parent), str(REPO)])}
    command = [sys.executable, "-m", "calib", "run", str(config), "--out", str(out)]
    process = subprocess.Popen(command, cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (
        (out / "archive.h5").exists() and len(read_archive(out / "archive.h5")) >= 25
    ):
        time.sleep(0.02)
    process.send_signal(signal.SIGKILL)
    assert process.wait(timeout=10) == -signal.SIGKILL
    before = read_archive(out / "archive.h5")  # a valid file whatever the moment of the kill
    assert 25 <= len(before) < len(expected)

    resumed = subprocess.run(command + ["--resume"], cwd=REPO, env=env, capture_output=True, text=True, timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    after = read_archive(out / "archive.h5")
    calls = _calls(log)
    assert all(calls.count(key) == 1 for key in before.key)  # finished before the kill: run once only
    assert len(calls) <= len(after) + 1  # at most the evaluation cut by the kill ran twice
    assert len(set(after.key)) == len(after.key)  # each design once
    assert after.key[: len(before)] == before.key
    assert sorted(after.key) == sorted(expected.key)  # the same calibration as without the kill
    order = np.argsort(after.key), np.argsort(expected.key)
    assert np.array_equal(after.F[order[0]], expected.F[order[1]])
    summary = json.loads((out / "summary.json").read_text())
    assert summary["kriging_best"] == reference["kriging_best"]
    assert summary["evaluations"]["from_archive"] == len(before)
