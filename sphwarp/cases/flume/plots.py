"""The flume's figures: flume.png (gauges and profile against Stokes theory, wave height along the flume) and
probes.png (orbital velocities). Matplotlib's Figure only: the caller's backend is left alone."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ...waves import stokes2_velocity
from .metrics import wave_heights

if TYPE_CHECKING:
    from .case import FlumeCase


def plot_flume(case: FlumeCase, out_dir: Path, metrics: dict) -> Path:
    """flume.png (the gauge at x_bar, the profile at t_bar, H(x), the other point gauges against theory) and,
    with probes, probes.png."""
    from matplotlib.figure import Figure  # no pyplot: the caller's backend is left alone

    w = case.windows
    # the other point gauges (paper Figs. 10-11: x/L = 2/3 and 1) each get a panel after the three
    extra = [(n, x) for n, x in zip(case.record.point_names, case.record.point_x) if abs(x - w.x_bar) > 1e-9][:3]
    fig = Figure(figsize=(10, 10 + 2.6 * len(extra)))
    axes = fig.subplots(3 + len(extra), 1)
    t, eta = (np.asarray(a) for a in case.record.series_at(w.x_bar))
    ft, fs = metrics.get("F_T"), metrics.get("F_S")
    conv = f"{case.cfg.objectives.normaliser}/{case.cfg.objectives.phase}"
    title = f"{case.cfg.name}: gauge at x = {w.x_bar:.2f} m" + (f", F_T = {ft:.3f} ({conv})" if ft is not None else "")
    order = case.order
    other = 5 - order  # the other Stokes order, dashed: its speed differs by the amplitude dispersion
    if len(t):
        _against_theory(axes[0], t, case.theory(w.x_bar, t), eta, (w.t0, w.t1), "F_T window", order,
                        case.theory(w.x_bar, t, other), other)
    _label(axes[0], title, "t [s]", "upper left")
    title = "profile"
    if case.record.profiles:
        tp, ep = case.record.profile_near(w.t_bar)
        px = case.record.profile_x
        _against_theory(axes[1], px, case.theory(px, tp), ep, (w.x0, w.x1), "F_S window",
                        order, case.theory(px, tp, other), other)
        title = f"profile at t = {tp:.2f} s" + (f", F_S = {fs:.3f} ({conv})" if fs is not None else "")
    _label(axes[1], title, "x [m]", "upper right")
    ax = axes[2]
    if len(case.record.height_x):
        ax.plot(case.record.height_x, wave_heights(case), "ro-", ms=3, label="sphwarp H(x)")
    ax.axhline(case.H, color="k", lw=1.0, label=f"target H = {case.H} m")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("wave height [m]")
    ax.set_ylim(0, 1.6 * case.H)
    ax.legend(fontsize=8)
    ax.set_title(f"wave height along the flume (dp = {case.cfg.dp:.4g} m, H/dp = {case.H / case.cfg.dp:.1f})")
    for ax, (name, x) in zip(axes[3:], extra):
        t, eta = (np.asarray(a) for a in case.record.series.get(name, ([], [])))
        if len(t):  # developed and before the beach's reflection returns, as for F_T
            window = (float(case.t_dev(x)), float(min(case.t_ref(x), case.cfg.tmax)))
            _against_theory(ax, t, case.theory(x, t), eta, window, "developed, no reflection", order,
                            case.theory(x, t, other), other)
        _label(ax, f"gauge {name} at x = {x:.2f} m ({x / case.cfg.flume.length:.2f} of the flume length)", "t [s]",
               "upper left")
    fig.tight_layout()
    path = out_dir / case.plot_name
    fig.savefig(path, dpi=110)
    if case.record.probe_at:
        plot_probes(case, out_dir, metrics.get("probes", {}))
    return path

def plot_probes(case: FlumeCase, out_dir: Path, metrics: dict) -> Path:
    """probes.png: u and w at every probe against the Stokes 2 orbital velocity."""
    from matplotlib.figure import Figure

    names = list(case.record.probe_at)
    fig = Figure(figsize=(10, 2.6 * len(names) + 0.6))
    axes = np.atleast_2d(fig.subplots(len(names), 2, squeeze=False))
    for row, name in zip(axes, names):
        x, z = case.record.probe_at[name][0], case.record.probe_at[name][-1]  # (x, [y,] z)
        t, vel, _, _ = (np.asarray(c, dtype=float) for c in case.record.probe_rows.get(name, ([], [], [], [])))
        if len(t) == 0:
            continue
        th = stokes2_velocity(x, z - case.layout.fill_depth, t, case.H, case.T, case.d, phase=-case.cfg.wave.phase,
                              g=case.g)
        m = metrics.get(name, {})
        window = m.get("window", [0.0, 0.0])
        for ax, k, label in ((row[0], 0, "u"), (row[1], -1, "w")):
            ax.plot(t, th[0 if k == 0 else 1], "k-", lw=1.2, label="Stokes 2")
            ax.plot(t, vel[:, k], "r-", lw=1.0, label="sphwarp")
            if window[1] > window[0]:
                ax.axvspan(*window, color="0.9", zorder=0, label="developed, no reflection")
            err = m.get(f"{label}_rel_rms")
            ax.set_title(f"{name} (x = {x:.2f} m, z = {z:.2f} m): {label}" + (f", rel. RMS {err:.3f}" if err else ""))
            ax.set_xlabel("t [s]")
            ax.set_ylabel(f"{label} [m/s]")
            ax.legend(loc="upper left", fontsize=7)
    fig.tight_layout()
    path = out_dir / "probes.png"
    fig.savefig(path, dpi=100)
    return path


def _against_theory(ax, x, theory, sph, window, window_label, order, other, other_order):
    ax.plot(x, theory, "k-", lw=1.2, label=f"Stokes {order} (objective)")
    ax.plot(x, other, "--", color="0.45", lw=0.9, label=f"Stokes {other_order}")
    ax.plot(x, sph, "r-", lw=1.0, label="sphwarp")
    if window[1] > window[0]:  # a run shorter than the developed-wave window has none
        ax.axvspan(*window, color="0.9", zorder=0, label=window_label)


def _label(ax, title, xlabel, legend_loc):
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("η [m]")
    if ax.get_legend_handles_labels()[0]:  # a panel left empty (a run too short for it) has no legend
        ax.legend(loc=legend_loc, fontsize=8)


def plot_target(case: FlumeCase, out_dir: Path, metrics: dict) -> Path:
    """flume.png of a solitary wave, an irregular sea or a focused group: every point gauge against its target
    (`case.target`), the window of its metrics shaded."""
    from matplotlib.figure import Figure

    rec, target = case.record, case.target
    names = list(rec.point_names)
    fig = Figure(figsize=(10, 2.6 * max(1, len(names)) + 0.6))
    axes = fig.subplots(max(1, len(names)), 1, squeeze=False)[:, 0]
    if target.name == "solitary":
        label = "solitary wave (Goring 1978)"
    else:  # an irregular sea or a focused group: linear, or with its bound second-order waves
        label = "linear target" if target.pairs is None else "second-order target"
    for ax, name, x in zip(axes, names, rec.point_x):
        t, eta = (np.asarray(a, dtype=float) for a in rec.series.get(name, ([], [])))
        m = metrics.get("gauges", {}).get(name, {})
        if len(t):
            ax.plot(t, target.elevation(x, t), "k-", lw=1.2, label=label)
            ax.plot(t, eta, "r-", lw=1.0, label="sphwarp")
        window = m.get("window") or ([m["arrival_theory"] - 2.0 / (target.wave.k * target.wave.c),
                                      m["arrival_theory"] + 2.0 / (target.wave.k * target.wave.c)]
                                     if "arrival_theory" in m else None)
        if window:
            ax.axvspan(*window, color="0.9", zorder=0, label="metrics window")
        err = m.get("rms_error")
        extra = (f", peak error {m['peak_error']:+.3f}, arrival error {m['arrival_error']:+.3f} s"
                 if m.get("peak_error") is not None else
                 f", Hm0 {m['Hm0']:.4f} m (target {m['Hm0_target']:.4f} m)" if m.get("Hm0") is not None else
                 f", crest {m['crest']:.4f} m at {m['crest_time']:.2f} s (target {m['crest_target']:.4f} m at "
                 f"{m['crest_time_target']:.2f} s)" if m.get("crest") is not None else "")
        scale = "A" if target.name == "focused" else "H"
        title = f"gauge {name} at x = {x:.2f} m"
        if err is not None:
            title += f": RMS error / {scale} {err:.3f}{extra}"
        _label(ax, title, "t [s]", "upper left")
    fig.tight_layout()
    path = out_dir / case.plot_name
    fig.savefig(path, dpi=100)
    return path
