"""Forced sloshing: a 2D tank moved as x_T = a sin(omega t) from rest (configs/sloshing_forced.yaml, L = 1 m,
h = 0.5 m, a = 1 cm, omega = 0.7 omega_1), the wall gauges against the linear potential-flow solution with its
transient (Faltinsen 1978; Faltinsen & Timokha 2009, ch. 5), tests/reference/sloshing_linear.py; and that
solution itself against a numerical integration of its modal equations, a closed form and a momentum balance.

Measured on a 2-core CPU (commit ff9ad39 + this case, mDBC, dp 0.025 m, 800 fluid particles, 15 939 steps, 69 s),
errors normalised by the largest analytic |eta| (26.3 mm at the left gauge): RMS 0.098 over 0-4 s at the left
gauge, 0.096 at the right; over 0-2 s 0.048 / 0.053. The first trough and crest at the left gauge (theory at
t = 0.77 s, 1.43 s): -13.7 / +25.3 mm against -15.0 / +26.1 mm, -9 % and -3 %, their times within 0.02 s. The
error grows later (0.16 over 3-4 s) as the free modes the start excited decay in SPH (a fit gives the first one a
damping ratio of 1.7 % and a frequency 0.7 % high; docs/gauges.md, "Forced sloshing"), which the inviscid theory
keeps. Tolerances: RMS 0.13 over the record and 0.08 over 0-2 s, each extreme within 15 % and 0.05 s (with DBC,
physics.boundary=dbc: RMS 0.23, 0.10 over 0-2 s, extremes up to -24 %: it fails). The wall probe (the left wall's
mean face, 0.25 m deep): its 0.05 s running mean follows the linear pressure within 32 Pa RMS after 1 s (0.18 of
the dynamic amplitude, 177 Pa; +26 Pa of it a mean offset, 1.1 % of the hydrostatic 2 453 Pa, which the tank at
rest reads too: docs/gauges.md); the raw series rings acoustically after the impulsive start (RMS 196 Pa from
0.1 s, 40 Pa from 2 s). Tolerance 0.3 of the dynamic amplitude.
"""

import math

import h5py
import numpy as np
import pytest
from helpers import ROOT
from reference.sloshing_linear import (
    forced_sloshing_elevation,
    forced_sloshing_pressure,
    modal_elevation,
    natural_frequency,
)

from sphwarp.config.loader import load_config
from sphwarp.run import run_case

FORCED = ROOT / "configs" / "sloshing_forced.yaml"
L, H, G = 1.0, 0.5, 9.81


def _rk4_modes(n, amplitude, omega, t_end, steps):
    """eta_n(t_end) from the two free-surface conditions as first-order ODEs (module docstring of
    reference.sloshing_linear): A' = -g eta - c_n x_T'', eta' = k tanh(k h) A, with c_n from quadrature and the
    impulsive start A(0) = -c_n a omega, eta(0) = 0; classical RK4."""
    k = n * math.pi / L
    xq = np.linspace(0.0, L, 20001)
    fq = (xq - L / 2) * np.cos(k * xq)
    c_n = 2.0 / L * float(np.sum(0.5 * (fq[1:] + fq[:-1]) * np.diff(xq)))
    lam = k * math.tanh(k * H)

    def rate(t, y):
        accel = -amplitude * omega ** 2 * math.sin(omega * t)
        return np.array([-G * y[1] - c_n * accel, lam * y[0]])

    y, dt = np.array([-c_n * amplitude * omega, 0.0]), t_end / steps
    for i in range(steps):
        t = i * dt
        k1 = rate(t, y)
        k2 = rate(t + dt / 2, y + dt / 2 * k1)
        k3 = rate(t + dt / 2, y + dt / 2 * k2)
        k4 = rate(t + dt, y + dt * k3)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y[1]


def test_modes_solve_their_equations():
    a, omega = 0.01, 0.7 * float(natural_frequency(1, L, H))
    eta_n = modal_elevation([0.0, 2.5], L, H, a, omega, modes=3)
    assert np.all(eta_n[:, 0] == 0.0)
    for i, n in enumerate((1, 3, 5)):
        assert eta_n[i, 1] == pytest.approx(_rk4_modes(n, a, omega, 2.5, 20000), rel=1e-6, abs=1e-12)
    with pytest.raises(ValueError, match="natural frequency"):
        modal_elevation([1.0], L, H, a, float(natural_frequency(3, L, H)))


def test_impulsive_start_deep_water_closed_form():
    """In deep water the impulsive start lifts the surface at eta_t(x', 0+) = (2 a omega / pi) ln cot(pi x' / 2L)
    (the odd-n sum of 4 cos(n pi x' / L) / (n pi)): up at the left wall, the one the tank moves towards."""
    a, omega, dt = 0.01, 3.0, 1e-6
    for x in (0.1, 0.25, 0.4, 0.75):
        rate = forced_sloshing_elevation(x, [dt], L, 20.0, a, omega, modes=20000)[0] / dt
        assert rate == pytest.approx(2 * a * omega / math.pi * math.log(1 / math.tan(math.pi * x / (2 * L))), rel=1e-6)
    t = np.linspace(0.05, 3.0, 7)
    np.testing.assert_allclose(forced_sloshing_elevation(L - 0.2, t, L, H, a, omega),
                               -forced_sloshing_elevation(0.2, t, L, H, a, omega), atol=1e-12)


def test_pressure_surface_value_and_momentum_balance():
    """p = rho g eta on the still surface, and the walls' net force on the water, int (p(0, z) - p(L, z)) dz, is
    the rate of its momentum, rho (h L x_T'' + d2/dt2 int x' eta dx') (x' eta: the moment of the displaced water)."""
    a, omega, rho = 0.01, 3.7, 1000.0
    t = np.array([0.4, 1.3, 2.2])
    for x in (0.0, 0.3, 1.0):
        np.testing.assert_allclose(forced_sloshing_pressure(x, 0.0, t, L, H, a, omega),
                                   rho * G * forced_sloshing_elevation(x, t, L, H, a, omega), rtol=1e-12)
    z = np.linspace(-H, 0.0, 4001)

    def wall_force(tt):
        diff = [forced_sloshing_pressure(0.0, z, np.full_like(z, tt), L, H, a, omega)
                - forced_sloshing_pressure(L, z, np.full_like(z, tt), L, H, a, omega)]
        return float(np.sum(0.5 * (diff[0][1:] + diff[0][:-1]) * np.diff(z)))

    xq = np.linspace(0.0, L, 4001)

    def moment(tt):
        f = xq * forced_sloshing_elevation(xq, np.full_like(xq, tt), L, H, a, omega)
        return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(xq)))

    step = 1e-3
    for tt in t:
        accel = -a * omega ** 2 * math.sin(omega * tt)
        moment_rate2 = (moment(tt + step) - 2 * moment(tt) + moment(tt - step)) / step ** 2
        assert wall_force(tt) == pytest.approx(rho * (H * L * accel + moment_rate2), rel=2e-3, abs=0.05)


def _gauge(f, name):
    t, e = f[f"gauges/{name}/time"][()], f[f"gauges/{name}/elevation"][()]
    return t, e - e[0]  # the still surface as the gauge reads it at t = 0 (0.2 mm below 0.5 m)


def _extreme(t, e, t0, t1, sign):
    m = (t >= t0) & (t < t1)
    i = int(np.argmax(sign * e[m]))
    return t[m][i], e[m][i]


@pytest.mark.slow
def test_forced_sloshing_against_linear_theory(tmp_path):
    s = run_case(FORCED, tmp_path, device="cpu", overrides={"output.vtk": False, "output.plot": False})
    assert s["status"] == "completed", s["reason"]
    motion = load_config(FORCED).boundaries[0].motion
    a, omega = motion.amplitude, 2.0 * math.pi / motion.period
    with h5py.File(tmp_path / "run.h5") as f:
        series = {name: _gauge(f, name) for name in ("left", "right")}
        tp, p = f["wall_probes/left_wall/time"][()], f["wall_probes/left_wall/pressure"][()]
    for name, x in (("left", 0.05), ("right", 0.95)):
        t, e = series[name]
        theory = forced_sloshing_elevation(x - a * np.sin(omega * t), t, L, H, a, omega)  # the gauge in the tank
        scale = np.max(np.abs(theory))
        rms, rms_early = (float(np.sqrt(np.mean((e - theory)[m] ** 2))) / scale for m in (t >= 0, t <= 2.0))
        print(name, scale, rms, rms_early)
        assert rms < 0.13 and rms_early < 0.08
    t, e = series["left"]
    theory = forced_sloshing_elevation(0.05 - a * np.sin(omega * t), t, L, H, a, omega)
    assert np.max(e[t < 0.3]) > 0.005  # the water rises first at the left wall
    for t0, t1, sign in ((0.5, 1.1, -1), (1.1, 1.8, 1), (1.8, 2.4, -1)):
        ts, es = _extreme(t, e, t0, t1, sign)
        tt, et = _extreme(t, theory, t0, t1, sign)
        print(ts, es, tt, et)
        assert es == pytest.approx(et, rel=0.15) and abs(ts - tt) < 0.05
    # the probe on the left wall's mean face, x' = -x_T (the series is even in x'), 0.25 m below the surface
    p_theory = forced_sloshing_pressure(-a * np.sin(omega * tp), 0.25 - H, tp, L, H, a, omega)
    p_mean = np.convolve(p, np.ones(5) / 5, mode="same")  # a 0.05 s running mean: the acoustic ringing out
    dynamic = np.max(np.abs(p_theory - 1000.0 * G * 0.25))
    m = (tp >= 1.0) & (tp <= tp[-3])
    rms_p = float(np.sqrt(np.mean((p_mean - p_theory)[m] ** 2)))
    print(dynamic, rms_p)
    assert rms_p < 0.3 * dynamic
