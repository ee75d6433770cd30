"""The flume with `wave.theory: irregular`: the gauges against the JONSWAP sea the piston was driven to make
(sphwarp.waves.irregular: N linear components, first-order Biesel piston, half-cosine ramp over
`wave.ramp_periods` peak periods; with `wave.generation: madsen2` the second-order paddle correction of every pair
of components, and the target then adds the bound second-order waves, sphwarp.waves.irregular_second_order).

Window at a gauge x: from t0(x) = t_r + x / c_g(T_p) + T_p (the ramp over, the energy at the peak frequency
arrived) to t1(x) = tmax with a damping zone (`flume.damping`), else to min(tmax, (2 x_toe - x) / max_i c_g,i),
before the fastest component's reflection from the beach is back. The gauge series is interpolated onto the
multiples of `gauges.interval` (when the gauges sampled) and, over the window:

  Hm0, Tp            measured: 4 sqrt(m0) (m0 the variance) and the period of the Welch spectrum's peak
                     (pieces of at least 8 T_p, half overlapping; `sphwarp.waves.spectral_wave_parameters`);
  Hm0_target, Tp_target   the same of the linear target at x over the same window (what the record of this length
                     should read), and the spectrum's nominal Hm0 (wave.H) and Tp (wave.T);
  Hm0_error          Hm0 / wave.H - 1;  Hm0_error_window: Hm0 / Hm0_target - 1;  Tp_error: Tp / wave.T - 1;
  rms_error          RMS_t(eta_SPH - eta_target) / wave.H (phase-resolved; `F_T` of the summary is the one at x_bar).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...geometry.flume import irregular_gamma, irregular_of, irregular_second_order_of
from ...waves import bound_elevation, irregular_elevation, spectral_wave_parameters, wavelength
from ...waves.irregular_second_order import WARN_COMPONENTS
from .target_metrics import target_metrics
from .windows import Windows

if TYPE_CHECKING:
    from .case import FlumeCase

MIN_PIECE_PERIODS = 8.0  # shortest Welch piece, in peak periods


class IrregularTarget:
    """The irregular sea of a flume case: target, windows, metrics, validate rows."""

    name = "irregular"

    def __init__(self, case: FlumeCase):
        self.case = case
        self.components = irregular_of(case.cfg)
        self.pairs = irregular_second_order_of(case.cfg, self.components)  # None: first order
        self.Tp = case.layout.period
        self.ramp_time = case.cfg.wave.ramp_periods * self.Tp
        self.length = float(wavelength(self.Tp, case.d, case.g))
        self.speed = case.cg  # group velocity at Tp

    def elevation(self, x, t):
        """Target eta [m] at x [m] and t [s]: one of them may be an array (loops over x); the linear sea, plus its
        bound second-order waves with generation madsen2."""
        x_arr = np.asarray(x, dtype=float)
        if x_arr.ndim == 0:
            return self._elevation(float(x_arr), t).reshape(np.shape(t))
        return np.array([self._elevation(xi, t)[0] for xi in x_arr])

    def _elevation(self, x, t):
        eta = irregular_elevation(x, t, self.components, self.ramp_time)
        if self.pairs is not None:
            eta = eta + bound_elevation(x, t, self.components, self.pairs, self.ramp_time)
        return eta

    def t_window(self, x) -> tuple[float, float]:
        c = self.case
        t0 = self.ramp_time + x / self.speed + self.Tp
        t1 = c.cfg.tmax
        if c.cfg.flume.damping is None:
            t1 = min(t1, (2.0 * c.layout.x_toe - x) / float(np.max(self.components.group_velocity)))
        return float(t0), float(t1)

    def windows(self) -> Windows:
        cfg, o = self.case.cfg, self.case.cfg.objectives
        x_bar = o.x_bar if o.x_bar is not None else cfg.flume.length / 3.0
        t0, t1 = o.t_window if o.t_window is not None else self.t_window(x_bar)
        x0, x1 = o.x_window if o.x_window is not None else (min(self.length, 2.0 * self.case.d), self.case.layout.x_toe)
        t_bar = o.t_bar if o.t_bar is not None else cfg.tmax
        return Windows(float(x_bar), float(t0), float(t1), float(t_bar), float(x0), float(x1))

    def wave_info(self) -> dict:
        c, comp, w = self.case, self.components, self.case.cfg.wave
        return {"theory": "irregular", "H": w.H, "Hm0": w.H, "T": self.Tp, "Tp": self.Tp, "d": c.d,
                "still_water_level": c.layout.fill_depth, "L": self.length, "spectrum": w.spectrum,
                "gamma": irregular_gamma(c.cfg), "components": len(comp.f), "f_min": float(comp.f[0]),
                "f_max": float(comp.f[-1]), "df": comp.df, "repeat_period": 2.0 / comp.df, "seed": w.seed,
                "generation": w.generation, "c_g": self.speed, "stroke": c.layout.stroke,
                "H_over_dp": w.H / c.cfg.dp}

    def validate_rows(self) -> list[tuple[str, str]]:
        wi, win, tmax = self.wave_info(), self.case.windows, self.case.cfg.tmax
        kd = 2.0 * np.pi / wi["L"] * wi["d"]
        rows = [("wave", f"irregular {wi['spectrum']} (gamma {wi['gamma']:g}), Hm0 {wi['Hm0']} m, Tp {wi['Tp']:.4g} s, "
                         f"Lp {wi['L']:.4g} m, kp d {kd:.3g}, d {wi['d']} m, Hm0/dp {wi['H_over_dp']:.3g}"),
                ("components", f"{wi['components']} from {wi['f_min']:.4g} to {wi['f_max']:.4g} Hz, df {wi['df']:.4g} "
                               f"Hz, seed {wi['seed']}, the sea repeats after {wi['repeat_period']:.4g} s"),
                ("piston", f"{self._piston_law()}, largest excursion {0.5 * wi['stroke']:.4g} m over "
                           f"the run, group velocity at Tp {wi['c_g']:.4g} m/s"),
                ("F_T window", f"x_bar {win.x_bar:.3g} m, t in [{win.t0:.3g}, {win.t1:.3g}] s")]
        if win.t1 - win.t0 < MIN_PIECE_PERIODS * wi["Tp"]:
            rows.append(("warning", f"the window at x_bar holds {(win.t1 - win.t0) / wi['Tp']:.1f} peak periods: "
                                    f"Hm0 and Tp need many (a spectrum at least {MIN_PIECE_PERIODS:g}); raise tmax "
                                    "(with flume.damping, or a longer flume, against the beach's reflection)"))
        if wi["Hm0"] / wi["L"] > 0.04 and self.pairs is None:
            rows.append(("warning", f"steepness Hm0/Lp = {wi['Hm0'] / wi['L']:.3g}: first-order generation leaves "
                                    "spurious long and second-order free waves at this steepness (wave.generation: "
                                    "madsen2 corrects them to second order)"))
        ursell = wi["Hm0"] * wi["L"] ** 2 / wi["d"] ** 3
        if self.pairs is not None and ursell > 8.0 * np.pi**2 / 3.0:
            rows.append(("warning", f"Ursell number Hm0 Lp^2 / d^3 = {ursell:.3g} exceeds 8 pi^2 / 3 = 26.3: "
                                    "second-order generation (Madsen 1971) does not hold for so long a sea in this "
                                    "depth; give a shorter Tp or deeper water"))
        if self.pairs is not None and wi["components"] > WARN_COMPONENTS:
            rows.append(("warning", f"second-order generation of {wi['components']} components: O(N^2) set-up "
                                    "(N x N pair matrices once) and O(N^2) per sample of each gauge's target"))
        if tmax > wi["repeat_period"]:
            rows.append(("warning", f"tmax {tmax:g} s exceeds the repeat period {wi['repeat_period']:.4g} s of "
                                    f"the {wi['components']} components; raise wave.components"))
        return rows

    def _piston_law(self) -> str:
        if self.pairs is None:
            return "first order (Biesel per component)"
        return (f"second order (Biesel per component and Madsen's paddle condition per pair: "
                f"{len(self.pairs.sum_omega)} sum and {len(self.pairs.difference_omega)} difference frequencies)")

    def window_series(self, x, t, eta, out: dict):
        """(grid, SPH, target) over the window at x [m]: the gauge series (t [s], eta [m]) interpolated onto the
        multiples of gauges.interval in it and the target there; or `out` with a `reason` when the run did not
        sample the window."""
        dt = self.case.cfg.gauges.interval
        t, eta = np.asarray(t, dtype=float), np.asarray(eta, dtype=float)
        t0, t1 = out["window"]
        ok = np.isfinite(eta)
        grid = dt * np.arange(np.ceil(t0 / dt - 1e-9), np.floor(t1 / dt + 1e-9) + 1)  # the gauges' times
        if len(grid) < 8 or ok.sum() < 2 or t[ok][-1] < t1 - 1.5 * dt or t[ok][0] > t0 + 1.5 * dt:
            return {**out, "reason": f"the run did not sample the window [{t0:.3g}, {t1:.3g}] s at x = {x:.3g} m "
                                     "(raise tmax; with flume.damping it ends at tmax)"}
        return grid, np.interp(grid, t[ok], eta[ok]), self.elevation(x, grid)

    def gauge_metrics(self, x, t, eta) -> dict:
        """The metrics of the module docstring for one gauge series (t [s], eta [m]) at x [m]."""
        w, dt = self.case.cfg.wave, self.case.cfg.gauges.interval
        t0, t1 = self.t_window(x)
        out = {"x": float(x), "window": [t0, t1], "Hm0": None, "Tp": None, "rms_error": None}
        series = self.window_series(x, t, eta, out)
        if isinstance(series, dict):
            return series
        grid, sph, target = series
        segments = max(1, int(2.0 * (t1 - t0) / (MIN_PIECE_PERIODS * self.Tp)) - 1)
        meas, want = spectral_wave_parameters(sph, dt, segments), spectral_wave_parameters(target, dt, segments)
        return {**out, "Hm0": meas["Hm0"], "Tp": meas["Tp"], "Hm0_target": want["Hm0"], "Tp_target": want["Tp"],
                "Hm0_error": meas["Hm0"] / w.H - 1.0, "Hm0_error_window": meas["Hm0"] / want["Hm0"] - 1.0,
                "Tp_error": meas["Tp"] / self.Tp - 1.0, "spectrum_df": meas["df"],
                "rms_error": float(np.sqrt(np.mean((sph - target) ** 2)) / w.H), "samples": len(grid)}

    def metrics(self) -> dict:
        return target_metrics(self)

