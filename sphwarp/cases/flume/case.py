"""The numerical wave flume as a case (paper §2, §4.3): the generated wave and its theory, the windows of
the objectives, where its gauges stand; the objectives and metrics are in :mod:`.metrics` (with their
definitions), the figures in :mod:`.plots`; the gauges' observers and series are those of every case
(:mod:`sphwarp.cases.gauge_observers`, :mod:`sphwarp.cases.gauge_record`)."""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ...config.loader import load_config
from ...core.derived import derive
from ...io.hdf5 import read_tree
from ...waves import group_velocity, stokes2_elevation, stokes3_elevation, ursell_number, wavelength
from ..base import Case
from ..gauge_observers import GaugeLines, gauge_observers
from ..gauge_record import GaugeRecord
from .focused import FocusedTarget
from .irregular import IrregularTarget
from .metrics import flume_metrics, objective, objective_metrics, probe_metrics, wave_heights
from .plots import plot_flume, plot_target
from .solitary import SolitaryTarget
from .windows import Windows

#: wave.theory -> the target of the waves that are not Stokes waves (their theory, windows, metrics).
TARGETS = {"solitary": SolitaryTarget, "irregular": IrregularTarget, "focused": FocusedTarget}


class FlumeCase(Case):
    plot_name = "flume.png"

    def __init__(self, cfg, derived, scene):
        super().__init__(cfg, derived, scene)
        self.layout = derived.layout  # sphwarp.geometry.flume.FlumeLayout, built once by derive
        w = cfg.wave
        self.H, self.T, self.d = w.H, self.layout.period, cfg.flume.depth
        self.g = derived.g
        self.L = float(wavelength(self.T, self.d, self.g))
        self.k_linear = 2.0 * math.pi / self.L
        self.cg = float(group_velocity(self.T, self.d, self.g))
        # solitary / irregular / focused waves: their own theory, windows and metrics; None for a Stokes wave
        self.target = TARGETS[w.theory](self) if w.theory in TARGETS else None
        self.windows = self._windows() if self.target is None else self.target.windows()
        self.record = GaugeRecord()  # the gauges' positions and series (what the observers append to)

    @classmethod
    def from_run(cls, run_dir) -> FlumeCase:
        """The case of a finished run, its gauge series read back from `run_dir`/run.h5: `metrics()` and
        `plot()` then recompute the objectives and the figure with the current code (e.g. `by_theory` for a
        run made before it existed; benchmarks/flume_rescore.py)."""
        tree = read_tree(Path(run_dir) / "run.h5")
        raw = tree.attrs["config"]
        cfg = load_config(json.loads(raw) if isinstance(raw, (str, bytes)) else dict(raw))
        case = cls(cfg, derive(cfg), None)
        case.record = GaugeRecord.from_tree(tree)
        return case

    def state_dict(self) -> dict:
        return self.record.state_dict()

    def load_state_dict(self, d: dict) -> None:
        self.record.load_state_dict(d)  # in place: the observers hold this record

    # ------------------------------------------------------------------------------------------
    def theory(self, x, t, order=None, shift=0.0):
        """Stokes elevation of the generated wave at x [m], t [s] (broadcast); `order` 2 or 3 overrides the
        config's `wave.theory`; `shift` [rad] is added to the phase (theta = k x - omega t - wave.phase + shift).
        A solitary wave or an irregular sea: its target elevation (`order` and `shift` unused)."""
        if self.target is not None:
            return self.target.elevation(x, t)
        w = self.cfg.wave
        order = order or self.order
        f = stokes3_elevation if order == 3 else stokes2_elevation
        return f(x, t, self.H, self.T, self.d, phase=shift - w.phase, g=self.g)

    @property
    def order(self) -> int:
        """Stokes order of the config's `wave.theory`."""
        return 3 if self.cfg.wave.theory == "stokes3" else 2

    def t_dev(self, x):
        return self.cfg.wave.ramp_periods * self.T + np.asarray(x) / self.cg + 2.0 * self.T

    def t_ref(self, x):
        return (2.0 * self.layout.x_toe - np.asarray(x)) / self.cg

    def _windows(self) -> Windows:
        o, tmax = self.cfg.objectives, self.cfg.tmax
        x_bar = o.x_bar if o.x_bar is not None else self.cfg.flume.length / 3.0
        t0, t1 = o.t_window if o.t_window is not None else (float(self.t_dev(x_bar)),
                                                             float(min(self.t_ref(x_bar), tmax)))
        x0 = o.x_window[0] if o.x_window is not None else min(self.L, 2.0 * self.d)
        t_r = self.cfg.wave.ramp_periods * self.T
        if o.t_bar is not None:
            t_bar = o.t_bar
        else:
            t_bar = min(0.5 * (2.0 * self.layout.x_toe / self.cg + t_r + 2.0 * self.T), tmax)
        if o.x_window is not None:
            x1 = o.x_window[1]
        else:
            x1 = min(self.cg * (t_bar - t_r - 2.0 * self.T), 2.0 * self.layout.x_toe - self.cg * t_bar,
                     self.layout.x_toe - 0.5 * self.L)
        return Windows(float(x_bar), float(t0), float(t1), float(t_bar), float(x0), float(x1))

    # ------------------------------------------------------------------------------------------
    def observers(self, solver, h5):
        # eta is measured from the particles' still-water level (whole layers of dp), not from the config's d:
        # where dp does not divide d the fluid stands up to one dp lower, which would read as a mean offset
        g, dp, H, d = self.cfg.gauges, self.cfg.dp, self.H, self.layout.fill_depth
        lines = GaugeLines(datum=d, z_lo=max(d - 2.5 * H - 2.0 * dp, 2.0 * self.derived.h), z_hi=d + 2.5 * H + 2.0 * dp)
        rec = self.record
        rec.point_names = [p.name for p in g.points]
        rec.point_x = [p.x for p in g.points]
        y_c = self.layout.centre_y  # 3D: gauges and probes without a y, the profile and height lines on the centre line
        rec.point_y = [p.y if p.y is not None else y_c for p in g.points] if self.cfg.dim == 3 else []
        if not any(abs(x - self.windows.x_bar) < 1e-9 for x in rec.point_x):
            rec.point_names.append("x_bar")
            rec.point_x.append(self.windows.x_bar)
            if self.cfg.dim == 3:
                rec.point_y.append(y_c)
        if g.height_spacing:
            rec.height_x = np.arange(g.height_spacing, self.layout.x_toe + 1e-9, g.height_spacing)
        rec.profile_x = self.profile_positions()
        rec.line_y = (g.profile.y if g.profile.y is not None else y_c) if self.cfg.dim == 3 else 0.0
        rec.probe_at = {p.name: (p.x, p.z) if self.cfg.dim == 2 else (p.x, p.y if p.y is not None else y_c, p.z)
                        for p in g.probes}
        obs = gauge_observers(self.cfg, solver, h5, rec, lines, [*g.profile.times, self.windows.t_bar])
        if self.cfg.flume.absorption is not None:  # the absorbing piston's correction (first: before the gauges)
            from .absorption import PaddleAbsorption

            obs.insert(0, PaddleAbsorption(self, solver, h5, lines))
        if h5 is not None:  # the wave and the windows the objectives use
            h5.set_attrs("/", {"wave": self.wave_info(), "windows": asdict(self.windows)})
        return obs

    def profile_positions(self) -> np.ndarray:
        """x [m] of the profile gauges (`gauges.profile`; default every 2 dp from min(x0, L) to the beach toe)."""
        pr = self.cfg.gauges.profile
        x_min = pr.x_min if pr.x_min is not None else min(self.windows.x0, self.L)
        x_max = pr.x_max if pr.x_max is not None else self.layout.x_toe
        return np.arange(x_min, x_max + 1e-9, pr.spacing or 2.0 * self.cfg.dp)

    def gauge_positions(self) -> list[float]:
        """x [m] of the point gauges, the F_T gauge at x_bar among them (as `observers` places them)."""
        xs = [p.x for p in self.cfg.gauges.points]
        return xs + ([] if any(abs(x - self.windows.x_bar) < 1e-9 for x in xs) else [self.windows.x_bar])

    def wave_info(self) -> dict:
        if self.target is not None:
            return self.target.wave_info()
        w = self.cfg.wave
        return {"H": self.H, "T": self.T, "d": self.d, "still_water_level": self.layout.fill_depth, "L": self.L,
                "order": self.order,
                "generation": w.generation, "c_g": self.cg, "stroke": self.layout.stroke,
                "wavemaker": self.cfg.flume.wavemaker,  # piston, or flap: stroke at the still-water level
                "ursell": float(ursell_number(self.H, self.L, self.d)), "H_over_dp": self.H / self.cfg.dp}

    # ------------------------------------------------------------------------------------------
    def f_t(self, order=None, normaliser=None, phase=None):
        """(F_T, None), or (None, why) when the run sampled less than a period of the window; `order` (2, 3),
        `normaliser` (NORMALISERS) and `phase` (PHASES) override the config's `wave.theory` and `objectives`."""
        return objective(self, "T", order, normaliser, phase)

    def f_s(self, order=None, normaliser=None, phase=None):
        """(F_S, None), or (None, why) when the profile at t_bar is missing or its window is shorter than a
        wavelength; overrides as in :meth:`f_t`."""
        return objective(self, "S", order, normaliser, phase)

    def objective_metrics(self) -> dict:
        """F_S and F_T under every convention against both Stokes orders (`metrics.objective_metrics`)."""
        return objective_metrics(self)

    def wave_heights(self) -> np.ndarray:
        """H(x) at the height gauges (NaN where the developed, reflection-free window is empty)."""
        return wave_heights(self)

    def probe_metrics(self, name: str) -> dict:
        """A probe against the Stokes 2 orbital velocity over its developed, reflection-free window."""
        return probe_metrics(self, name)

    def metrics(self) -> dict:
        return flume_metrics(self) if self.target is None else self.target.metrics()

    def plot(self, out_dir: Path, diagnostics, metrics) -> Path:
        return plot_flume(self, out_dir, metrics) if self.target is None else plot_target(self, out_dir, metrics)
