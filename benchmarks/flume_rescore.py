"""F_S and F_T of finished flume runs against 2nd- and 3rd-order Stokes theory, from their run.h5.

    python benchmarks/flume_rescore.py RUN_DIR [RUN_DIR ...] [--json OUT]

The paper's objective compares the SPH wave with 2nd-order Stokes theory (Eq. 1), whose wavenumber is
the linear one, omega^2 = g k tanh(kd). A real wave of steepness H/L = 0.05 travels faster: at third
order its speed grows by eps^2 (eps = kH/2), and in a closed flume the return current that carries the
Stokes drift back slows it again a little (Fenton 1985, zero mass transport; `stokes3_wavenumber`).
For the paper's wave (H 0.1 m, L 2 m, d 1.2 m) that is k = 3.088 1/m instead of pi, a 1.7 % longer
wave. Over the F_S window (about 2 to 13 m from the piston) the phase of a wave that obeys the
nonlinear dispersion drifts by 0.6 rad from Eq. 1, which alone costs an F of about 0.3-0.4.

This script rebuilds each run's case from its run.h5 (`FlumeCase.from_run`: same windows, same
normalisation, the current code's definitions) and prints F against
  stokes2: Eq. 1, linear dispersion — reproduces summary.json for a config with `wave.theory: stokes2`;
  stokes3: Fenton's (1985) third-order wave of the same H and T in a closed flume,
beside the wavenumber each theory predicts. Runs made since `metrics.by_theory` existed carry the same numbers.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from sphwarp.cases.flume import FlumeCase  # noqa: E402
from sphwarp.waves import wavenumber  # noqa: E402
from sphwarp.waves.stokes import stokes3_wavenumber  # noqa: E402


def rescore(run: Path) -> dict:
    case = FlumeCase.from_run(run)
    by = case.metrics()["by_theory"]
    out = {"run": str(run), "kernel": case.cfg.physics.kernel, "H_dp": case.H / case.cfg.dp,
           "k_linear": float(wavenumber(case.T, case.d, case.g)),
           "k_stokes3": float(stokes3_wavenumber(case.H, case.T, case.d, g=case.g))}
    for name, values in by.items():
        out[f"F_S_{name}"], out[f"F_T_{name}"] = values["F_S"], values["F_T"]
    return out


def _f(v):
    return "—" if v is None else f"{v:.3f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    rows = [rescore(r) for r in args.runs]
    print("| run | kernel | H/dp | F_S (Stokes 2) | F_T (Stokes 2) | F_S (Stokes 3) | F_T (Stokes 3) |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {Path(r['run']).name} | {r['kernel']} | {r['H_dp']:.3g} | {_f(r['F_S_stokes2'])} | {_f(r['F_T_stokes2'])} "
              f"| {_f(r['F_S_stokes3'])} | {_f(r['F_T_stokes3'])} |")
    print(f"k: linear {rows[0]['k_linear']:.4f} 1/m, third order (closed flume) {rows[0]['k_stokes3']:.4f} 1/m")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
