"""Dask runners: a 2-process LocalCluster gives the serial results; a worker killed mid-evaluation
costs only a re-run of that design; workers are pinned to GPUs round robin."""

import os
import signal

import dask
import numpy as np
import pytest

from calib.analytic import SPACE, pareto5
from calib.archive import read_archive
from calib.config import parse_config
from calib.evaluate import EvaluatorSpec
from calib.runners import DaskRunner, SerialRunner, make_runner
from calib.workflow import calibrate

pytest.importorskip("distributed")


def kill_worker_once(params, *, marker):
    """pareto5, but the first call anywhere kills its own worker process (SIGKILL, mid-evaluation)."""
    try:
        os.close(os.open(marker, os.O_CREAT | os.O_EXCL))
    except FileExistsError:
        return pareto5(params)
    os.kill(os.getpid(), signal.SIGKILL)


kill_worker_once.in_process = True  # it is meant to kill its Dask worker, not a child process


def kill_worker(params):
    os.kill(os.getpid(), signal.SIGKILL)


@pytest.mark.slow
def test_local_cluster_matches_serial_and_pins_gpus(tmp_path):
    spec = EvaluatorSpec("calib.analytic:pareto5", {"delay_s": 0.05}, ("F_S", "F_T", "particle_steps"))
    tasks = [(spec, SPACE.as_dict(x), str(tmp_path / str(i))) for i, x in enumerate(SPACE.sobol(8, seed=4))]
    serial = dict(SerialRunner().evaluate(tasks))
    runner = DaskRunner.local(2, gpus=["3", "5"])
    try:
        parallel = dict(runner.evaluate(tasks))
        pinned = runner.client.run(lambda: os.environ.get("CUDA_VISIBLE_DEVICES"))
        connected = make_runner(scheduler=runner.cluster.scheduler_address)  # --scheduler ADDRESS
        remote = dict(connected.evaluate(tasks[:3]))
        connected.close()
    finally:
        runner.close()
    assert sorted(parallel) == list(range(8))
    for i in range(8):
        assert np.array_equal(parallel[i].objectives, serial[i].objectives)
    assert all(np.array_equal(remote[i].objectives, serial[i].objectives) for i in range(3))
    assert sorted(pinned.values()) == ["3", "5"]


def test_a_design_that_keeps_killing_its_workers_fails(tmp_path):
    spec = EvaluatorSpec("test_calib_runners:kill_worker", {}, ("F_S",))
    tasks = [(spec, SPACE.as_dict(SPACE.lower), str(tmp_path / "0"))]
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        runner = DaskRunner.local(1, gpus=[])
        try:
            (index, evaluation), *rest = runner.evaluate(tasks)
        finally:
            runner.close()
    assert index == 0 and not rest and not evaluation.ok
    assert evaluation.reason.startswith("killed its Dask workers")


@pytest.mark.slow
def test_worker_killed_mid_evaluation_reruns_only_that_design(tmp_path):
    config = parse_config(
        {
            "evaluator": "test_calib_runners:kill_worker_once",
            "evaluator_options": {"marker": str(tmp_path / "killed")},
            "phase1": {"population": 8, "generations": 2},
            "phase2": {"population": 12, "generations": 5, "restarts": 0},
            "phase3": {"iterations": 1},
        }
    )
    runner = DaskRunner.local(2, gpus=[])
    try:
        summary = calibrate(config, tmp_path / "out", runner)
    finally:
        runner.close()
    assert (tmp_path / "killed").exists()  # a worker did die
    archive = read_archive(tmp_path / "out" / "archive.h5")
    assert set(archive.status) == {"completed"} and len(set(archive.key)) == len(archive) == 17
    assert summary["evaluations"] == {**summary["evaluations"], "failed": 0, "run_now": 17}
