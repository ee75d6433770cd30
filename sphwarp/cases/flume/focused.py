"""The flume with `wave.theory: focused`: the gauges against the NewWave group the piston was driven to make
(sphwarp.waves.focused: the irregular sea's components with amplitudes A S(f_i) / sum S and the phases that focus
them at (focus_x, focus_t); first-order Biesel piston, or with `wave.generation: madsen2` the second-order paddle
correction and the bound second-order waves in the target, as for an irregular sea).

Window at a gauge x: the group passes at t_c(x) = focus_t + (x - focus_x) / c_g(T_p); the window is
[t_c - 4 T_p, t_c + 4 T_p], cut at the ramp's end, at tmax and (without `flume.damping`) before the group's
fastest component is back from the beach toe x_toe, focus_t + (2 x_toe - focus_x - x) / max_i c_g,i (the paddle
makes the group's components around focus_t - focus_x / c_g,i; a NewWave group has little energy elsewhere).
Over the window, the gauge series interpolated onto the multiples of `gauges.interval`:

  crest, crest_time          the largest elevation and when; crest_target, crest_time_target: the target's
  crest_error                crest / crest_target - 1;  crest_time_lag: crest_time - crest_time_target [s]
  trough, trough_target      the lowest elevation (the deepest trough beside the crest)
  rms_error                  RMS_t(eta_SPH - eta_target) / A (`F_T` of the summary is the one at x_bar, by default
                             focus_x)
"""

from __future__ import annotations

import numpy as np

from ...waves import focus_lead
from .irregular import IrregularTarget
from .windows import Windows

HALF_WINDOW_PERIODS = 4.0  # the window's half length around the group's passage, in peak periods


class FocusedTarget(IrregularTarget):
    """The focused group of a flume case: target, windows, metrics, validate rows."""

    name = "focused"

    def passage(self, x) -> float:
        """t_c(x) [s]: when the group's centre passes x [m] (module docstring)."""
        w = self.case.cfg.wave
        return float(w.focus_t + (float(x) - w.focus_x) / self.speed)

    def t_window(self, x) -> tuple[float, float]:
        c, w = self.case, self.case.cfg.wave
        t_c = self.passage(x)
        t0 = max(t_c - HALF_WINDOW_PERIODS * self.Tp, self.ramp_time)
        t1 = min(t_c + HALF_WINDOW_PERIODS * self.Tp, c.cfg.tmax)
        if c.cfg.flume.damping is None:  # the group's fastest component back from the beach
            fastest = float(np.max(self.components.group_velocity))
            t1 = min(t1, w.focus_t + (2.0 * c.layout.x_toe - w.focus_x - float(x)) / fastest)
        return float(t0), float(t1)

    def windows(self) -> Windows:
        cfg, o = self.case.cfg, self.case.cfg.objectives
        x_bar = o.x_bar if o.x_bar is not None else cfg.wave.focus_x
        t0, t1 = o.t_window if o.t_window is not None else self.t_window(x_bar)
        x0, x1 = o.x_window if o.x_window is not None else (min(self.length, 2.0 * self.case.d), self.case.layout.x_toe)
        t_bar = o.t_bar if o.t_bar is not None else min(cfg.wave.focus_t, cfg.tmax)
        return Windows(float(x_bar), float(t0), float(t1), float(t_bar), float(x0), float(x1))

    def wave_info(self) -> dict:
        info = super().wave_info()
        w = self.case.cfg.wave
        for key in ("Hm0", "seed", "repeat_period"):
            info.pop(key)
        return {**info, "theory": "focused", "A": w.H, "focus_x": w.focus_x, "focus_t": w.focus_t,
                "focus_lead": focus_lead(self.components, w.focus_x, self.ramp_time)}

    def validate_rows(self) -> list[tuple[str, str]]:
        wi, win, tmax = self.wave_info(), self.case.windows, self.case.cfg.tmax
        kd = 2.0 * np.pi / wi["L"] * wi["d"]
        rows = [("wave", f"focused (NewWave) group of a {wi['spectrum']} spectrum (gamma {wi['gamma']:g}), crest A "
                         f"{wi['A']} m at x = {wi['focus_x']:g} m, t = {wi['focus_t']:g} s; Tp {wi['Tp']:.4g} s, "
                         f"Lp {wi['L']:.4g} m, kp d {kd:.3g}, kp A {2.0 * np.pi / wi['L'] * wi['A']:.3g}, "
                         f"d {wi['d']} m, A/dp {wi['H_over_dp']:.3g}"),
                ("components", f"{wi['components']} from {wi['f_min']:.4g} to {wi['f_max']:.4g} Hz, df "
                               f"{wi['df']:.4g} Hz"),
                ("piston", f"{self._piston_law()}, largest excursion {0.5 * wi['stroke']:.4g} m over the run, group "
                           f"velocity at Tp {wi['c_g']:.4g} m/s"),
                ("F_T window", f"x_bar {win.x_bar:.3g} m, t in [{win.t0:.3g}, {win.t1:.3g}] s")]
        if wi["focus_t"] < wi["focus_lead"]:
            rows.append(("warning", f"focus_t {wi['focus_t']:g} s comes before the components that carry 99 % of A "
                                    f"can reach x = {wi['focus_x']:g} m after the ramp ({wi['focus_lead']:.3g} s): "
                                    "the paddle would have had to start them before t = 0, and the crest at the "
                                    f"focus falls short of A; give focus_t >= {wi['focus_lead']:.3g} s"))
        if tmax < self.passage(win.x_bar) + self.Tp:
            rows.append(("warning", f"tmax {tmax:g} s ends before the group has passed x_bar = {win.x_bar:g} m "
                                    f"(at {self.passage(win.x_bar):.3g} s); raise tmax"))
        kA = 2.0 * np.pi / wi["L"] * wi["A"]
        if kA > 0.1 and self.pairs is None:
            rows.append(("warning", f"steepness kp A = {kA:.3g}: first-order generation leaves spurious long and "
                                    "second-order free waves at this steepness, and the focused crest is "
                                    "higher than the linear A (wave.generation: madsen2 corrects both to second "
                                    "order)"))
        return rows

    def gauge_metrics(self, x, t, eta) -> dict:
        """The metrics of the module docstring for one gauge series (t [s], eta [m]) at x [m]."""
        A = self.case.cfg.wave.H
        t0, t1 = self.t_window(x)
        out = {"x": float(x), "window": [t0, t1], "crest": None, "rms_error": None}
        series = self.window_series(x, t, eta, out)
        if isinstance(series, dict):
            return series
        grid, sph, target = series
        i, j = int(np.argmax(sph)), int(np.argmax(target))
        return {**out, "crest": float(sph[i]), "crest_time": float(grid[i]), "crest_target": float(target[j]),
                "crest_time_target": float(grid[j]), "crest_error": float(sph[i] / target[j] - 1.0),
                "crest_time_lag": float(grid[i] - grid[j]), "trough": float(sph.min()),
                "trough_target": float(target.min()),
                "rms_error": float(np.sqrt(np.mean((sph - target) ** 2)) / A), "samples": len(grid)}
