"""Command line: `python -m sphwarp run | validate | export | measure | status | info | reference`.

Exit codes: 0 completed; 2 bad input (config, flags, device, run folder, a damaged file to resume or export) or a run
folder that could not be written (full disk, read-only); 3 unstable; 1 failed; 130 interrupted (Ctrl-C), 143
interrupted by SIGTERM.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import warnings
from pathlib import Path

EXIT = {"completed": 0, "failed": 1, "unstable": 3, "interrupted": 130}
EXIT_SIGTERM = 143  # interrupted by SIGTERM (128 + 15, as the shell reports it)


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m sphwarp", description="WCSPH wave-flume solver in NVIDIA Warp.")
    sub = p.add_subparsers(dest="command", required=True, metavar="{run,validate,export,measure,status,info,reference}")

    r = sub.add_parser("run", help="run a case into a run folder",
                       description="Run a case. Writes config.resolved.yaml, summary.json, run.h5, "
                                   "particles.pvd + .vtp frames and a plot into --out.")
    r.add_argument("config", help="case file (YAML)")
    r.add_argument("--out", default=None, help="run folder (default: runs/<config name>)")
    r.add_argument("--overwrite", action="store_true",
                   help="replace the run already in --out (without it, a folder holding a run is refused)")
    r.add_argument("--resume", action="store_true",
                   help="go on from the checkpoint of the run in --out (same physics; a larger --tmax extends a "
                        "completed run)")
    r.add_argument("--device", default=None, help="cpu, cuda or cuda:N (default: CUDA when available, else CPU)")
    _overrides(r)
    r.add_argument("--quiet", action="store_true", help="no progress bar, only the final line")

    v = sub.add_parser("validate", help="check a case file and print derived quantities and the cost estimate",
                       description="Validate a case file; print h, c0, B, particle mass, dt bounds, particle "
                                   "counts and an estimate of the run's cost.")
    v.add_argument("config", help="case file (YAML)")
    _overrides(v)
    v.add_argument("--json", action="store_true", help="print JSON instead of a table")
    v.add_argument("--device", default=None, help="device whose memory the run must fit: cpu, cuda or cuda:N "
                                                  "(default: CUDA when available, else CPU)")
    v.add_argument("--preview", nargs="?", const="", default=None, metavar="DIR",
                   help="also write the initial particles (initial_particles.vtp for ParaView, initial_particles.png) "
                        "into DIR (default: runs/<config name>-preview), without running a step")

    ex = sub.add_parser("export", help="write the time series of a run (run.h5) as CSV files",
                        description="Write every time series of RUN/run.h5 (diagnostics, gauges, probes, forces, "
                                    "wall probes) as CSV, one file per group, with a header row of quantities and "
                                    "units.")
    ex.add_argument("folder", help="run folder (the --out of a run)")
    ex.add_argument("--csv", nargs="?", const="", default=None, metavar="DIR",
                    help="write CSV files into DIR (default: RUN/csv)")
    me = sub.add_parser("measure", help="velocity, pressure and free-surface elevation at points, from a run's frames",
                        description="Sample every ParaView frame of RUN at points with the run's own probe and gauge "
                                    "kernels (as DualSPHysics's MeasureTool): one CSV row per frame and point.")
    me.add_argument("folder", help="run folder (the --out of a run that wrote frames)")
    where = me.add_mutually_exclusive_group(required=True)
    where.add_argument("--points", metavar="FILE", help="text file of points, one per line: x z (2D) or x y z (3D)")
    where.add_argument("--line", nargs=5, type=float, metavar=("X0", "Z0", "X1", "Z1", "N"),
                       help="N points evenly from (X0, Z0) to (X1, Z1) [m] (2D)")
    me.add_argument("--vars", default="velocity,pressure,density,elevation",
                    help="comma-separated, of velocity, pressure, density (from the pressure by the inverse Tait "
                         "equation), elevation (default: all)")
    me.add_argument("--csv", default=None, metavar="FILE", help="the CSV to write (default: RUN/measure.csv)")
    me.add_argument("--device", default=None, help="cpu, cuda or cuda:N (default: cuda:0 when present)")
    st = sub.add_parser("status", help="how the run in a run folder stands: running (by whom), crashed, or how it "
                                       "ended, and what to do next")
    st.add_argument("folder", help="run folder (the --out of a run)")
    sub.add_parser("info", help="versions and the devices Warp sees")
    sub.add_parser("reference", help="print the config reference (every key, type, default, range, meaning)")
    return p


def _overrides(p: argparse.ArgumentParser) -> None:
    p.add_argument("--dp", type=_positive, default=None, help="override dp [m]")
    p.add_argument("--tmax", type=_positive, default=None, help="override the simulated time [s]")
    p.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                   help="override any config key, e.g. --set physics.alpha=0.02 (repeatable)")


def _positive(s: str) -> float:
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {s!r}") from None
    if not v > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {s}")
    return v


def _collect_overrides(args) -> dict:
    out = {}
    for item in args.set:
        if "=" not in item:
            raise _UsageError(f"--set {item}: expected KEY.PATH=VALUE, e.g. --set physics.alpha=0.02")
        k, val = item.split("=", 1)
        if not k.strip():
            raise _UsageError(f"--set {item}: no key before '='; expected KEY.PATH=VALUE, "
                              "e.g. --set physics.alpha=0.02")
        if k.strip() in out and out[k.strip()] != val:  # the last would win silently
            raise _UsageError(f"--set {k.strip()}: given twice ({out[k.strip()]!r}, then {val!r}); give it once")
        out[k.strip()] = val
    for key in ("dp", "tmax"):
        value = getattr(args, key)
        if value is not None:
            if key in out:
                raise _UsageError(f"--{key} {value:g} and --set {key}={out[key]}: the same key given twice; give one")
            out[key] = value
    return out


class _UsageError(Exception):
    pass


def main(argv=None) -> int:
    from .stop_signals import StopSignals

    args = _parser().parse_args(argv)
    with StopSignals():  # SIGTERM as Ctrl-C from the start, not only inside the run loop
        return _main(args)


def _main(args) -> int:
    from .config.loader import ConfigError
    from .stop_signals import Stopped

    try:
        if args.command == "info":
            return _info()
        if args.command == "status":
            return _status(Path(args.folder))
        if args.command == "export":
            return _export(Path(args.folder), args.csv)
        if args.command == "measure":
            return _measure(args)
        if args.command == "reference":
            from .config.reference import reference_markdown

            print(reference_markdown(), end="")
            return 0
        overrides = _collect_overrides(args)
        from .config.loader import load_config

        cfg = load_config(args.config, overrides)
        if args.command == "validate":
            preview = None
            if args.preview is not None:
                preview = Path(args.preview) if args.preview else Path("runs") / f"{Path(args.config).stem}-preview"
            return _validate(cfg, args.json, args.device, preview)
        return _run(cfg, args)
    except (ConfigError, _UsageError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except ValueError as exc:  # scene or device errors
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:  # before the run loop (scene build, kernel compilation): nothing to keep
        term = isinstance(exc, Stopped) and exc.signum == signal.SIGTERM
        print(f"interrupted before the run started ({'SIGTERM' if term else 'Ctrl-C'}); nothing was written; "
              "run the command again to start it", file=sys.stderr)
        return EXIT_SIGTERM if term else EXIT["interrupted"]


def _validate(cfg, as_json: bool, device: str | None = None, preview: Path | None = None) -> int:
    from .core.derived import derive, estimate_cost
    from .core.resources import check_resources, describe
    from .device import resolve_device
    from .geometry.scene import build_scene

    d = derive(cfg)
    dev = resolve_device(device)
    memory = check_resources(cfg, d, dev)  # before the scene is built
    sc = build_scene(cfg, derived=d)
    cost = estimate_cost(cfg, d, len(sc.types))
    info = {"name": cfg.name, "dim": cfg.dim, "particles_fluid": sc.n_fluid, "particles_boundary": sc.n_boundary,
            **d.as_dict(), **cost, "memory": memory.as_dict()}
    rows = [
        ("case", f"{cfg.name} ({cfg.case}, {cfg.dim}D)"),
        ("particles", f"{sc.n_fluid} fluid + {sc.n_boundary} boundary = {len(sc.types)}"),
        ("dp", f"{d.dp:g} m"), ("h", f"{d.h:.6g} m (coefh {cfg.physics.coefh}, support 2h = {d.support:.6g} m)"),
        ("h_swl", f"{d.h_swl:.6g} m"), ("c0", f"{d.c0:.6g} m/s (coefsound {cfg.physics.coefsound})"),
        ("B", f"{d.b:.6g} Pa"), ("particle mass", f"{d.mass_fluid:.6g} kg"),
        ("eta^2", f"{d.eta2:.3g} m^2"),
        ("dt at rest", f"CFL h/c0 = {d.dt_cv0:.3e} s; gravity limit CFL sqrt(h/g) = {d.dt_f_gravity:.3e} s"),
        ("cells", f"{d.cells[0]} x {d.cells[1]} x {d.cells[2]} of {d.cell_size:.4g} m"
                  + (f"; y periodic, period {d.period_y:g} m" if d.period_y is not None else "")),
        ("steps (estimate)", f"{cost['steps_estimate']} for tmax = {cfg.tmax} s"),
        ("particle-steps", f"{cost['particle_steps_estimate']:.3e} (~{cost['neighbours_estimate']:.0f} neighbours a "
                           "particle in the bulk)"),
        ("wall time (estimate)", ", ".join(f"{k} ~{_fmt_s(v)}" for k, v in cost["wall_time_estimate_s"].items())),
        (f"memory on {dev.alias}", describe(memory, dev)),
    ]
    from .core.run_warnings import run_warnings

    rows += [("warning", w) for w in run_warnings(cfg, d, len(sc.types), fluid=sc.n_fluid)]
    if preview is not None:
        rows.append(("preview", _preview(cfg, d, sc, preview, info)))
    if cfg.flume is not None and cfg.wave.theory in ("solitary", "irregular", "focused"):  # their own quantities
        from .cases.flume import FlumeCase

        case = FlumeCase(cfg, d, sc)
        info.update(wave=case.wave_info(), windows=vars(case.windows))
        rows += case.target.validate_rows()
    elif cfg.flume is not None:
        from .cases.flume import FlumeCase
        from .waves import check_validity

        case = FlumeCase(cfg, d, sc)
        wi, win = case.wave_info(), case.windows
        info.update(wave=wi, windows=vars(win))
        rows += [
            ("wave", f"H {wi['H']} m, T {wi['T']:.4g} s, L {wi['L']:.4g} m, d {wi['d']} m, Stokes order {wi['order']}, "
                     f"H/dp {wi['H_over_dp']:.3g}, Ursell {wi['ursell']:.3g}"),
            (wi["wavemaker"],
             f"stroke S {wi['stroke']:.4g} m ({wi['generation']}), group velocity {wi['c_g']:.4g} m/s"),
            ("F_T window", f"x_bar {win.x_bar:.3g} m, t in [{win.t0:.3g}, {win.t1:.3g}] s"),
            ("F_S window", f"t_bar {win.t_bar:.3g} s, x in [{win.x0:.3g}, {win.x1:.3g}] m"),
        ]
        for warning in check_validity(wi["H"], wi["T"], wi["d"]):
            rows.append(("warning", warning))
        if win.t1 - win.t0 < wi["T"]:
            rows.append(("warning", "the F_T window is shorter than a period: raise tmax or set objectives.t_window"))
        if win.x1 - win.x0 < wi["L"]:
            rows.append(("warning", "the F_S window is shorter than a wavelength: set objectives.x_window / t_bar"))
    if as_json:
        info["warnings"] = [v for k, v in rows if k == "warning"]  # the table's warning rows, for scripts too
        print(json.dumps(info, indent=2, default=float))
        return 0
    w = max(len(k) for k, _ in rows)
    print("config OK")
    for k, v in rows:
        print(f"  {k:<{w}}  {v}")
    return 0


def _preview(cfg, d, sc, folder: Path, info: dict) -> str:
    """Write the initial particles into `folder` (`sphwarp.io.preview`); the line validate prints."""
    from .io.preview import write_preview

    try:
        vtp, png = write_preview(cfg, d, sc, folder)
    except OSError as exc:
        raise _UsageError(f"--preview {folder}: cannot write the preview ({exc.strerror or exc}); choose another "
                          "DIR") from None
    info["preview"] = {"vtp": str(vtp), "png": str(png), "particles": len(sc.types)}
    return f"{vtp} ({len(sc.types)} particles, for ParaView) and {png}"


def _fmt_s(s: float) -> str:
    return f"{s:.0f} s" if s < 120 else (f"{s / 60:.1f} min" if s < 7200 else f"{s / 3600:.1f} h")


def _run(cfg, args) -> int:
    from .io.lock import FolderLocked
    from .io.run_folder import RunFolderWarning
    from .run import Simulation

    out = Path(args.out) if args.out else Path("runs") / Path(args.config).stem
    if args.resume and args.overwrite:
        raise _UsageError("--resume and --overwrite exclude each other: --resume goes on with the run in --out, "
                          "--overwrite replaces it")
    try:  # the folder's refusals (in use, holds a run or other files, a checkpoint that does not fit) first
        sim = Simulation(cfg, out, device=args.device, quiet=args.quiet, resume=args.resume, overwrite=args.overwrite)
    except FolderLocked as exc:
        raise _UsageError(str(exc)) from None
    if not args.quiet:
        since = f", resuming at t = {sim.checkpoint['solver']['time']:.4g} s" if sim.checkpoint else ""
        print(f"sphwarp: {cfg.name}: {sim.scene.n_fluid} fluid + {sim.scene.n_boundary} boundary particles "
              f"on {sim.device}, tmax {cfg.tmax} s{since} -> {out}", file=sys.stderr)
        for w in sim.warnings:
            print(f"warning: {w}", file=sys.stderr)
    try:
        with warnings.catch_warnings():  # a stale lock taken over: one line, not Python's warning format
            warnings.simplefilter("always", RunFolderWarning)
            warnings.showwarning = lambda message, *a, **k: print(f"warning: {message}", file=sys.stderr)
            s = sim.run()
    except FolderLocked as exc:  # another run took the folder after the first check
        raise _UsageError(str(exc)) from None
    except OSError as exc:
        from .io.resume_files import write_failure

        where = f"{out / Path(exc.filename).name}" if exc.filename else f"--out {out}"
        why = write_failure(exc) or "cannot write the run folder"
        raise _UsageError(f"{where}: {why} ({exc.strerror or exc}); free some space or make the folder writable, "
                          "or choose another --out") from None
    line = (f"{s['status']}: {s['steps']} steps, t = {s['sim_time']:.4g} s, wall {s['wall_time_s']:.1f} s, "
            f"{s['throughput_particle_steps_per_s']:.3g} particle-steps/s")
    if s["reason"]:
        line += f" ({s['reason']})"
    print(line)
    if s.get("next_step"):
        print(f"next step: {s['next_step']}")
    if "error" in s["metrics"] and s["status"] != "failed":
        print(f"warning: the case metrics failed ({s['metrics']['error']}); the run's data are intact; rerun "
              "with SPHWARP_DEBUG=1 for the traceback", file=sys.stderr)
    if s.get("plot_error"):
        print(f"warning: no plot ({s['plot_error']}); the run's data are intact; --set output.plot=false "
              "skips the plot", file=sys.stderr)
    print(f"output: {out}/ (particles.pvd for ParaView, run.h5, summary.json)")
    if s.get("write_error"):  # a full disk or a read-only folder: the environment, not the run, failed
        return 2
    return EXIT_SIGTERM if s.get("stopped_by_signal") == "SIGTERM" else EXIT[s["status"]]


def _measure(args) -> int:
    """`measure RUN --points FILE | --line ...`: the CSV of `sphwarp.measure`; one line naming it."""
    from .measure import MeasureError, line_points, measure_run, read_points, write_csv

    folder = Path(args.folder)
    variables = tuple(v.strip() for v in args.vars.split(",") if v.strip())
    try:
        if args.line is not None:
            x0, z0, x1, z1, n = args.line
            if n != int(n):
                raise MeasureError(f"--line: N must be a whole number (got {n:g})")
            points = line_points(x0, z0, x1, z1, int(n))
        else:
            from .config.loader import read_yaml

            resolved = folder / "config.resolved.yaml"
            dim = int(read_yaml(resolved).get("dim", 2)) if resolved.is_file() else 2
            points = read_points(args.points, dim)
        _warn_if_running(folder)
        skipped: list[str] = []
        rows = measure_run(folder, points, variables, device=args.device, skipped=skipped)
        out = write_csv(rows, args.csv or folder / "measure.csv")
        for why in skipped:
            print(f"warning: frame left out: {why}", file=sys.stderr)
    except MeasureError as exc:
        raise _UsageError(str(exc)) from None
    except OSError as exc:
        raise _UsageError(f"{exc.filename or args.csv}: cannot write the CSV ({exc.strerror or exc}); choose "
                          "another --csv FILE") from None
    print(f"{len(rows)} rows ({len(points)} points x {len(rows) // max(len(points), 1)} frames) in {out}")
    return 0


def _export(folder: Path, csv_dir: str | None) -> int:
    """CSV files of the run in `folder` (`sphwarp.io.export`); one line naming where they went."""
    from .io.export import ExportError, export_csv

    if csv_dir is None:
        raise _UsageError("export: choose a format: --csv [DIR] (CSV files into DIR, default RUN/csv)")
    _warn_if_running(folder)
    try:
        files = export_csv(folder, csv_dir or None)
    except ExportError as exc:
        raise _UsageError(str(exc)) from None
    except OSError as exc:  # the target cannot be written
        raise _UsageError(f"{exc.filename or csv_dir}: cannot write the CSV files ({exc.strerror or exc}); choose "
                          "another --csv DIR") from None
    where = Path(csv_dir) if csv_dir else folder / "csv"
    print(f"{len(files)} CSV files in {where}/: {', '.join(str(p.relative_to(where)) for p in files)}")
    return 0


def _warn_if_running(folder: Path) -> None:
    """A warning when a live run still writes into `folder`: what export or measure reads is its state so far."""
    from .io.lock import lock_status

    try:
        holder, live = lock_status(folder / "run.lock")
    except OSError:
        return
    if live:
        who = f" ({holder.describe()})" if holder is not None else ""
        print(f"warning: {folder}: the run is still running{who}; this reads what it has written so far, run the "
              "command again once it has ended for the whole run", file=sys.stderr)


def _status(folder: Path) -> int:
    """One line on the run in `folder` (a run marked running whose lock no live process holds: crashed),
    and the next step when it did not complete. Exit 0, or 2 when the folder holds no run."""
    from .io.checkpoint import FILENAME as CHECKPOINT_FILE
    from .io.checkpoint import CheckpointError, read_checkpoint
    from .io.run_folder import inspect_folder, summary_status

    if inspect_folder(folder).kind not in ("run", "legacy"):
        raise _UsageError(f"{folder}: holds no sphwarp run (no manifest.json or summary.json); give the --out "
                          "folder of a run")
    status = summary_status(folder)
    try:
        summary = json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError):
        summary = {}
    line = f"{folder}: {status}"
    if summary.get("status") not in (None, "running"):
        line += (f", t = {summary.get('sim_time', 0):.4g} of {summary.get('tmax', 0):g} s, "
                 f"{summary.get('steps', 0)} steps")
        if summary.get("reason"):
            line += f" ({summary['reason']})"
    print(line)
    if status.startswith("crashed"):
        try:
            t = read_checkpoint(folder)["solver"]["time"]
            print(f"next step: go on from its checkpoint at t = {t:.4g} s with `python -m sphwarp run "
                  f"{folder / 'config.resolved.yaml'} --out {folder} --resume`")
        except CheckpointError as exc:
            why = "it wrote none" if not (folder / CHECKPOINT_FILE).exists() else str(exc)
            print(f"next step: no checkpoint to resume from ({why}); start again with --overwrite "
                  "(output.checkpoint_interval makes a killed run resumable)")
    elif summary.get("next_step"):
        print(f"next step: {summary['next_step']}")
    return 0


def _info() -> int:
    import platform

    import numpy as np
    import warp as wp

    from . import __version__
    from .device import init_warp

    init_warp()
    print(f"sphwarp {__version__}, warp {wp.__version__}, numpy {np.__version__}, python {platform.python_version()}")
    print("devices:")
    for d in wp.get_devices():
        print(f"  {d.alias}: {d.name}")
    if wp.get_cuda_device_count() == 0:
        print("no CUDA device: runs use the CPU backend (one thread per kernel)")
    return 0
