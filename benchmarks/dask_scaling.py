"""A real-SPH calibration on a Dask LocalCluster: designs per hour with 1 and N workers, and a worker
killed mid-evaluation (the `--workers` code path; on a multi-GPU machine one worker per GPU).

    python benchmarks/dask_scaling.py [--workers 1 2] [--kill] [--out runs/dask_scaling] [--json OUT]

Runs `configs/calib/tiny_flume.yaml` (real sphwarp flume runs) with a reduced design budget for each
worker count. With --kill, during the run with the most workers one worker process is SIGKILLed while
it evaluates a design; afterwards the archive must hold every design exactly once, and the start log
shows the lost design was started twice. Prints a table and `N passed, M failed` for the checks.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

CONFIG = ROOT / "configs" / "calib" / "tiny_flume.yaml"


def logged_flume(params, *, workdir, start_log, **options):
    """The sphwarp flume evaluator, logging (pid, design folder) when a design starts."""
    from calib.evaluate import sphwarp_flume

    with open(start_log, "a") as f:
        f.write(json.dumps({"pid": os.getpid(), "workdir": str(workdir), "t": time.time()}) + "\n")
    return sphwarp_flume(params, workdir=workdir, **options)


def _killer(runner, start_log: Path, done: threading.Event, record: dict):
    """Kill the worker that starts the 3rd design, 3 s into its run."""
    while not done.is_set():
        lines = start_log.read_text().splitlines() if start_log.exists() else []
        if len(lines) >= 3:
            victim = json.loads(lines[2])
            time.sleep(3.0)
            os.kill(victim["pid"], signal.SIGKILL)
            record.update(victim)
            return
        time.sleep(0.2)


def run(workers: int, out: Path, kill: bool, population: int, generations: int) -> dict:
    import yaml

    from calib.archive import read_archive
    from calib.config import parse_config
    from calib.runners import DaskRunner
    from calib.workflow import calibrate

    raw = yaml.safe_load(CONFIG.read_text())
    start_log = out / "starts.jsonl"
    out.mkdir(parents=True, exist_ok=True)
    start_log.unlink(missing_ok=True)
    raw["evaluator"] = "benchmarks.dask_scaling:logged_flume"
    raw["evaluator_options"] = {**raw.get("evaluator_options", {}), "start_log": str(start_log)}
    raw["phase1"] = {**raw["phase1"], "population": population, "generations": generations}
    raw["phase3"] = {**raw["phase3"], "iterations": 1}
    config = parse_config(raw, root=CONFIG.parent)
    os.environ["PYTHONPATH"] = os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])
    runner = DaskRunner.local(workers)
    killed: dict = {}
    done = threading.Event()
    if kill:
        threading.Thread(target=_killer, args=(runner, start_log, done, killed), daemon=True).start()
    t0 = time.perf_counter()
    try:
        summary = calibrate(config, out / "calib", runner)
    finally:
        done.set()
        runner.close()
    wall = time.perf_counter() - t0
    archive = read_archive(out / "calib" / "archive.h5")
    starts = [json.loads(x) for x in start_log.read_text().splitlines()]
    n = len(archive)
    row = {"workers": workers, "designs": n, "wall_s": wall, "designs_per_hour": 3600.0 * n / wall,
           "starts": len(starts), "unique_designs": len(set(archive.key)), "statuses": sorted(set(archive.status)),
           "killed": bool(killed), "evaluations": summary.get("evaluations")}
    if killed:
        again = sum(1 for s in starts if s["workdir"] == killed["workdir"])
        row["killed_design_started"] = again
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--kill", action="store_true", help="kill a worker mid-evaluation in the largest run")
    ap.add_argument("--population", type=int, default=6)
    ap.add_argument("--generations", type=int, default=1)
    ap.add_argument("--out", default="runs/dask_scaling")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    rows = []
    for w in args.workers:
        rows.append(run(w, Path(args.out) / f"w{w}", args.kill and w == max(args.workers), args.population,
                        args.generations))
        print(json.dumps(rows[-1]), flush=True)
    base = rows[0]["designs_per_hour"] / rows[0]["workers"]
    print("\n| workers | designs | wall [s] | designs/hour | scaling efficiency | worker killed |")
    print("|---:|---:|---:|---:|---:|---|")
    for r in rows:
        eff = r["designs_per_hour"] / (base * r["workers"])
        print(f"| {r['workers']} | {r['designs']} | {r['wall_s']:.1f} | {r['designs_per_hour']:.1f} | {eff:.2f} | "
              f"{'yes (design started ' + str(r.get('killed_design_started')) + 'x)' if r['killed'] else 'no'} |")
    checks = []
    for r in rows:
        checks.append(r["designs"] == r["unique_designs"])  # every design once
        checks.append(r["statuses"] in (["completed"], ["completed", "failed"], ["failed"]))
        if r["killed"]:
            checks.append(r.get("killed_design_started", 0) >= 2 and r["starts"] >= r["designs"] + 1)
    print(f"{sum(checks)} passed, {len(checks) - sum(checks)} failed")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))
    return 0 if all(checks) else 1


if __name__ == "__main__":
    sys.exit(main())
