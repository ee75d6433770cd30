"""A restarted run against the run that never stopped, on any device (the CPU case is tests/sphwarp/test_restart.py).

Runs `configs/flume/quick.yaml` (or `--config`) straight to `--tmax`, and again to tmax/2 then resumed to
tmax from its checkpoint, and prints for each state array whether the two final states are bitwise
equal and their largest difference, and the same for every run.h5 series (the t_bar profile follows
tmax, so `profiles` is compared on the rows both runs hold). On CUDA the step has no order-dependent
floating-point atomics (the pair loop gathers per particle; dt's maxima are order-free), so bitwise
equality is expected there too.

    python validation/restart.py --device cuda:0 --dp 0.02 --tmax 2
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sphwarp.api import run_case  # noqa: E402
from sphwarp.io.checkpoint import read_checkpoint  # noqa: E402


def _series(folder: Path) -> dict:
    out = {}
    with h5py.File(folder / "run.h5", "r") as f:
        f.visititems(lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) else None)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=str(ROOT / "configs" / "flume" / "quick.yaml"))
    ap.add_argument("--device", default=None)
    ap.add_argument("--dp", type=float, default=0.04)
    ap.add_argument("--tmax", type=float, default=1.0)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    over = {"dp": args.dp, "output.vtk": False, "output.plot": False}
    tmp = Path(tempfile.mkdtemp(prefix="sphwarp_restart_"))
    t0 = time.perf_counter()
    a = run_case(args.config, tmp / "straight", device=args.device, overrides={**over, "tmax": args.tmax})
    run_case(args.config, tmp / "resumed", device=args.device, overrides={**over, "tmax": 0.5 * args.tmax})
    b = run_case(args.config, tmp / "resumed", device=args.device, overrides={**over, "tmax": args.tmax}, resume=True)
    rows = {"device": a["device_name"], "particles": a["particles_fluid"] + a["particles_boundary"],
            "steps": [a["steps"], b["steps"]], "status": [a["status"], b["status"]], "state": {}, "series": {}}
    sa, sb = (read_checkpoint(tmp / k)["solver"] for k in ("straight", "resumed"))
    for k in sa["arrays"]:
        x, y = sa["arrays"][k], sb["arrays"][k]
        rows["state"][k] = {"bitwise": bool(np.array_equal(x, y)),
                            "max_abs_diff": float(np.max(np.abs(x.astype(float) - y.astype(float))))}
    ha, hb = _series(tmp / "straight"), _series(tmp / "resumed")
    keep = np.isin(hb.get("profiles/time", []), ha.get("profiles/time", []))
    for k in sorted(ha):
        y = hb.get(k)
        if k.startswith("profiles/") and k != "profiles/x" and y is not None:
            y = y[keep]
        same = y is not None and y.shape == ha[k].shape and np.array_equal(ha[k], y, equal_nan=True)
        rows["series"][k] = bool(same)
    rows["wall_s"] = time.perf_counter() - t0
    print(json.dumps(rows, indent=1))
    print(f"state bitwise equal: {all(v['bitwise'] for v in rows['state'].values())}; "
          f"series equal: {all(rows['series'].values())} ({rows['device']}, {rows['particles']} particles, "
          f"{a['steps']} steps)")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
