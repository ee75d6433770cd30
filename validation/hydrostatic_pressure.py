"""The still tank's SPH pressure against rho g (d - z) as the smoothing length changes: configs/hydrostatic.yaml
(1 m wide, d = 0.5 m, Wendland) run to --tmax at each --coefh with walls of ceil(2h / dp) layers, wall probes on
the left wall's face (x = 0) and probes in mid-tank (x = 0.5 m) at z = 0.05 ... 0.45 m, each averaged over the
run's second half; beside it the square lattice's kernel-gradient moment M = -sum_b V_b (x_a - x_b) dW_ab/dx_a
(1 for the continuous kernel): a uniform pressure gradient G on the lattice is read by the symmetric SPH gradient
as M G, so the fluid at rest needs a gradient rho g / M, a pressure higher by 1/M - 1.

    python validation/hydrostatic_pressure.py [--coefh 1.2 1.5 1.8] [--dp 0.025] [--boundary mdbc] [--tmax 1.0]
        [--coefsound 20]
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from sphwarp.api import run_case  # noqa: E402

RHO, G, DEPTH = 1000.0, 9.81, 0.5
HEIGHTS = (0.05, 0.15, 0.25, 0.35, 0.45)


def lattice_moment(coefh: float, n: int = 8) -> float:
    """M of the 2D Wendland C2 kernel, W = 7/(4 pi h^2) (1 - q/2)^4 (2q + 1), q = r/h < 2 (Wendland 1995), on a
    square lattice of spacing dp = 1 with h = coefh sqrt(2) dp (written here; nothing of sphwarp)."""
    h = coefh * math.sqrt(2.0)
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1))
    x, z = i.ravel().astype(float), j.ravel().astype(float)
    r = np.hypot(x, z)
    x, r = x[r > 0], r[r > 0]
    q = r / h
    dwdr = np.where(q < 2.0, 7.0 / (4.0 * math.pi * h * h) * (-5.0 * q * (1.0 - q / 2.0) ** 3) / h, 0.0)
    return float(-np.sum((-x) * dwdr * (-x) / r))  # x_a - x_b = -x; dW/dx_a = dW/dr (x_a - x_b) / r


def measure(coefh: float, dp: float, boundary: str, tmax: float, out: Path, coefsound: float = 20.0) -> dict:
    """Relative deviation from rho g (d - z) at the wall and mid-tank probes at each height of HEIGHTS."""
    layers = max(3, math.ceil(2.0 * coefh * math.sqrt(2.0) - 1e-9))  # the walls cover the kernel's support 2h
    gauges = {"interval": 0.01, "wall_probes": [{"name": f"w{z}", "point": [0.0, z]} for z in HEIGHTS],
              "probes": [{"name": f"i{z}", "x": 0.5, "z": z} for z in HEIGHTS]}
    s = run_case(ROOT / "configs" / "hydrostatic.yaml", out, device="cpu", overrides={
        "dp": dp, "tmax": tmax, "physics.coefh": coefh, "physics.coefsound": coefsound, "physics.boundary": boundary,
        "output.frame_interval": 0, "output.plot": False, "output.vtk": False, "gauges": gauges,
        "boundaries": [{"type": "tank", "min": [0.0, 0.0], "max": [1.0, 0.8], "layers": layers}]})
    if s["status"] != "completed":
        raise SystemExit(f"coefh {coefh}: {s['status']} ({s.get('reason')})")
    row = {}
    with h5py.File(out / "run.h5", "r") as f:
        for z in HEIGHTS:
            ref = RHO * G * (DEPTH - z)
            for kind, group in (("wall", f"wall_probes/w{z}"), ("mid", f"probes/i{z}")):
                t, p = f[f"{group}/time"][:], f[f"{group}/pressure"][:]
                row[(kind, z)] = float(p[t >= 0.5 * tmax].mean()) / ref - 1.0
    return row


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--coefh", type=float, nargs="+", default=[1.2, 1.5, 1.8])
    ap.add_argument("--dp", type=float, default=0.025)
    ap.add_argument("--boundary", choices=("dbc", "mdbc"), default="mdbc")
    ap.add_argument("--tmax", type=float, default=1.0)
    ap.add_argument("--coefsound", type=float, default=20.0, help="the config's 20 by default")
    a = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="hydrostatic_pressure_"))
    print(f"dp {a.dp} m, {a.boundary}, coefsound {a.coefsound:g}; deviation from rho g (d - z), wall / mid-tank, "
          "at z [m]")
    print("coefh  1/M-1   " + "  ".join(f"z={z:<13g}" for z in HEIGHTS))
    for coefh in a.coefh:
        row = measure(coefh, a.dp, a.boundary, a.tmax, tmp / f"coefh{coefh:g}", a.coefsound)
        cells = "  ".join(f"{100 * row[('wall', z)]:+.2f}/{100 * row[('mid', z)]:+.2f}%" for z in HEIGHTS)
        print(f"{coefh:<5g}  {100 * (1.0 / lattice_moment(coefh) - 1.0):+.2f}%  {cells}", flush=True)


if __name__ == "__main__":
    main()
