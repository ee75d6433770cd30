"""Particle pairing in the paper's flume: nearest-neighbour distances of the fluid after some waves.

The cubic spline at h = coefh sqrt(2) dp = 2.55 dp (coefh 1.8) is past its pairing limit; pairs of
particles closer than dp lower the effective resolution and add pressure noise. This runs
`configs/flume/stokes2_paper.yaml` at H/dp `--hdp` up to `--tmax` for each variant (kernel, tensile
correction), then prints, for the fluid particles of the flat part (x in [1, 10] m) deeper than 2h below
still water: the median, 5th and 1st percentiles of the nearest-neighbour distance / dp and the
fraction closer than 0.5 dp and 0.7 dp. An undisturbed lattice gives 1.0 everywhere.

    python validation/pairing.py --device cuda:0 --hdp 4 --tmax 10
    python validation/pairing.py --tank --dp 0.01 --tmax 1   # still tank (configs/hydrostatic.yaml with the
                                                             # flume's Table 3 physics), cheap on a CPU
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sphwarp.api import Solver, build_scene, derive, load_config  # noqa: E402

VARIANTS = {  # in the sphwarp formulation, where the tensile correction is a free choice
    "cubic": {"physics.kernel": "cubic", "physics.tensile_correction": False, "physics.formulation": "sphwarp"},
    "cubic+tensile": {"physics.kernel": "cubic", "physics.tensile_correction": True, "physics.formulation": "sphwarp"},
    "wendland": {"physics.kernel": "wendland", "physics.formulation": "sphwarp"},
}


TABLE3 = {"physics.coefh": 1.8, "physics.coefsound": 15.8, "physics.alpha": 3.54e-3, "physics.cfl": 0.176,
          "physics.density_diffusion": "none"}


def nn_stats(dp: float, tmax: float, device, over: dict, tank: bool) -> dict:
    if tank:
        cfg = load_config(ROOT / "configs" / "hydrostatic.yaml", {"dp": dp, "tmax": tmax, **TABLE3, **over})
    else:
        cfg = load_config(ROOT / "configs" / "flume" / "stokes2_paper.yaml",
                          {"dp": dp, "tmax": tmax, "output.vtk": False, **over})
    d = derive(cfg)
    solver = Solver(cfg, d, build_scene(cfg, d.b), device=device)
    wall = time.perf_counter()
    t = 0.0
    while t < tmax:
        solver.advance(200)
        t, steps, _ = solver.clock()
    wall = time.perf_counter() - wall
    snap = solver.snapshot()
    x = snap["x"]
    fluid = snap["code"] == 0
    if tank:  # interior: 3h from the walls and the bottom, 2h below the surface
        lo, hi = np.array(cfg.fluid[0].min), np.array(cfg.fluid[0].max)
        sel = (fluid & (x[:, 0] >= lo[0] + 3 * d.h) & (x[:, 0] <= hi[0] - 3 * d.h) & (x[:, -1] >= lo[-1] + 3 * d.h)
               & (x[:, -1] <= hi[-1] - 2 * d.h))
    else:
        sel = fluid & (x[:, 0] >= 1.0) & (x[:, 0] <= 10.0) & (x[:, -1] < cfg.flume.depth - 2.0 * d.h)
    tree = cKDTree(x[fluid])
    dist, _ = tree.query(x[sel], k=2)
    nn = dist[:, 1] / dp
    return {"t": float(t), "steps": int(steps), "wall_s": wall, "particles": int(sel.sum()),
            "nn_median": float(np.median(nn)), "nn_p5": float(np.percentile(nn, 5)),
            "nn_p1": float(np.percentile(nn, 1)), "frac_below_0.5": float(np.mean(nn < 0.5)),
            "frac_below_0.7": float(np.mean(nn < 0.7))}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--device", default=None)
    ap.add_argument("--hdp", type=float, default=4.0, help="flume resolution H/dp (dp = 0.1 m / H/dp)")
    ap.add_argument("--tank", action="store_true", help="the still tank instead of the flume")
    ap.add_argument("--dp", type=float, default=0.01, help="tank resolution [m] (with --tank)")
    ap.add_argument("--tmax", type=float, default=10.0)
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    a = ap.parse_args(argv)
    for name in a.variants:
        dp = a.dp if a.tank else 0.1 / a.hdp
        r = nn_stats(dp, a.tmax, a.device, VARIANTS[name], a.tank)
        print(json.dumps({"variant": name, "case": "tank" if a.tank else "flume", "dp": dp, **r}), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
