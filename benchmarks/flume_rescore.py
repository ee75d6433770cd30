"""F_S and F_T of finished flume runs against 2nd- and 3rd-order Stokes theory, from their run.h5.

    python benchmarks/flume_rescore.py RUN_DIR [RUN_DIR ...] [--json OUT]

The paper's objective compares the SPH wave with 2nd-order Stokes theory (Eq. 1), whose wavenumber is
the linear one, omega^2 = g k tanh(kd). A real wave of steepness H/L = 0.05 travels faster: at third
order its speed grows by eps^2 (eps = kH/2), and in a closed flume the return current that carries the
Stokes drift back slows it again a little (Fenton 1985, zero mass transport; `stokes3_wavenumber`).
For the paper's wave (H 0.1 m, L 2 m, d 1.2 m) that is k = 3.088 1/m instead of pi, a 1.7 % longer
wave. Over the F_S window (about 2 to 13 m from the piston) the phase of a wave that obeys the
nonlinear dispersion drifts by 0.6 rad from Eq. 1, which alone costs an F of about 0.3-0.4.

This script recomputes the objectives of each run with the definitions of sphwarp.cases.flume (same
windows, same normalisation) against
  stokes2: the config's theory of the paper (Eq. 1, linear dispersion) — reproduces summary.json;
  stokes3: Fenton's (1985) third-order wave of the same H and T in a closed flume,
and prints both beside the wavenumber each theory predicts. It needs no Warp.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import h5py
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from sphwarp.waves import relative_rms, stokes2_elevation, stokes3_elevation, wavenumber  # noqa: E402
from sphwarp.waves.stokes import stokes3_wavenumber  # noqa: E402


def _attr(f, name) -> dict:
    v = f.attrs[name]
    return json.loads(v) if isinstance(v, (str, bytes)) else dict(v)


def rescore(run: Path) -> dict:
    with h5py.File(run / "run.h5", "r") as f:
        wave, win, cfg = _attr(f, "wave"), _attr(f, "windows"), _attr(f, "config")
        gauge = next((g for g in f["gauges"] if abs(float(f[f"gauges/{g}"].attrs["x"]) - win["x_bar"]) < 1e-9), None)
        if gauge is None:
            raise SystemExit(f"{run}: no point gauge at x_bar = {win['x_bar']} m")
        tg, eg = f[f"gauges/{gauge}/time"][()], f[f"gauges/{gauge}/elevation"][()]
        px, pt, pe = f["profiles/x"][()], f["profiles/time"][()], f["profiles/elevation"][()]
    H, T, d = float(wave["H"]), float(wave["T"]), float(wave["d"])
    phase = -float(cfg.get("wave", {}).get("phase", 0.0) or 0.0)
    g = -float(cfg.get("physics", {}).get("gravity", [0.0, 0.0, -9.81])[-1])
    sel_t = (tg >= win["t0"]) & (tg <= win["t1"]) & np.isfinite(eg)
    i = int(np.argmin(np.abs(pt - win["t_bar"])))
    sel_x = (px >= win["x0"]) & (px <= win["x1"]) & np.isfinite(pe[i])
    out = {"run": str(run), "kernel": cfg.get("physics", {}).get("kernel"), "H_dp": H / float(cfg["dp"]),
           "k_linear": float(wavenumber(T, d, g)), "k_stokes3": float(stokes3_wavenumber(H, T, d, g=g))}
    theories = {"stokes2": lambda x, t: stokes2_elevation(x, t, H, T, d, phase=phase, g=g),
                "stokes3": lambda x, t: stokes3_elevation(x, t, H, T, d, phase=phase, g=g)}
    for name, eta in theories.items():
        out[f"F_T_{name}"] = relative_rms(eg[sel_t], eta(win["x_bar"], tg[sel_t]))
        out[f"F_S_{name}"] = relative_rms(pe[i][sel_x], eta(px[sel_x], pt[i]))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    rows = [rescore(r) for r in args.runs]
    print("| run | kernel | H/dp | F_S (Stokes 2) | F_T (Stokes 2) | F_S (Stokes 3) | F_T (Stokes 3) |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {Path(r['run']).name} | {r['kernel']} | {r['H_dp']:.3g} | {r['F_S_stokes2']:.3f} | {r['F_T_stokes2']:.3f} "
              f"| {r['F_S_stokes3']:.3f} | {r['F_T_stokes3']:.3f} |")
    print(f"k: linear {rows[0]['k_linear']:.4f} 1/m, third order (closed flume) {rows[0]['k_stokes3']:.4f} 1/m")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
