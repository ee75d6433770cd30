"""Wavenumber and height decay of a flume run, from its height gauges in run.h5.

    python benchmarks/flume_phase.py RUN_DIR [RUN_DIR ...] [--t0 12 --t1 20 --x0 2 --x1 10]

At every height gauge x in [x0, x1] a least-squares fit of eta(t) = a cos(w t) + b sin(w t) + c over
t in [t0, t1] at the wave's angular frequency w = 2 pi / T gives the first-harmonic amplitude A(x) and
phase phi(x). The phase, unwrapped along x, is fitted by phi = k x + phi0: k is the SPH wave's
wavenumber (theory: sphwarp.waves.wavenumber(T, d), pi 1/m for the paper's wave). ln A(x) fitted by
a line gives the spatial decay rate of the first harmonic [1/m]. validation/linear_train_phase_fit.py
shows that this fit returns k = pi on the linear wave train of the same ramped piston, so a k off pi is
the solver's.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import h5py
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from sphwarp.waves import wavenumber


def fit(run: Path, t0: float, t1: float, x0: float, x1: float) -> dict:
    with h5py.File(run / "run.h5", "r") as f:
        wave = json.loads(f.attrs["wave"]) if isinstance(f.attrs["wave"], str) else dict(f.attrs["wave"])
        x = f["height_gauges/x"][()]
        t = f["height_gauges/time"][()]
        eta = f["height_gauges/elevation"][()]
    T, d = float(wave["T"]), float(wave["d"])
    w = 2 * np.pi / T
    sel = (t >= t0) & (t <= t1)
    if sel.sum() < 10:
        raise SystemExit(f"{run}: fewer than 10 gauge samples in t = [{t0}, {t1}] s (run ends at {t[-1]:.2f} s)")
    M = np.column_stack([np.cos(w * t[sel]), np.sin(w * t[sel]), np.ones(sel.sum())])
    xs = (x >= x0) & (x <= x1)
    coef, *_ = np.linalg.lstsq(M, eta[sel][:, xs], rcond=None)
    amp = np.hypot(coef[0], coef[1])
    phase = np.unwrap(np.arctan2(coef[1], coef[0]))  # eta ~ A cos(w t - phi): phi = k x for +x travel
    k, _ = np.polyfit(x[xs], phase, 1)
    decay, lnA0 = np.polyfit(x[xs], np.log(amp), 1)
    k_th = wavenumber(T, d)
    return {"run": str(run), "k": float(k), "k_theory": float(k_th), "k_error": float(k / k_th - 1),
            "wavelength": float(2 * np.pi / k), "decay_per_m": float(-decay),
            "H_first_harmonic_at_x0": float(2 * np.exp(lnA0 + decay * x0)),
            "H_first_harmonic_at_x1": float(2 * np.exp(lnA0 + decay * x1)),
            "window": {"t0": t0, "t1": t1, "x0": x0, "x1": x1}, "gauges": int(xs.sum())}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--t0", type=float, default=12.0)
    ap.add_argument("--t1", type=float, default=20.0)
    ap.add_argument("--x0", type=float, default=2.0)
    ap.add_argument("--x1", type=float, default=10.0)
    a = ap.parse_args(argv)
    for run in a.runs:
        print(json.dumps(fit(run, a.t0, a.t1, a.x0, a.x1)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
