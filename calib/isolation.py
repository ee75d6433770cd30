"""Evaluations in a child process of their own, so that a design cannot take calib down with it.

:func:`run_design` is what the runners call: with ``spec.isolate`` it starts a fresh Python
(``python -c ...`` running :func:`_child`, a subprocess rather than ``multiprocessing``, which Dask's
daemonic worker processes may not use) that imports the evaluator, runs
:func:`calib.evaluate.evaluate_design` and writes the :class:`~calib.evaluate.Evaluation` back. A
child that dies (a segfault in a kernel, ``os._exit``, the out-of-memory killer), exits without a
result (``sys.exit(3)``) or runs past ``spec.timeout`` (config ``runner.eval_timeout``; killed with
its whole process group) is a failed design whose reason says which. The child gets this process's
``sys.path`` and working directory, so it imports exactly what the parent would. Its stderr is
passed on to this process's stderr when it ends (with a Python traceback from ``faulthandler`` when
it crashed). Ctrl-C in the parent stops the child and is raised as usual: an interrupted design is
not finished and runs again on resume; so is a design whose run the evaluator reports interrupted
(a ``KeyboardInterrupt`` in the child).

Without ``spec.isolate`` the evaluation runs in this process (cheap analytic evaluators).
"""

from __future__ import annotations

import os
import pickle
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from calib.evaluate import Evaluation, EvaluatorSpec, evaluate_design


def run_design(spec: EvaluatorSpec, params: dict[str, float], workdir: str) -> Evaluation:
    """Evaluate one design, in a child process when ``spec.isolate`` (module docstring)."""
    if not spec.isolate:
        return evaluate_design(spec, params, workdir)
    return _run_isolated(spec, params, workdir)


def _signal_name(number: int) -> str:
    try:
        name = signal.Signals(number).name
    except ValueError:
        return f"signal {number}"
    meaning = {"SIGSEGV": "segmentation fault", "SIGKILL": "killed, e.g. out of memory", "SIGABRT": "aborted",
               "SIGBUS": "bus error", "SIGFPE": "arithmetic error", "SIGILL": "illegal instruction"}.get(name)
    return f"signal {name}" + (f" ({meaning})" if meaning else "")


def _last_line(text: str) -> str:
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    return lines[-1][:300] if lines else ""


_CHILD = "import sys; from calib.isolation import _child; sys.exit(_child(sys.argv[1], sys.argv[2]))"


def _run_isolated(spec: EvaluatorSpec, params: dict[str, float], workdir: str) -> Evaluation:
    n = len(spec.objectives)
    with tempfile.TemporaryDirectory(prefix="calib-eval-") as tmp:
        task, result, errors = Path(tmp, "task.pkl"), Path(tmp, "result.pkl"), Path(tmp, "stderr.txt")
        task.write_bytes(pickle.dumps((list(sys.path), spec, dict(params), workdir)))
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join([p for p in sys.path if p] + [env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
        with open(errors, "wb") as stderr:
            child = subprocess.Popen(
                [sys.executable, "-c", _CHILD, str(task), str(result)],
                stdin=subprocess.DEVNULL,
                stderr=stderr,
                env=env,
                start_new_session=True,  # its own process group: a timeout ends everything it started
            )
            timed_out, start = False, time.perf_counter()
            try:
                child.wait(timeout=spec.timeout)
            except subprocess.TimeoutExpired:
                timed_out = True
                _kill(child)
            except BaseException:  # Ctrl-C (or anything else) in the parent: stop the child, then go on raising
                _kill(child)
                raise
        elapsed = time.perf_counter() - start
        log = errors.read_text(errors="replace")
        if log:
            sys.stderr.write(log)
        if timed_out:
            return Evaluation.failed(
                n,
                f"timed out: ran past runner.eval_timeout = {spec.timeout:g} s and was stopped; raise "
                "runner.eval_timeout if designs like this one need longer",
                elapsed,
                workdir,
            )
        if child.returncode == 0 and result.is_file():
            outcome, value = pickle.loads(result.read_bytes())
            if outcome == "interrupted":
                raise KeyboardInterrupt(value)
            return value
        if child.returncode < 0:  # its stderr ends in faulthandler's dump (passed on above), not a reason
            how, last = f"was killed by {_signal_name(-child.returncode)}", ""
        else:
            how, last = f"exited with code {child.returncode} before returning a result", _last_line(log)
        return Evaluation.failed(
            n, f"the evaluation process {how}" + (f" (last output: {last})" if last else ""), elapsed, workdir
        )


def _kill(child: subprocess.Popen) -> None:
    """End the child and its process group (it leads its own session), then reap it."""
    try:
        os.killpg(child.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    child.wait()


def _orphaned(parent: int) -> None:
    """End this process once its parent is gone (calib killed with ``kill -9``): no run outlives calib."""
    while os.getppid() == parent:
        time.sleep(1.0)
    os._exit(70)


def _child(task: str, result: str) -> int:
    import faulthandler
    import threading

    faulthandler.enable()
    threading.Thread(target=_orphaned, args=(os.getppid(),), daemon=True).start()
    path, spec, params, workdir = pickle.loads(Path(task).read_bytes())
    sys.path[:] = path
    try:
        outcome = ("done", evaluate_design(spec, params, workdir))
    except KeyboardInterrupt as error:
        outcome = ("interrupted", str(error))
    tmp = Path(result + ".tmp")
    tmp.write_bytes(pickle.dumps(outcome))
    os.replace(tmp, result)
    return 0
