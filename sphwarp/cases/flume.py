"""The numerical wave flume (paper §2, §4.3): gauges, F_S / F_T against Stokes theory, and the plots.

Objectives (paper Eq. 23–24). The paper prints F = (1/eta_bar) sqrt(sum_i (eta_i^SPH - eta_i)^2), calls it
"the root mean square of the relative errors" and fixes neither eta_bar nor the windows. Read literally (no
1/n) F grows with the number of samples, sqrt(n) ~ 20-25 here, so the mean of the text is meant. Here

    F_T = RMS_t(eta_SPH(x_bar, t) - eta(x_bar, t)) / eta_bar,   t in [t0, t1]
    F_S = RMS_x(eta_SPH(x, t_bar) - eta(x, t_bar)) / eta_bar,   x in [x0, x1]

with eta the Stokes theory (2nd order, Eq. 1, or 3rd order) of the generated wave, and two choices
(`objectives.normaliser`, `objectives.phase`; sphwarp.waves.error):
  normaliser  rms:       eta_bar = RMS of eta over the window (0.35 H for this wave): 1 for still water,
                         2 for a wave in antiphase, sqrt 2 a quarter period off;
              height:    eta_bar = H;   amplitude: eta_bar = H / 2;
  phase       piston:    eta in phase with the piston (X = S/2 sin(omega t + delta) radiates
                         eta = H/2 cos(kx - omega t - delta)): amplitude and phase errors count together;
              fitted:    eta(theta + s) with theta = kx - omega t - delta and s the least-squares phase of the
                         window (`fitted_phase_shift`: the first-harmonic phase difference picks the branch, then
                         s minimises the squared error of the whole wave): a constant phase lag does not count, a
                         wavelength error across the F_S window still does (the fit can only centre its drift).
The default, rms/piston, is the measure of every result since the first runs (RESULTS.md, calibration
archives); for one wave and window the rms and height normalisers differ by the constant RMS(eta)/H, so a
calibration ranks its designs the same under both. Every run reports all six combinations against both
orders (`metrics.by_convention`) and the paper's as F_S_paper / F_T_paper.

**The paper's convention is height/piston** (`PAPER_CONVENTION`). Eq. 23–24 compare eta^SPH and eta at the same
(x, t), with no fit described: the piston phase. A wave that is exactly third-order Stokes (which sphwarp's Wendland wave
of this steepness comes close to: its fitted k, 3.087–3.099 1/m at H/dp 4–10, is Fenton's closed-flume 3.088,
not Eq. 1's pi) scored against Eq. 1 over the default windows of configs/flume/stokes2_paper.yaml (H 0.1 m,
L 2 m, d 1.2 m; F_S at t_bar 19.1 s over x in [2.0, 13.0] m, F_T at x_bar 5 m over t in [10.1, 20] s) gives
                       F_S     F_T
    rms/piston        0.429   0.267
    amplitude/piston  0.303   0.191
    height/piston     0.152   0.095
    rms/fitted        0.173   0.013   (height/fitted 0.061 / 0.0045)
(tests/test_objectives.py computes these independently). The paper's results, F_S 0.184–0.211 and F_T
0.095–0.127 (Table 2), lie below the rms and amplitude floors, which a perfect wave could not beat, and just
above height's, as an SPH wave close to the third-order one would score. The paper's F_S / F_T ratio,
1.7–1.9, is near the perfect wave's under the piston phase (1.6: a phase drift that grows along the profile),
not under the fitted phase (14), which leaves F_T almost nothing to measure. (The paper's Phase 2 Kriging
prediction, F_T 0.0951, sits on the height/piston floor.)
The paper's windows are not stated, so these floors are for sphwarp's windows; the argument only needs them
to be of the same kind (several periods at x/L = 1/3, a profile over several wavelengths).

Default windows, from the group velocity c_g of the wave (the front of the wave train travels at c_g
after the start-up ramp t_r; the beach toe x_toe reflects):
  developed waves at x from  t_dev(x) = t_r + x / c_g + 2 T;
  reflections back at x from t_ref(x) = (2 x_toe - x) / c_g;
  F_T: x_bar = flume length / 3 (the paper's x/L = 1/3), [t0, t1] = [t_dev(x_bar), min(t_ref(x_bar), tmax)];
  F_S: x0 = min(L, 2 d) from the piston (the evanescent modes of the paddle die out within about a depth),
       t_bar the time that makes [x0, x1] widest, x1 = min(c_g (t_bar - t_r - 2T), 2 x_toe - c_g t_bar, x_toe - L/2).
Every default can be set in the config (`objectives`).

The wave height along the flume comes from gauges every `gauges.height_spacing` m: H(x) = max - min
of eta over [t_dev(x), min(t_ref(x), tmax)].

Velocity probes (`gauges.probes`, `sphwarp.gauges.probe`) at (x, z) are compared over the same developed,
reflection-free window [t_dev(x), min(t_ref(x), tmax)] (or `objectives.t_window` when set) with the
second-order orbital velocity
(`sphwarp.waves.stokes2_velocity`, z from the particles' still-water level): the relative RMS of u and of
w (as F_T), the ratio of the crest-to-trough ranges, and the mean u against a closed flume's return current;
the mean pressure against hydrostatics, its fluctuation against linear theory rho g eta cosh k(z+d) / cosh kd.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..observers import Observer, next_multiple
from ..waves import (
    NORMALISERS,
    PHASES,
    fitted_phase_shift,
    group_velocity,
    relative_rms,
    rms,
    stokes2_elevation,
    stokes2_velocity,
    stokes3_elevation,
    stokes_return_current,
    ursell_number,
    wave_normaliser,
    wavelength,
)
from .base import Case

#: (objectives.normaliser, objectives.phase) of the paper's Eq. 23-24 as its Table 2 reads (module docstring).
PAPER_CONVENTION = ("height", "piston")


@dataclass(frozen=True)
class Windows:
    x_bar: float
    t0: float
    t1: float
    t_bar: float
    x0: float
    x1: float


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
        self.windows = self._windows()
        self.point_names: list[str] = []
        self.point_x: list[float] = []
        self.series: dict[str, tuple[list, list]] = {}
        self.height_x = np.zeros(0)
        self.height_rows: tuple[list, list] = ([], [])
        self.profiles: list[tuple[float, np.ndarray]] = []
        self.profile_x = np.zeros(0)
        # velocity probes: name -> (x, z) and the rows (time, velocity, pressure, coverage)
        self.probe_at: dict[str, tuple[float, float]] = {}
        self.probe_rows: dict[str, tuple[list, list, list, list]] = {}

    @classmethod
    def from_run(cls, run_dir) -> "FlumeCase":
        """The case of a finished run, its gauge series read back from `run_dir`/run.h5: `metrics()` and
        `plot()` then recompute the objectives and the figure with the current code (e.g. `by_theory` for a
        run made before it existed; benchmarks/flume_rescore.py)."""
        import json

        import h5py

        from ..core.derived import derive
        from ..config.loader import load_config

        with h5py.File(Path(run_dir) / "run.h5", "r") as f:
            raw = f.attrs["config"]
            cfg = load_config(json.loads(raw) if isinstance(raw, (str, bytes)) else dict(raw))
            case = cls(cfg, derive(cfg), None)
            gauges = f.get("gauges", {})
            case.point_names = list(gauges)
            case.point_x = [float(gauges[n].attrs["x"]) for n in case.point_names]
            case.series = {n: (list(gauges[n]["time"][()]), list(gauges[n]["elevation"][()])) for n in case.point_names}
            if "height_gauges" in f:
                h = f["height_gauges"]
                case.height_x = h["x"][()]
                case.height_rows = (list(h["time"][()]), list(h["elevation"][()]))
            if "profiles" in f:
                pr = f["profiles"]
                case.profile_x = pr["x"][()]
                if "time" in pr:
                    case.profiles = [(float(t), e) for t, e in zip(pr["time"][()], pr["elevation"][()])]
            for name, g in f.get("probes", {}).items():
                case.probe_at[name] = (float(g.attrs["x"]), float(g.attrs["z"]))
                case.probe_rows[name] = tuple(list(g[k][()]) for k in ("time", "velocity", "pressure", "coverage"))
        return case

    def state_dict(self) -> dict:
        return {"series": self.series, "height_rows": self.height_rows, "profiles": self.profiles,
                "probe_rows": self.probe_rows}

    def load_state_dict(self, d: dict) -> None:
        self.series = {k: (list(t), list(e)) for k, (t, e) in d["series"].items()}
        self.height_rows = (list(d["height_rows"][0]), list(d["height_rows"][1]))
        self.profiles = list(d["profiles"])
        self.probe_rows = {k: tuple(list(c) for c in rows) for k, rows in d["probe_rows"].items()}

    # ------------------------------------------------------------------------------------------
    def theory(self, x, t, order=None, shift=0.0):
        """Stokes elevation of the generated wave at x [m], t [s] (broadcast); `order` 2 or 3 overrides the
        config's `wave.theory`; `shift` [rad] is added to the phase (theta = k x - omega t - wave.phase + shift)."""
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
        t0, t1 = o.t_window if o.t_window is not None else (float(self.t_dev(x_bar)), float(min(self.t_ref(x_bar), tmax)))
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
        from ..gauges.swl import SurfaceGauges

        # eta is measured from the particles' still-water level (whole layers of dp), not from the config's d:
        # where dp does not divide d the fluid stands up to one dp lower, which would read as a mean offset
        g, dp, H, d = self.cfg.gauges, self.cfg.dp, self.H, self.layout.fill_depth
        z_lo = max(d - 2.5 * H - 2.0 * dp, 2.0 * self.derived.h)
        z_hi = d + 2.5 * H + 2.0 * dp

        def lines(x):
            return SurfaceGauges(solver, x, d, z_lo, z_hi, g.dz_factor * dp, g.mass_threshold, method=g.method)

        self.point_names = [p.name for p in g.points]
        self.point_x = [p.x for p in g.points]
        if not any(abs(x - self.windows.x_bar) < 1e-9 for x in self.point_x):
            self.point_names.append("x_bar")
            self.point_x.append(self.windows.x_bar)
        obs: list[Observer] = [_PointGauges(self, lines(self.point_x), g.interval, h5)]
        if g.height_spacing:
            self.height_x = np.arange(g.height_spacing, self.layout.x_toe + 1e-9, g.height_spacing)
            obs.append(_HeightGauges(self, lines(self.height_x), g.interval, h5))
        pr = g.profile
        self.profile_x = self.profile_positions()
        times = sorted(set(pr.times) | {self.windows.t_bar})
        obs.append(_Profiles(self, lines(self.profile_x), [t for t in times if t <= self.cfg.tmax + 1e-9], h5))
        if g.probes:
            from ..gauges.probe import VelocityProbes

            self.probe_at = {p.name: (p.x, p.z) for p in g.probes}
            obs.append(_Probes(self, VelocityProbes(solver, [(p.x, p.z) for p in g.probes]), g.interval, h5))
        if h5 is not None:
            for name, x in zip(self.point_names, self.point_x):
                h5.set_attrs(f"gauges/{name}", {"x": x})
            for name, (x, z) in self.probe_at.items():
                h5.set_attrs(f"probes/{name}", {"x": x, "z": z})
            h5.write_dataset("profiles/x", self.profile_x)
            if len(self.height_x):
                h5.write_dataset("height_gauges/x", self.height_x)
            h5.set_attrs("/", {"wave": self.wave_info(), "windows": asdict(self.windows)})
        return obs

    def profile_positions(self) -> np.ndarray:
        """x [m] of the profile gauges (`gauges.profile`; default every 2 dp from min(x0, L) to the beach toe)."""
        pr = self.cfg.gauges.profile
        x_min = pr.x_min if pr.x_min is not None else min(self.windows.x0, self.L)
        x_max = pr.x_max if pr.x_max is not None else self.layout.x_toe
        return np.arange(x_min, x_max + 1e-9, pr.spacing or 2.0 * self.cfg.dp)

    def wave_info(self) -> dict:
        w = self.cfg.wave
        return {"H": self.H, "T": self.T, "d": self.d, "still_water_level": self.layout.fill_depth, "L": self.L,
                "order": self.order,
                "generation": w.generation, "c_g": self.cg, "stroke": self.layout.stroke,
                "ursell": float(ursell_number(self.H, self.L, self.d)), "H_over_dp": self.H / self.cfg.dp}

    # ------------------------------------------------------------------------------------------
    def f_t(self, order=None, normaliser=None, phase=None):
        """(F_T, None), or (None, why) when the run sampled less than a period of the window; `order` (2, 3),
        `normaliser` (NORMALISERS) and `phase` (PHASES) override the config's `wave.theory` and `objectives`."""
        return self._objective("T", order, normaliser, phase)

    def f_s(self, order=None, normaliser=None, phase=None):
        """(F_S, None), or (None, why) when the profile at t_bar is missing or its window is shorter than a
        wavelength; overrides as in :meth:`f_t`."""
        return self._objective("S", order, normaliser, phase)

    def _objective(self, which, order, normaliser, phase):
        o = self.cfg.objectives
        scores, why = self._scores(which, order, phase or o.phase)
        return (None, why) if scores is None else (scores[normaliser or o.normaliser], None)

    def _window_samples(self, which):
        """The samples of an objective's window: ((x, t, eta_SPH), None) with x, t broadcasting against eta, or
        (None, why)."""
        w = self.windows
        if which == "T":
            t, eta = self.series.get("x_bar", self._series_at(w.x_bar))
            t, eta = np.asarray(t), np.asarray(eta)
            sel = (t >= w.t0) & (t <= w.t1) & np.isfinite(eta)
            covered = float(t[sel][-1] - t[sel][0]) if sel.sum() >= 2 else 0.0  # what the run actually sampled
            if covered < self.T or sel.sum() < 4:
                return None, (f"F_T window [{w.t0:.2f}, {w.t1:.2f}] s at x = {w.x_bar:.2f} m: the run sampled "
                              f"{covered:.2f} s of it, less than one period ({self.T:.2f} s); run longer (tmax) or "
                              "set objectives.t_window")
            return (w.x_bar, t[sel], eta[sel]), None
        if not self.profiles:
            return None, (f"no profile was sampled at t_bar = {w.t_bar:.2f} s (the run ended before it); run longer "
                          "(tmax) or set an earlier objectives.t_bar")
        t, eta = min(self.profiles, key=lambda p: abs(p[0] - w.t_bar))
        eta = np.asarray(eta)
        sel = (self.profile_x >= w.x0) & (self.profile_x <= w.x1) & np.isfinite(eta)
        if w.x1 - w.x0 < self.L or sel.sum() < 4:
            return None, (f"F_S window [{w.x0:.2f}, {w.x1:.2f}] m at t = {t:.2f} s is shorter than a wavelength; set "
                          "objectives.x_window (and t_bar) or lengthen the flume (flume.length)")
        return (self.profile_x[sel], t, eta[sel]), None

    def _scores(self, which, order, phase):
        """({normaliser: F} of objective `which` ("S" or "T") against Stokes `order` with the theory's `phase`,
        None), or (None, why); with the fitted phase's shift [rad] under the key "shift"."""
        samples, why = self._window_samples(which)
        if samples is None:
            return None, why
        x, t, eta = samples
        shift = 0.0
        if phase == "fitted":
            shift = fitted_phase_shift(eta, lambda s: self.theory(x, t, order, shift=s), self._phase_angle(x, t))
        elif phase != "piston":
            raise ValueError(f"phase must be one of {PHASES}, got {phase!r}")
        theory = self.theory(x, t, order, shift=shift)
        error = rms(eta - theory)
        return {**{n: error / wave_normaliser(n, theory, self.H) for n in NORMALISERS}, "shift": shift}, None

    def _phase_angle(self, x, t):
        """theta = k x - omega t - wave.phase of the theory (linear k: only the first-harmonic estimate uses it)."""
        return self.k_linear * np.asarray(x) - 2.0 * math.pi / self.T * np.asarray(t) - self.cfg.wave.phase

    def _series_at(self, x):
        for name, xx in zip(self.point_names, self.point_x):
            if abs(xx - x) < 1e-9:
                return self.series.get(name, ([], []))
        return [], []

    def wave_heights(self) -> np.ndarray:
        """H(x) at the height gauges (NaN where the developed, reflection-free window is empty)."""
        t = np.asarray(self.height_rows[0])
        rows = np.asarray(self.height_rows[1]) if self.height_rows[1] else np.zeros((0, len(self.height_x)))
        out = np.full(len(self.height_x), np.nan)
        for j, x in enumerate(self.height_x):
            sel = (t >= self.t_dev(x)) & (t <= min(self.t_ref(x), self.cfg.tmax))
            if sel.sum() > 4 and t[sel][-1] - t[sel][0] >= self.T:
                e = rows[sel, j]
                e = e[np.isfinite(e)]
                if len(e):
                    out[j] = e.max() - e.min()
        return out

    def probe_metrics(self, name: str) -> dict:
        """A probe against the Stokes 2 orbital velocity over its developed, reflection-free window."""
        x, z = self.probe_at[name]
        t, vel, _, _ = (np.asarray(c, dtype=float) for c in self.probe_rows.get(name, ([], [], [], [])))
        if self.cfg.objectives.t_window is not None:  # the time window the config sets for F_T
            t0, t1 = (float(v) for v in self.cfg.objectives.t_window)
        else:
            t0, t1 = float(self.t_dev(x)), float(min(self.t_ref(x), self.cfg.tmax))
        out = {"x": x, "z": z, "window": [t0, t1], "u_rel_rms": None, "w_rel_rms": None, "p_dynamic_rel_rms": None}
        if len(t) == 0:
            return {**out, "reason": "no samples"}
        sel = (t >= t0) & (t <= t1) & np.isfinite(vel).all(axis=1)
        if sel.sum() < 4 or t[sel][-1] - t[sel][0] < self.T:
            return {**out, "reason": f"less than a period of wet samples in [{t0:.2f}, {t1:.2f}] s; run longer (tmax) "
                                     "or lower the probe below the troughs"}
        u_th, w_th = stokes2_velocity(x, z - self.layout.fill_depth, t[sel], self.H, self.T, self.d,
                                      phase=-self.cfg.wave.phase, g=self.g)
        u, w = vel[sel, 0], vel[sel, -1]
        # pressure: hydrostatic mean, and the dynamic part against linear theory rho g eta cosh k(z+d) / cosh kd
        zr, k = z - self.layout.fill_depth, self.k_linear
        rho_g = self.cfg.physics.rho0 * self.g
        p_sph = np.asarray(self.probe_rows[name][2], dtype=float)[sel]
        p_dyn = rho_g * self.theory(x, t[sel], 2) * np.cosh(k * (zr + self.d)) / np.cosh(k * self.d)
        pressure = {"p_mean": float(p_sph.mean()), "p_hydrostatic": float(-rho_g * zr),
                    "p_dynamic_rel_rms": relative_rms(p_sph - p_sph.mean(), p_dyn - p_dyn.mean())}
        return {**out, **pressure, "u_rel_rms": relative_rms(u, u_th), "w_rel_rms": relative_rms(w, w_th),
                "u_range_ratio": float(np.ptp(u) / np.ptp(u_th)), "w_range_ratio": float(np.ptp(w) / np.ptp(w_th)),
                "u_mean": float(u.mean()), "u_return_current": float(stokes_return_current(self.H, self.T, self.d, self.g)),
                "samples": int(sel.sum())}

    def objective_metrics(self) -> dict:
        """F_S and F_T under every convention against both Stokes orders (each window scored once per order and
        phase): the `metrics` keys F_S, F_T (the config's convention and theory), F_S_paper, F_T_paper (the
        paper's convention, the config's theory), by_theory (the config's convention), by_convention
        ("<normaliser>/<phase>" -> "stokes<n>" -> F_S, F_T) and the fitted phase shifts [rad]."""
        o = self.cfg.objectives
        scores = {(which, n, phase): self._scores(which, n, phase) for which in "ST" for n in (2, 3) for phase in PHASES}

        def value(which, n, normaliser, phase):
            s = scores[(which, n, phase)][0]
            return None if s is None else s[normaliser]

        def pair(n, normaliser, phase):
            return {f"F_{which}": value(which, n, normaliser, phase) for which in "ST"}

        m = {**pair(self.order, o.normaliser, o.phase),
             "convention": f"{o.normaliser}/{o.phase}", "paper_convention": "/".join(PAPER_CONVENTION)}
        for which in "ST":
            why = scores[(which, self.order, o.phase)][1]
            if why:
                m[f"F_{which}_reason"] = why
        m.update({f"{k}_paper": v for k, v in pair(self.order, *PAPER_CONVENTION).items()})
        # Both orders, whatever the config compares with: Eq. 1 keeps the linear wavenumber, while a wave of
        # steepness H/L ~ 0.05 travels at the third-order speed (Fenton 1985), ~1.7 % longer for the paper's wave.
        m["by_theory"] = {f"stokes{n}": pair(n, o.normaliser, o.phase) for n in (2, 3)}
        m["by_convention"] = {f"{nz}/{ph}": {f"stokes{n}": pair(n, nz, ph) for n in (2, 3)}
                              for nz in NORMALISERS for ph in PHASES}
        m["fitted_phase_shift"] = {f"stokes{n}": {f"F_{which}": value(which, n, "shift", "fitted") for which in "ST"}
                                   for n in (2, 3)}
        return m

    def metrics(self):
        m = {**self.objective_metrics(), "wave": self.wave_info(), "windows": asdict(self.windows)}
        if len(self.height_x):
            hx = self.wave_heights()
            m["wave_height_x"] = self.height_x.tolist()
            m["wave_height"] = [None if not np.isfinite(v) else float(v) for v in hx]
            for n in (1, 3, 5):
                xq = n * self.L
                ok = np.isfinite(hx)
                if ok.sum() >= 2 and self.height_x[ok][0] <= xq <= self.height_x[ok][-1]:
                    m[f"wave_height_at_{n}L"] = float(np.interp(xq, self.height_x[ok], hx[ok]))
        if self.probe_at:
            m["probes"] = {name: self.probe_metrics(name) for name in self.probe_at}
        return m

    # ------------------------------------------------------------------------------------------
    def plot(self, out_dir: Path, diagnostics, metrics):
        from matplotlib.figure import Figure  # no pyplot: the caller's backend is left alone

        w = self.windows
        # the other point gauges (paper Figs. 10-11: x/L = 2/3 and 1) each get a panel after the three
        extra = [(n, x) for n, x in zip(self.point_names, self.point_x) if abs(x - w.x_bar) > 1e-9][:3]
        fig = Figure(figsize=(10, 10 + 2.6 * len(extra)))
        axes = fig.subplots(3 + len(extra), 1)
        t, eta = (np.asarray(a) for a in self._series_at(w.x_bar))
        ft, fs = metrics.get("F_T"), metrics.get("F_S")
        conv = f"{self.cfg.objectives.normaliser}/{self.cfg.objectives.phase}"
        title = f"{self.cfg.name}: gauge at x = {w.x_bar:.2f} m" + (f", F_T = {ft:.3f} ({conv})" if ft is not None else "")
        order = self.order
        other = 5 - order  # the other Stokes order, dashed: its speed differs by the amplitude dispersion
        if len(t):
            _against_theory(axes[0], t, self.theory(w.x_bar, t), eta, (w.t0, w.t1), "F_T window", order,
                            self.theory(w.x_bar, t, other), other)
        _label(axes[0], title, "t [s]", "upper left")
        title = "profile"
        if self.profiles:
            tp, ep = min(self.profiles, key=lambda p: abs(p[0] - w.t_bar))
            _against_theory(axes[1], self.profile_x, self.theory(self.profile_x, tp), ep, (w.x0, w.x1), "F_S window",
                            order, self.theory(self.profile_x, tp, other), other)
            title = f"profile at t = {tp:.2f} s" + (f", F_S = {fs:.3f} ({conv})" if fs is not None else "")
        _label(axes[1], title, "x [m]", "upper right")
        ax = axes[2]
        if len(self.height_x):
            ax.plot(self.height_x, self.wave_heights(), "ro-", ms=3, label="sphwarp H(x)")
        ax.axhline(self.H, color="k", lw=1.0, label=f"target H = {self.H} m")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("wave height [m]")
        ax.set_ylim(0, 1.6 * self.H)
        ax.legend(fontsize=8)
        ax.set_title(f"wave height along the flume (dp = {self.cfg.dp:.4g} m, H/dp = {self.H / self.cfg.dp:.1f})")
        for ax, (name, x) in zip(axes[3:], extra):
            t, eta = (np.asarray(a) for a in self.series.get(name, ([], [])))
            if len(t):  # developed and before the beach's reflection returns, as for F_T
                _against_theory(ax, t, self.theory(x, t), eta, (float(self.t_dev(x)), float(min(self.t_ref(x), self.cfg.tmax))),
                                "developed, no reflection", order, self.theory(x, t, other), other)
            _label(ax, f"gauge {name} at x = {x:.2f} m ({x / self.cfg.flume.length:.2f} of the flume length)", "t [s]",
                   "upper left")
        fig.tight_layout()
        path = out_dir / self.plot_name
        fig.savefig(path, dpi=110)
        if self.probe_at:
            self.plot_probes(out_dir, metrics.get("probes", {}))
        return path

    def plot_probes(self, out_dir: Path, metrics: dict) -> Path:
        """probes.png: u and w at every probe against the Stokes 2 orbital velocity."""
        from matplotlib.figure import Figure

        names = list(self.probe_at)
        fig = Figure(figsize=(10, 2.6 * len(names) + 0.6))
        axes = np.atleast_2d(fig.subplots(len(names), 2, squeeze=False))
        for row, name in zip(axes, names):
            x, z = self.probe_at[name]
            t, vel, _, _ = (np.asarray(c, dtype=float) for c in self.probe_rows.get(name, ([], [], [], [])))
            if len(t) == 0:
                continue
            th = stokes2_velocity(x, z - self.layout.fill_depth, t, self.H, self.T, self.d, phase=-self.cfg.wave.phase,
                                  g=self.g)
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


class _PointGauges(Observer):
    def __init__(self, case: FlumeCase, lines, interval, h5):
        self.case, self.lines, self.interval, self.h5 = case, lines, interval, h5
        for name in case.point_names:
            case.series[name] = ([], [])

    def fire(self, t, steps, dt, view):
        eta = self.lines.sample(view)
        for name, e in zip(self.case.point_names, eta):
            self.case.series[name][0].append(t)
            self.case.series[name][1].append(float(e))
            if self.h5 is not None:
                self.h5.append(f"gauges/{name}", t, {"elevation": float(e)})
        self.next_time = next_multiple(t, self.interval)


class _HeightGauges(Observer):
    def __init__(self, case: FlumeCase, lines, interval, h5):
        self.case, self.lines, self.interval, self.h5 = case, lines, interval, h5

    def fire(self, t, steps, dt, view):
        eta = self.lines.sample(view)
        self.case.height_rows[0].append(t)
        self.case.height_rows[1].append(eta)
        if self.h5 is not None:
            self.h5.append("height_gauges", t, {"elevation": eta})
        self.next_time = next_multiple(t, self.interval)


class _Probes(Observer):
    def __init__(self, case: FlumeCase, probes, interval, h5):
        self.case, self.probes, self.interval, self.h5 = case, probes, interval, h5
        for name in case.probe_at:
            case.probe_rows[name] = ([], [], [], [])

    def fire(self, t, steps, dt, view):
        vel, prs, cov = self.probes.sample(view)
        for j, name in enumerate(self.case.probe_at):
            rows = self.case.probe_rows[name]
            for col, val in zip(rows, (t, vel[j], float(prs[j]), float(cov[j]))):
                col.append(val)
            if self.h5 is not None:
                self.h5.append(f"probes/{name}", t, {"velocity": vel[j], "pressure": float(prs[j]),
                                                     "coverage": float(cov[j])})
        self.next_time = next_multiple(t, self.interval)


class _Profiles(Observer):
    def __init__(self, case: FlumeCase, lines, times, h5):
        self.case, self.lines, self.times, self.h5 = case, lines, list(times), h5
        self.next_time = self.times[0] if self.times else math.inf

    def fire(self, t, steps, dt, view):
        eta = self.lines.sample(view)
        self.case.profiles.append((t, eta))
        if self.h5 is not None:
            self.h5.append("profiles", t, {"elevation": eta})
        self.times = [x for x in self.times if x > t + 1e-12]
        self.next_time = self.times[0] if self.times else math.inf

    def load_state_dict(self, d):
        super().load_state_dict(d)  # the times still to come follow this run's config (its tmax may have grown)
        self.times = [x for x in self.times if x > d["checkpoint_time"] + 1e-12]
        self.next_time = self.times[0] if self.times else math.inf
