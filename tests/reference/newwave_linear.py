"""A linear focused wave group (NewWave) and its first-order piston, for tests: written from the formulas below,
independently of sphwarp (nothing of it is imported). SI units.

Spectrum (JONSWAP, Hasselmann et al. 1973; gamma = 1 is Pierson-Moskowitz), to a constant factor:

    S(f) ~ f^-5 exp(-5/4 (f_p / f)^4) gamma^exp(-(f - f_p)^2 / (2 sigma^2 f_p^2)),   sigma = 0.07 (f <= f_p), 0.09,

on N frequencies, the midpoints of N equal bands of [r_lo f_p, r_hi f_p]. NewWave (Tromans, Anaturk & Hagemeijer
1991): the crest of linear amplitude A at (x_f, t_f) of the sea of that spectrum,

    eta(x, t) = sum_i a_i cos(k_i (x - x_f) - omega_i (t - t_f)),   a_i = A S(f_i) / sum_j S(f_j),

omega_i = 2 pi f_i and k_i from omega^2 = g k tanh(k d) (solved here by bisection). A piston making component i
with the amplitude a_i moves with the half stroke a_i / (H/S)(k_i d), Biesel's (1951) transfer function
H/S = 2 (cosh 2kd - 1) / (sinh 2kd + 2kd).
"""

from __future__ import annotations

import math

import numpy as np


def dispersion_k(omega: float, d: float, g: float = 9.81) -> float:
    """k [rad/m] of omega^2 = g k tanh(k d) by bisection (to 1e-14 relative)."""
    lo, hi = 1e-12, 10.0 * omega * omega / g + 10.0 / d
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if g * mid * math.tanh(mid * d) < omega * omega:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def jonswap_relative(f: np.ndarray, fp: float, gamma: float) -> np.ndarray:
    """S(f) up to a constant factor (module docstring)."""
    sigma = np.where(f <= fp, 0.07, 0.09)
    return f**-5 * np.exp(-1.25 * (fp / f) ** 4) * gamma ** np.exp(-((f - fp) ** 2) / (2 * sigma**2 * fp**2))


def newwave(A: float, Tp: float, d: float, x_f: float, t_f: float, gamma: float = 3.3, n: int = 64,
            r_lo: float = 0.5, r_hi: float = 2.5, g: float = 9.81) -> dict:
    """{"f", "a", "omega", "k", "half_stroke"} of the group (arrays of length n), with x_f, t_f."""
    fp = 1.0 / Tp
    df = (r_hi - r_lo) * fp / n
    f = r_lo * fp + (np.arange(n) + 0.5) * df
    s = jonswap_relative(f, fp, gamma)
    a = A * s / s.sum()
    omega = 2.0 * np.pi * f
    k = np.array([dispersion_k(w, d, g) for w in omega])
    kd = k * d
    transfer = 2.0 * (np.cosh(2 * kd) - 1.0) / (np.sinh(2 * kd) + 2 * kd)
    return {"f": f, "a": a, "omega": omega, "k": k, "half_stroke": a / transfer, "x_f": x_f, "t_f": t_f}


def elevation(group: dict, x: float, t) -> np.ndarray:
    """eta(x, t) [m] of the linear group at one x [m], times t [s] (module docstring; no start-up ramp)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    arg = np.outer(t - group["t_f"], group["omega"])
    return np.cos(group["k"] * (x - group["x_f"]) - arg) @ group["a"]
