"""Analytic evaluators that misbehave on chosen designs, for the calib isolation tests.

:func:`faulty` is :func:`calib.analytic.pareto5`, except on designs with ``cfl > cfl_above``, where it
does ``fault``: ``"segfault"`` (SIGSEGV to its own process), ``"hang"`` (sleeps far past any timeout),
``"exit"`` (``sys.exit(3)``), ``"os_exit"`` (``os._exit(3)``) or ``"raise"`` (a ``RuntimeError``). A module of its own, so that a child
process (an isolated evaluation) imports it by name.
"""

import os
import signal
import sys
import time

from calib.analytic import pareto5


def faulty(params, *, fault, cfl_above=0.3, log=None):
    if log is not None:  # one line per call: which design ran, in which process
        with open(log, "a") as handle:
            handle.write(f"{os.getpid()} {params['cfl']!r}\n")
    if params["cfl"] > cfl_above:
        if fault == "segfault":
            os.kill(os.getpid(), signal.SIGSEGV)
        elif fault == "hang":
            time.sleep(3600)
        elif fault == "exit":
            sys.exit(3)
        elif fault == "os_exit":  # no clean-up, no result: the process just ends
            print("giving up", file=sys.stderr, flush=True)
            os._exit(3)
        elif fault == "raise":
            raise RuntimeError(f"diverged at cfl = {params['cfl']:.3f}")
    return pareto5(params)


def kill_worker_once(params, *, marker, log, others):
    """pareto5, logged as :func:`faulty`; the first design with ``cfl > 0.3`` waits until ``others``
    designs have been logged and a moment more (their results are back), then kills its own process
    (SIGKILL), once: a Dask worker lost after it finished other designs."""
    with open(log, "a") as handle:
        handle.write(f"{os.getpid()} {params['cfl']!r}\n")
    if params["cfl"] > 0.3:
        try:
            os.close(os.open(marker, os.O_CREAT | os.O_EXCL))
        except FileExistsError:
            return pareto5(params)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            with open(log) as handle:
                if len(handle.readlines()) > others:
                    break
            time.sleep(0.05)
        time.sleep(1.0)
        os.kill(os.getpid(), signal.SIGKILL)
    return pareto5(params)
