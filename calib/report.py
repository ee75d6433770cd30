"""Plots of a calibration folder, after the paper's figures, and the Table-2 text.

Fig. 4 objective histories, Fig. 5 sensitivity (normalised influence), Fig. 6 Pareto plane (real,
virtual, Kriging best and its real value), Fig. 8 bubble chart of the training designs by the
resolution parameter (H/dp), Fig. 9 cost (``cost_key``: wall time, or particle-steps) against
resolution and each error against cost, with the speed-error front.
matplotlib is imported only here, with figures drawn off-screen (``matplotlib.figure.Figure``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

from calib.archive import read_archive
from calib.results import read_config, read_json, read_virtual


def format_summary(summary: dict, objectives) -> str:
    """The paper's Table 2 (Phase 1 best, Kriging best, its real value) with parameters, as text."""
    columns = [("Best Phase 1", summary["phase1_best"]["objectives"], summary["phase1_best"]["parameters"])]
    if summary["kriging_best"] is not None:
        best = summary["kriging_best"]
        columns += [("Kriging (virtual)", best["virtual"], best["parameters"]), ("Kriging (real)", best["real"], None)]
    lines = [f"{'':>12}" + "".join(f"{title:>20}" for title, _, _ in columns)]
    for name in objectives:
        lines.append(f"{name:>12}" + "".join(f"{values[name]:>20.4g}" for _, values, _ in columns))
    for name in columns[0][2]:
        lines.append(f"{name:>12}" + "".join(f"{p[name]:>20.4g}" if p else f"{'':>20}" for _, _, p in columns))
    loo = ", ".join(f"{k} {v:.2%}" for k, v in summary["surrogate"]["loo_error"].items())
    lines.append(
        f"converged: {summary['converged']}; leave-one-out error (Eq. 21): {loo}; "
        f"real evaluations: {summary['evaluations']['real']} ({summary['evaluations']['failed']} failed)"
    )
    return "\n".join(lines)


@dataclass(frozen=True)
class _Designs:
    """The real designs of Phases 1-3 of a calibration folder, as the figures read them."""

    config: object
    archive: object
    rows: np.ndarray  # archive rows of Phases 1-3
    ok: np.ndarray  # completed, per row
    X: np.ndarray
    F: np.ndarray


def write_report(out_dir: str | Path) -> list[Path]:
    """Draw the figures of a calibration folder into ``out_dir/plots``; returns their paths."""
    out = Path(out_dir)
    config, summary = read_config(out), read_json(out / "summary.json")
    archive = read_archive(out / "archive.h5")
    rows = np.flatnonzero(archive.phase <= 3)
    ok = np.array([archive.status[i] == "completed" for i in rows])
    d = _Designs(config, archive, rows, ok, archive.X[rows], archive.F[rows])
    virtual = read_virtual(out / "virtual.h5")
    plots = out / "plots"
    plots.mkdir(exist_ok=True)
    figures = [("fig4_history.png", lambda: _fig_history(d)),
               ("fig5_sensitivity.png", lambda: _fig_sensitivity(d, out))]
    if len(config.objectives) >= 2:
        figures += [("fig6_pareto.png", lambda: _fig_pareto(d, virtual, summary["kriging_best"])),
                    ("fig8_bubble.png", lambda: _fig_bubble(d, virtual))]
    figures.append(("fig9_cost.png", lambda: _fig_cost(d)))
    written = []
    for name, draw in figures:  # each saved as soon as it is drawn
        fig = draw()
        fig.tight_layout()
        fig.savefig(plots / name, dpi=120)
        written.append(plots / name)
    return written


def _fig_history(d: _Designs):
    """Fig. 4: objective histories."""
    from matplotlib.figure import Figure

    archive, names, ok, F, rows = d.archive, d.config.objectives, d.ok, d.F, d.rows
    fig = Figure(figsize=(7, 2.2 * len(names)))
    for j, name in enumerate(names):
        ax = fig.add_subplot(len(names), 1, j + 1)
        for phase, style in (
            (1, dict(color="tab:red", label="Phase 1")),
            (3, dict(color="tab:green", marker="D", label="Phase 3")),
        ):
            sel = ok & (archive.phase[rows] == phase)
            ax.scatter(np.flatnonzero(sel) + 1, F[sel, j], s=10, **style)
        _log_if_wide(ax, F[ok, j])
        ax.set_ylabel(name)
        ax.legend(loc="upper right", fontsize=8)
    ax.set_xlabel("real design number")
    return fig


def _fig_sensitivity(d: _Designs, out: Path):
    """Fig. 5: sensitivity (normalised influence = 1 - Student-t significance)."""
    from matplotlib.figure import Figure

    names, space = d.config.objectives, d.config.space
    table = read_json(out / "sensitivity.json")
    fig = Figure(figsize=(4 * len(names), 4))
    for j, name in enumerate(names):
        ax = fig.add_subplot(1, len(names), j + 1)
        share = np.array([table[name][p]["influence_normalised"] for p in space.names])
        if share.sum() > 0:
            ax.pie(share, labels=space.names, autopct="%1.1f%%", startangle=90)
        ax.set_title(f"influence on {name}")
    return fig


def _fig_pareto(d: _Designs, virtual, best):
    """Fig. 6: Pareto plane of the first two objectives."""
    from matplotlib.figure import Figure

    ok, F = d.ok, d.F
    a, b = d.config.objectives[0], d.config.objectives[1]
    fig = Figure(figsize=(6, 5))
    ax = fig.add_subplot()
    ax.scatter(
        virtual["virtual_F"][:, 0],
        virtual["virtual_F"][:, 1],
        s=2,
        color="tab:blue",
        alpha=0.3,
        label="virtual (Kriging)",
    )
    ax.scatter(F[ok, 0], F[ok, 1], s=25, marker="s", facecolors="none", edgecolors="tab:red", label="real")
    if best is not None:
        ax.scatter(
            best["virtual"][a], best["virtual"][b], s=80, marker="D", color="tab:pink", label="best (Kriging)"
        )
        ax.scatter(
            best["real"][a],
            best["real"][b],
            s=120,
            facecolors="none",
            edgecolors="tab:green",
            lw=2,
            label="best (real)",
        )
    _log_if_wide(ax, F[ok, 0], "x")
    _log_if_wide(ax, F[ok, 1], "y")
    ax.set(xlabel=a, ylabel=b)
    ax.legend(fontsize=8)
    return fig


def _fig_bubble(d: _Designs, virtual):
    """Fig. 8: training designs as bubbles sized and coloured by the resolution parameter."""
    from matplotlib.figure import Figure

    config, space, archive, rows, X, F = d.config, d.config.space, d.archive, d.rows, d.X, d.F
    a, b = config.objectives[0], config.objectives[1]
    key_row = {k: i for i, k in enumerate(archive.key[r] for r in rows)}
    train = np.array([key_row[k] for k in virtual["training_keys"] if k in key_row], dtype=int)
    res = space.names.index(config.resolution_parameter)
    fig = Figure(figsize=(6, 5))
    ax = fig.add_subplot()
    r = X[train, res]
    size = 20 + 300 * (r - space.lower[res]) / (space.upper[res] - space.lower[res])
    points = ax.scatter(F[train, 0], F[train, 1], s=size, c=r, cmap="viridis", alpha=0.6, edgecolors="k")
    fig.colorbar(points, ax=ax, label=config.resolution_parameter)
    ax.set(xlabel=a, ylabel=b, title=f"surrogate training designs by {config.resolution_parameter}")
    return fig


def _fig_cost(d: _Designs):
    """Fig. 9: cost (the cost_key result, e.g. wall time or particle-steps) against resolution, errors against cost."""
    from matplotlib.figure import Figure

    config, space, archive, rows, ok, X, F = d.config, d.config.space, d.archive, d.rows, d.ok, d.X, d.F
    names = config.objectives
    cost = np.array([float(archive.info[r].get(config.cost_key, archive.wall_time_s[r])) for r in rows])
    res = space.names.index(config.resolution_parameter)
    errors = [j for j, name in enumerate(names) if name != "cost"]
    fig = Figure(figsize=(5 * (1 + len(errors)), 4))
    ax = fig.add_subplot(1, 1 + len(errors), 1)
    points = ax.scatter(X[ok, res], cost[ok], s=12, c=F[ok, errors[0]] if errors else "tab:blue", cmap="plasma")
    if errors:
        fig.colorbar(points, ax=ax, label=names[errors[0]])
    _log_if_wide(ax, cost[ok], "y")
    ax.set(xlabel=config.resolution_parameter, ylabel=f"{config.cost_key} per run", title="cost against resolution")
    for k, j in enumerate(errors):
        ax = fig.add_subplot(1, 1 + len(errors), k + 2)
        ax.scatter(cost[ok], F[ok, j], s=12, color="tab:gray", label="real designs")
        trade = np.column_stack([cost[ok], F[ok, j]])
        front = NonDominatedSorting().do(trade, only_non_dominated_front=True)
        front = front[np.argsort(trade[front, 0])]
        ax.step(trade[front, 0], trade[front, 1], where="post", color="tab:red", label="speed-error front")
        _log_if_wide(ax, cost[ok], "x")
        _log_if_wide(ax, F[ok, j], "y")
        ax.set(xlabel=f"{config.cost_key} per run", ylabel=names[j], title=f"{names[j]} against cost")
        ax.legend(fontsize=8)
    return fig


def _log_if_wide(ax, values: np.ndarray, axis: str = "y") -> None:
    """Log scale when positive values span more than two decades, else compact tick labels."""
    values = values[np.isfinite(values)]
    if values.size and values.min() > 0 and values.max() / values.min() > 100:
        (ax.set_yscale if axis == "y" else ax.set_xscale)("log")
    else:
        ax.ticklabel_format(axis=axis, style="sci", scilimits=(-3, 4))
