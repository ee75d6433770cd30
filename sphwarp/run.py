"""The run loop: a solver plus observers (diagnostics, frames, stability, progress) at their own intervals.

The host looks at the device clock once per chunk of steps; a chunk is sized to end near the next
observer event and to last a fraction of a second of wall time, so progress, Ctrl-C and the
stability monitor stay responsive without a synchronisation per step.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import signal
import subprocess
import threading
import time
import warnings
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import warp as wp
import yaml

from .cases import make_case
from .config.derived import derive, estimate_cost, physics_warnings
from .config.loader import load_config
from .config.schema import Config
from .core.resources import check_resources
from .geometry.scene import build_scene
from .io.checkpoint import FILENAME as CHECKPOINT_FILE
from .io.checkpoint import CheckpointError, check_resumable, checkpoint_digest, read_checkpoint, write_checkpoint
from .io.run_folder import RunFolder, RunFolderWarning, clear_run_folder  # noqa: F401 (clear_run_folder: API)
from .observers import Checkpoints, Diagnostics, Frames, Observer, View, next_multiple
from .solver import Solver

H5_FLUSH_WALL_S = 10.0  # flush buffered HDF5 rows at least this often [s of wall time]


def resolve_device(device: str | None):
    """A Warp device from a user string: None -> CUDA when available, else CPU; a clear error if unavailable."""
    wp.init()
    if device is None:
        return wp.get_device("cuda:0" if wp.get_cuda_device_count() > 0 else "cpu")
    if device == "cpu":
        return wp.get_device("cpu")
    n = wp.get_cuda_device_count()
    have = ", ".join(["cpu"] + [f"cuda:{i}" for i in range(n)])
    if device == "cuda" or device.startswith("cuda:"):
        idx = "0" if device == "cuda" else device.split(":", 1)[1]
        if idx.isdigit() and int(idx) < n:
            return wp.get_device(f"cuda:{idx}")
        if idx.isdigit() and n == 0:
            raise ValueError(f"device {device}: no such device here: Warp sees no CUDA device (no NVIDIA GPU or "
                             "driver); use --device cpu (device='cpu' in Python), or leave it out to take CUDA "
                             "when present")
        if idx.isdigit():
            raise ValueError(f"device {device}: no such device here (available: {have}); pick one of those with "
                             "--device (device= in Python); `python -m sphwarp info` lists them")
    raise ValueError(f"device {device}: expected cpu, cuda or cuda:N (available here: {have}); "
                     "e.g. --device cpu (device='cpu' in Python)")


def next_step(status: str, reason: str, causes: Mapping[str, int] | None = None) -> str:
    """What to try after a run that did not complete (empty when it did): the keys or options to change."""
    causes = causes or {}
    if status == "completed":
        return ""
    if status == "failed":
        return ("an error inside the run, not in the config: rerun with SPHWARP_DEBUG=1 in the environment for "
                "the traceback, and report it with summary.json")
    if status == "interrupted":
        resume = ("go on from where it stopped with `python -m sphwarp run CONFIG --out RUN_FOLDER --resume` (the "
                  "folder's checkpoint.npz; run_case(..., resume=True) in Python)")
        if reason.startswith("wall-time limit"):
            return (resume + ", raising stability.wall_time_limit (or removing it); or make the run cheaper (a "
                    "coarser dp, a shorter tmax); `python -m sphwarp validate CONFIG` estimates the cost")
        return "the data so far are readable in the run folder; " + resume
    if "time step collapsed" in reason:
        return ("forces too large for the time step: lower physics.cfl, raise physics.alpha, or add density "
                "diffusion (--set physics.density_diffusion=fourtakas2019); stability.max_dt_min_steps sets how "
                "many raises to dt_min are allowed")
    tips = []
    if causes.get("left_domain"):
        tips.append("enlarge `domain` (or raise the walls) if the water leaves it on purpose")
    if causes.get("density_below_min") or causes.get("density_above_max") or causes.get("non_finite"):
        tips.append("add density diffusion (--set physics.density_diffusion=fourtakas2019), raise physics.alpha "
                    "or lower physics.cfl")
    if not tips:
        tips.append("lower physics.cfl or raise physics.alpha")
    return ("; ".join(tips) + "; particles.pvd (point data `excluded`) shows where it went wrong, and "
            "stability.max_excluded_fraction sets the limit")


def git_revision() -> str | None:
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=Path(__file__).parent,
                             capture_output=True, text=True, timeout=5)
        return out.stdout.strip() or None if out.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        return None


def _write_json(path: Path, data: dict) -> None:
    """Atomic write of strict JSON: non-finite floats become null (a result file never holds NaN)."""
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(_finite(data), indent=2, default=_json_default, allow_nan=False))
    os.replace(tmp, path)


def _finite(v):
    if isinstance(v, dict):
        return {k: _finite(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_finite(x) for x in v]
    if isinstance(v, (float, np.floating)) and not math.isfinite(float(v)):
        return None
    return v


def _json_default(v):
    if isinstance(v, (np.generic,)):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    raise TypeError(type(v).__name__)


STOP_SIGNALS = {signal.SIGINT: "stopped by the user (Ctrl-C)",
                signal.SIGTERM: "stopped by SIGTERM (a kill, or the batch system ending the job)"}


class Stopped(KeyboardInterrupt):
    """SIGINT or SIGTERM received during a run (`signum`); a KeyboardInterrupt, as Ctrl-C always was."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


class _StopSignals:
    """SIGINT and SIGTERM during a run, handled alike: between chunks of steps they raise :class:`Stopped`;
    while `deferred` (inside a chunk, so that the run stops at a whole step a checkpoint can hold, and
    while the final checkpoint and summary are written) they are only recorded in `received`. Only in the
    main thread (a signal handler cannot be set elsewhere; there signals keep their default action)."""

    def __init__(self):
        self.deferred, self.received, self._old = False, None, {}

    def _handler(self, signum, frame):
        self.received = self.received or signum
        if not self.deferred:
            raise Stopped(signum)

    def raise_if_received(self) -> None:
        if self.received is not None:
            raise Stopped(self.received)

    def __enter__(self) -> _StopSignals:
        if threading.current_thread() is threading.main_thread():
            self._old = {s: signal.signal(s, self._handler) for s in STOP_SIGNALS}
        return self

    def __exit__(self, *exc_info) -> None:
        for s, old in self._old.items():
            signal.signal(s, old)


class Simulation:
    """One run of a validated config into a run folder.

    With `resume=True` the run goes on from the folder's restart checkpoint (`sphwarp.io.checkpoint`,
    written at `output.checkpoint_interval` and when a run completes or is interrupted): the same
    physics, a later tmax or other output allowed; `run.h5`, the frames and the metrics continue as if the
    run had never stopped. A checkpoint that does not fit the config raises a `CheckpointError`
    before anything in the folder changes.

    The run owns its folder while it runs (`sphwarp.io.run_folder`): a second writer is refused with a
    `FolderLocked` naming the first; a folder that holds files but no run, or that no run should fill,
    raises a `RunFolderError`. A run already in the folder is replaced (only the files its manifest
    lists are deleted) unless `overwrite=False`, which refuses it."""

    def __init__(self, cfg: Config, out_dir: str | Path, device=None, quiet: bool = True, resume: bool = False,
                 overwrite: bool = True):
        self.cfg = cfg
        self.out = Path(out_dir)
        self.folder = RunFolder(self.out, "resume" if resume else "overwrite" if overwrite else "new")
        self.folder.check()  # the refusals that need no work first
        self.checkpoint = None
        if resume:  # before any work: a checkpoint that does not fit is refused with the folder untouched
            self.checkpoint = read_checkpoint(self.out)
            check_resumable(self.checkpoint, cfg.model_dump(), self.out)
        self.device = resolve_device(device) if not isinstance(device, wp.Device) else device
        self.quiet = quiet
        self.derived = derive(cfg)
        check_resources(cfg, self.derived, self.device)  # before the scene is built: refused, not swapped or killed
        self.scene = build_scene(cfg, self.derived.b)
        self.case = make_case(cfg, self.derived, self.scene)
        self.solver: Solver | None = None

    # ------------------------------------------------------------------------------------------
    def run(self) -> dict:
        """Run into the folder, holding its lock throughout; returns the summary (also in summary.json).
        SIGINT (Ctrl-C) and SIGTERM end the run as interrupted at the end of a chunk of whole steps, with
        its checkpoint and summary written (`stopped_by_signal` in the summary)."""
        with _StopSignals() as signals:
            for message in self.folder.open():  # the lock, then the checks again under it
                warnings.warn(message, RunFolderWarning, stacklevel=2)
            try:
                if self.checkpoint is not None and checkpoint_digest(self.out) != self.checkpoint["sha256"]:
                    raise CheckpointError(f"{self.out / CHECKPOINT_FILE}: changed since it was read (another run "
                                          "wrote it meanwhile); start the resume again")
                return self._run(signals)
            finally:
                self.folder.close()

    def _run(self, signals: _StopSignals) -> dict:
        cfg, d, sc, folder = self.cfg, self.derived, self.scene, self.folder
        ck = self.checkpoint
        folder.record("config.resolved.yaml", "summary.json")
        (self.out / "config.resolved.yaml").write_text(yaml.safe_dump(cfg.model_dump(), sort_keys=False))
        summary: dict[str, Any] = {
            "status": "running", "reason": "", "name": cfg.name, "case": cfg.case,
            "particles_fluid": sc.n_fluid, "particles_boundary": sc.n_boundary, "steps": 0, "sim_time": 0.0,
            "tmax": cfg.tmax, "wall_time_s": 0.0, "device": str(self.device), "device_name": self.device.name,
            "warp_version": wp.__version__, "git_revision": git_revision(),
            "throughput_particle_steps_per_s": 0.0, "derived": d.as_dict(),
            "cost_estimate": estimate_cost(cfg, d, len(sc.types)), "metrics": {}, "next_step": "",
        }
        if ck is not None:  # every restart of this run: where it went on from
            summary["resumed_from"] = [*ck["resumed_from"], {"time": ck["solver"]["time"], "steps": ck["solver"]["steps"]}]
        _write_json(self.out / "summary.json", summary)
        h5 = series = None
        if cfg.output.hdf5:
            from .io import RunFile

            folder.record("run.h5")
            h5 = RunFile(self.out / "run.h5", attrs={"name": cfg.name, "config": cfg.model_dump(),
                                                    "warp_version": wp.__version__, "device": str(self.device),
                                                    "git_revision": summary["git_revision"] or ""},
                         resume_rows=ck["h5_rows"] if ck is not None else None)
        if cfg.output.vtk and cfg.output.frame_interval > 0:
            from .io import ParticleSeries

            series = ParticleSeries(self.out, frames=ck["frames"] if ck is not None else (),
                                    on_file=lambda path: folder.record(path.name))
        wall0 = time.perf_counter()
        # where the wall time went: building (scene on the device, kernels compiled), the steps themselves
        # (enqueued and waited for at each chunk's clock read) and the observers (gauges, diagnostics, frames)
        split = {"setup": 0.0, "stepping": 0.0, "observers": 0.0}
        status, reason = "completed", ""
        progress = None
        observers: list[Observer] = []
        diag = Diagnostics(cfg.output.diagnostics_interval, h5, self.case)
        prior_wall = ck["wall_time_s"] if ck is not None else 0.0  # of the segments before this one
        prior_split = dict(ck["wall_time_split_s"]) if ck is not None else {}

        def write_ckpt(t_now: float) -> None:
            """Write the restart checkpoint of the state now (a step end) and of everything observed so far."""
            wall_now = time.perf_counter() - wall0
            folder.record(CHECKPOINT_FILE)
            write_checkpoint(self.out, {
                "config": cfg.model_dump(), "git_revision": summary["git_revision"],
                "resumed_from": summary.get("resumed_from", []),
                "solver": self.solver.state_dict(),
                "observers": [o.state_dict() for o in observers if not isinstance(o, Checkpoints)],
                "case": self.case.state_dict(),
                "h5_rows": h5.row_counts() if h5 is not None else {},  # flushes first
                "frames": [(ft, p.name) for ft, p in series.frames] if series is not None else [],
                "wall_time_s": prior_wall + wall_now,
                "wall_time_split_s": {k: prior_split.get(k, 0.0) + v for k, v in split.items()},
            })
            summary["checkpoint"] = {"file": CHECKPOINT_FILE, "time": t_now}

        try:
            self.solver = solver = Solver(cfg, d, sc, device=self.device)
            summary["features"] = dataclasses.asdict(solver.model.features)  # what the kernels were built with
            summary["warnings"] = physics_warnings(cfg, d)
            observers = [diag]
            if series is not None:
                observers.append(Frames(cfg.output.frame_interval, series, cfg.dim, sc.types, cfg.physics.rho0, d.b,
                                        cfg.physics.gamma))
            observers += self.case.observers(solver, h5)
            if ck is not None:
                self._restore(ck, observers)
            if cfg.output.checkpoint and cfg.output.checkpoint_interval:
                ckpt = Checkpoints(cfg.output.checkpoint_interval, write_ckpt)  # last: sees the others' rows
                t_now = solver.clock()[0]
                ckpt.next_time = next_multiple(t_now, ckpt.interval) if ck is not None else ckpt.interval
                observers.append(ckpt)
            if cfg.output.progress and not self.quiet:
                from tqdm import tqdm

                progress = tqdm(total=cfg.tmax, unit="s", mininterval=1.0, bar_format=
                                "{l_bar}{bar}| {n:.3f}/{total:.3f} s [{elapsed}<{remaining}{postfix}]")
            t, steps, dt = solver.clock()  # 0, 0, CFL h / c0 unless resumed
            chunk = 1
            last_flush = time.perf_counter()
            split["setup"] = last_flush - wall0
            while True:
                due = [o for o in observers if t >= o.next_time - 1e-12]
                if due:
                    obs0 = time.perf_counter()
                    view = View(solver)
                    for o in due:
                        o.fire(t, steps, dt, view)
                    excluded, dt_raised = solver.counters_host()
                    if dt_raised > cfg.stability.max_dt_min_steps:
                        status = "unstable"
                        reason = (f"the time step collapsed: dt had to be raised to dt_min = {cfg.physics.dt_min:g} s "
                                  f"{dt_raised} times by t = {t:.4f} s (step {steps})")
                        break
                    if excluded > cfg.stability.max_excluded_fraction * sc.n_fluid:
                        status = "unstable"
                        causes = ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in solver.exclusion_causes().items() if v)
                        reason = (f"{excluded} of {sc.n_fluid} fluid particles excluded by t = {t:.4f} s (step {steps}), "
                                  f"above the limit of {cfg.stability.max_excluded_fraction:.2%}: {causes} "
                                  f"(valid density [{cfg.stability.rho_min}, {cfg.stability.rho_max}] kg/m^3)")
                        break
                    split["observers"] += time.perf_counter() - obs0
                if t >= cfg.tmax - 1e-12:
                    break
                limit = cfg.stability.wall_time_limit
                if limit is not None and time.perf_counter() - wall0 > limit:
                    status, reason = "interrupted", f"wall-time limit of {limit:g} s reached at t = {t:.4f} s"
                    break
                if not (math.isfinite(t) and math.isfinite(dt)):
                    status, reason = "unstable", f"the time step became non-finite at step {steps}"
                    break
                if h5 is not None and time.perf_counter() - last_flush > H5_FLUSH_WALL_S:
                    h5.flush()  # readers (a notebook, a crash) see the series at most this far behind
                    last_flush = time.perf_counter()
                target = min([o.next_time for o in observers] + [cfg.tmax])
                n = max(1, min(chunk, int(math.ceil((target - t) / max(dt, 1e-12)))))
                wall_last = time.perf_counter()
                signals.deferred = True
                solver.advance(n)
                signals.deferred = False
                signals.raise_if_received()
                t_prev = t
                t, steps, dt = solver.clock()
                split["stepping"] += time.perf_counter() - wall_last
                rate = n / max(time.perf_counter() - wall_last, 1e-6)  # steps per second of wall time
                chunk = int(max(1, min(5000, 0.25 * rate)))              # ~0.25 s of work per chunk
                if progress is not None:
                    progress.update(min(t, cfg.tmax) - min(t_prev, cfg.tmax))
                    progress.set_postfix_str(f"{rate:.0f} steps/s, step {steps}")
        except KeyboardInterrupt as exc:
            signum = exc.signum if isinstance(exc, Stopped) else signal.SIGINT
            status, reason = "interrupted", STOP_SIGNALS[signum]
            summary["stopped_by_signal"] = signal.Signals(signum).name
            signals.received = None  # handled: only a signal from now on cuts the ending short
        except Exception as exc:  # the run folder must still say what happened
            status, reason = "failed", f"{type(exc).__name__}: {exc}"
            if os.environ.get("SPHWARP_DEBUG"):
                raise
        finally:
            signals.deferred = True  # from here on a signal waits: the checkpoint and summary get written
            if progress is not None:
                progress.close()
        wall = time.perf_counter() - wall0
        # Final state: the observers that record it fire once more if their last event was earlier. The
        # checkpoint is written before that, so that it holds what a run that never stopped has at t (the
        # final rows and frame are this segment's ending, cut again on resume).
        if self.solver is not None:
            try:
                t, steps, dt = self.solver.clock()
                if status in ("completed", "interrupted") and cfg.output.checkpoint:
                    try:  # a completed run can be extended (a larger tmax), an interrupted one finished
                        write_ckpt(t)
                    except Exception as exc:  # e.g. no space left: the run's results still count
                        summary["checkpoint_error"] = f"{type(exc).__name__}: {exc}"
                        if os.environ.get("SPHWARP_DEBUG"):
                            raise
                view = View(self.solver)
                for o in observers:
                    if o.fire_at_end and o.last_time < t:
                        o.fire(t, steps, dt, view)
                summary.update(steps=steps, sim_time=t)
                excluded, dt_raised = self.solver.counters_host()
                summary.update(particles_excluded=excluded, dt_raised_to_min=dt_raised,
                               exclusion_causes=self.solver.exclusion_causes())
            except Exception as exc:  # pragma: no cover - device lost
                reason = reason or f"could not read the final state: {exc}"
                if os.environ.get("SPHWARP_DEBUG"):
                    raise
        if h5 is not None:
            h5.close()
        split["other"] = max(wall - sum(split.values()), 0.0)
        if prior_split:  # a resumed run reports the whole run's wall time, every segment included
            split = {k: prior_split.get(k, 0.0) + v for k, v in split.items()}
        wall += prior_wall
        summary.update(status=status, reason=reason, wall_time_s=wall, wall_time_split_s=split,
                       next_step=next_step(status, reason, summary.get("exclusion_causes")))
        summary["throughput_particle_steps_per_s"] = summary["steps"] * len(sc.types) / max(wall, 1e-9)
        try:
            summary["metrics"] = self.case.metrics()
        except Exception as exc:  # a metric failing must not lose the run
            summary["metrics"] = {"error": f"{type(exc).__name__}: {exc}"}
            if os.environ.get("SPHWARP_DEBUG"):
                raise
        _write_json(self.out / "summary.json", summary)
        if cfg.output.plot:
            before = set(os.listdir(self.out))
            signals.deferred = False  # the results are written: a signal now only cuts the plot short
            try:
                signals.raise_if_received()
                rows = {k: np.asarray(v) for k, v in diag.rows.items()}
                p = self.case.plot(self.out, rows, summary["metrics"])
                summary["plot"] = p.name if p else None
            except KeyboardInterrupt as exc:
                signals.deferred = True
                summary["plot_error"] = f"not drawn: {exc} received while plotting"
            except Exception as exc:
                signals.deferred = True
                summary["plot_error"] = f"{type(exc).__name__}: {exc}"
                if os.environ.get("SPHWARP_DEBUG"):
                    raise
            signals.deferred = True
            folder.record_new(before)
            _write_json(self.out / "summary.json", summary)
        return summary

    def _restore(self, ck: dict, observers: list[Observer]) -> None:
        """Put a checkpoint's state into the new solver, observers and case (same order as when written)."""
        states = ck["observers"]
        kinds = [type(o).__name__ for o in observers]
        if len(states) != len(observers):
            raise RuntimeError(f"the checkpoint holds {len(states)} observers, this run builds {len(observers)} "
                               f"({', '.join(kinds)}): it was written by another version of sphwarp")
        self.solver.load_state_dict(ck["solver"])
        t = ck["solver"]["time"]
        for o, st in zip(observers, states):
            o.load_state_dict({**st, "checkpoint_time": t})
        self.case.load_state_dict(ck["case"])


def run_case(config: str | Path | Mapping | Config, out_dir: str | Path, overrides: Mapping[str, Any] | None = None,
             device: str | None = None, quiet: bool = True, resume: bool = False, overwrite: bool = True) -> dict:
    """Run a case (YAML path, dict or Config) into `out_dir`; returns the summary dict (also in summary.json).

    Config errors raise :class:`sphwarp.config.loader.ConfigError` and an unavailable device a
    ``ValueError``, each naming what to change; everything after validation ends in a summary whose
    `status` says how the run ended, `reason` why and `next_step` what to change (empty if completed).
    Unlike ``python -m sphwarp run``, it replaces a run already in the folder without asking (the files
    of that run only; `overwrite=False` refuses it). `resume=True` goes on from the folder's checkpoint
    (see :class:`Simulation`); a checkpoint that does not fit the config raises
    :class:`sphwarp.io.checkpoint.CheckpointError` naming the keys, a folder in use by another run
    :class:`sphwarp.io.lock.FolderLocked`, a folder that cannot hold a run
    :class:`sphwarp.io.run_folder.RunFolderError`."""
    cfg = config if isinstance(config, Config) and not overrides else load_config(
        config.model_dump() if isinstance(config, Config) else config, overrides)
    return Simulation(cfg, out_dir, device=device, quiet=quiet, resume=resume, overwrite=overwrite).run()
