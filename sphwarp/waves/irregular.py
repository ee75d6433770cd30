"""Irregular waves: JONSWAP / Pierson-Moskowitz spectrum, its synthesis as a sum of linear components with
random phases, the first-order piston signal, and the spectral analysis of a measured series. NumPy only, SI
units (frequencies f in Hz, spectral densities in m^2/Hz).

Spectrum (Hasselmann et al. 1973), peak frequency f_p = 1 / T_p:

    S(f) = alpha g^2 (2 pi)^-4 f^-5 exp(-5/4 (f_p / f)^4) gamma^r,   r = exp(-(f - f_p)^2 / (2 sigma^2 f_p^2)),

sigma = 0.07 for f <= f_p, 0.09 above; gamma = 1 is the Pierson-Moskowitz (1964) spectrum. alpha is not taken
from a formula: it is set so that the components carry exactly Hm0, 4 sqrt(sum_i a_i^2 / 2) = Hm0.

Components: N frequencies at the midpoints f_i = f_min + (i + 1/2) df, df = (f_max - f_min) / N, of
[f_min, f_max] (given as multiples of f_p), amplitudes a_i = sqrt(2 S(f_i) df) (deterministic amplitudes),
phases phi_i uniform in [0, 2 pi) from ``numpy.random.default_rng(seed)``: the same seed gives the same sea.
The f_i are odd multiples of df / 2 when f_min is a whole multiple of df (the defaults: f_min = f_p / 2,
df = 2 f_p / N, N a multiple of 4), and then over a record of 2 / df every component runs whole periods: the
cross terms vanish, the record's m0 is sum a_i^2 / 2 = Hm0^2 / 16 exactly, and each component sits on a
frequency bin of the record's periodogram (resolution df / 2).

Piston (first order, Biesel 1951): component i, of height H_i = 2 a_i, needs the stroke S_i = H_i / (H/S)(k_i d)
(``piston_transfer``), and as for a regular wave (``sphwarp.waves.wavemaker``) X_i = (S_i / 2) sin(omega_i t +
phi_i) radiates eta_i = a_i cos(k_i x - omega_i t - phi_i). The piston moves X(t) = r(t) sum_i X_i(t) with the
half-cosine ramp r over ``ramp_time``. The target elevation at x delays the ramp by each component's group
velocity: eta(x, t) = sum_i r(t - x / c_g,i) a_i cos(k_i x - omega_i t - phi_i) (no evanescent modes: a few
depths from the piston).

Reference: Hasselmann, K. et al. (1973) "Measurements of wind-wave growth and swell decay during the Joint
North Sea Wave Project (JONSWAP)", Dtsch. Hydrogr. Z. A8(12); Biesel, F. & Suquet, F. (1951) "Les appareils
generateurs de houle en laboratoire", La Houille Blanche 6; Welch, P. D. (1967) IEEE Trans. Audio
Electroacoust. 15(2), 70-73 (the averaged periodogram of :func:`welch_spectrum`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .dispersion import GRAVITY, angular_frequency, group_velocity, positive_array, wavenumber
from .wavemaker import piston_transfer, ramp_half_cosine

JONSWAP_GAMMA = 3.3
"""Default peak-enhancement factor of the JONSWAP spectrum (Hasselmann et al. 1973)."""


def jonswap_shape(f, Tp, gamma=JONSWAP_GAMMA, g=GRAVITY):
    """S(f) / alpha of the module docstring's spectrum in m^2/Hz (alpha = 1); f in Hz (> 0), Tp in s."""
    f = positive_array("f", f)
    fp = 1.0 / float(positive_array("Tp", Tp))
    gamma = float(positive_array("gamma", gamma))
    sigma = np.where(f <= fp, 0.07, 0.09)
    r = np.exp(-((f - fp) ** 2) / (2.0 * sigma**2 * fp**2))
    return (g**2 * (2.0 * np.pi) ** -4 * f**-5.0 * np.exp(-1.25 * (fp / f) ** 4) * gamma**r)[()]


class IrregularComponents(NamedTuple):
    """The linear components of an irregular sea (arrays of length N)."""

    f: np.ndarray
    """Frequencies [Hz]."""
    amplitude: np.ndarray
    """a_i [m]."""
    phase: np.ndarray
    """phi_i [rad]."""
    k: np.ndarray
    """Wavenumbers of linear dispersion [rad/m]."""
    half_stroke: np.ndarray
    """S_i / 2 [m] (Biesel)."""
    group_velocity: np.ndarray
    """c_g,i [m/s]."""
    df: float
    """Frequency spacing [Hz] (module docstring: the record of 2 / df)."""


def component_frequencies(Tp, n, f_range) -> tuple[np.ndarray, float]:
    """(f [Hz], df [Hz]): the midpoints of ``n`` equal bands of ``f_range`` times f_p = 1 / ``Tp`` (module
    docstring); f_range must hold the peak."""
    lo, hi = (float(v) / Tp for v in f_range)
    if not 0.0 < lo < 1.0 / Tp < hi or int(n) < 2:
        raise ValueError(f"f_range {tuple(f_range)} must hold the peak (0 < f_min / f_p < 1 < f_max / f_p) and n "
                         f"({n}) >= 2")
    df = (hi - lo) / int(n)
    return lo + (np.arange(int(n)) + 0.5) * df, float(df)


def components_of(f, df, amplitude, phase, d, g=GRAVITY) -> IrregularComponents:
    """The components of amplitudes ``amplitude`` [m] and phases ``phase`` [rad] at ``f`` [Hz] in depth ``d`` [m]:
    linear wavenumbers, Biesel half strokes and group velocities (module docstring)."""
    T = 1.0 / f
    k = wavenumber(T, d, g)
    half_stroke = amplitude / piston_transfer(k * d)
    return IrregularComponents(f, amplitude, phase, k, half_stroke, group_velocity(T, d, g), float(df))


def jonswap_components(Hm0, Tp, d, gamma=JONSWAP_GAMMA, n=64, f_range=(0.5, 2.5), seed=0, g=GRAVITY):
    """The N = ``n`` components of a JONSWAP sea of significant height ``Hm0`` [m] and peak period ``Tp`` [s] in
    depth ``d`` [m], over f in ``f_range`` times f_p, phases from ``seed`` (module docstring)."""
    Hm0, Tp = float(positive_array("Hm0", Hm0)), float(positive_array("Tp", Tp))
    f, df = component_frequencies(Tp, n, f_range)
    shape = jonswap_shape(f, Tp, gamma, g)
    alpha = Hm0**2 / 16.0 / float(np.sum(shape) * df)
    amplitude = np.sqrt(2.0 * alpha * shape * df)
    phase = np.random.default_rng(int(seed)).uniform(0.0, 2.0 * np.pi, int(n))
    return components_of(f, df, amplitude, phase, d, g)


def irregular_piston_motion(t, comp: IrregularComponents, ramp_time):
    """(X, dX/dt) of the piston in m and m/s at the times ``t`` [s] (1-D): r(t) sum_i (S_i/2) sin(omega_i t + phi_i)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    ramp, rate = ramp_half_cosine(t, ramp_time)
    omega = angular_frequency(1.0 / comp.f)
    x = np.zeros_like(t)
    v = np.zeros_like(t)
    for j in range(0, len(t), 4096):  # chunks: (chunk, N) temporaries stay small
        psi = np.outer(t[j:j + 4096], omega) + comp.phase
        x[j:j + 4096] = np.sin(psi) @ comp.half_stroke
        v[j:j + 4096] = np.cos(psi) @ (comp.half_stroke * omega)
    return ramp * x, rate * x + ramp * v


def irregular_elevation(x, t, comp: IrregularComponents, ramp_time):
    """Target elevation eta(x, t) in m at one position x [m], times t [s] (1-D), ramp delayed by c_g (module
    docstring)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    omega = angular_frequency(1.0 / comp.f)
    ramp, _ = ramp_half_cosine(t[:, None] - float(x) / comp.group_velocity, ramp_time)
    theta = comp.k * float(x) - np.outer(t, omega) - comp.phase
    return np.sum(ramp * comp.amplitude * np.cos(theta), axis=1)


def welch_spectrum(eta, dt, segments=4):
    """One-sided spectral density (f [Hz], S [m^2/Hz]) of a uniformly sampled series (interval ``dt`` [s]) by
    Welch's method: ``segments`` Hann-windowed pieces overlapping by half (2 segments - 1 periodograms), mean
    removed per piece; sum(S) df equals the mean variance of the windowed pieces."""
    eta = np.asarray(eta, dtype=float)
    count = max(1, int(segments))
    n = int(2 * len(eta) // (count + 1)) if count > 1 else len(eta)
    if n < 8:
        raise ValueError(f"the series has {len(eta)} samples: too short for a spectrum")
    step = max(1, n // 2)
    window = np.hanning(n)
    scale = 1.0 / (np.sum(window**2) / dt)
    pieces = [eta[s:s + n] for s in range(0, len(eta) - n + 1, step)]
    power = np.mean([np.abs(np.fft.rfft((p - p.mean()) * window)) ** 2 for p in pieces], axis=0) * scale
    power[1:-1 if n % 2 == 0 else None] *= 2.0
    return np.fft.rfftfreq(n, dt), power


def spectral_wave_parameters(eta, dt, segments=4) -> dict:
    """Hm0 = 4 sqrt(m0) [m] (m0 the variance of the series about its mean) and T_p [s], the period of the peak of
    the Welch spectrum (:func:`welch_spectrum`), with the spectrum's frequency resolution df [Hz]."""
    eta = np.asarray(eta, dtype=float)
    f, s = welch_spectrum(eta, dt, segments)
    peak = int(np.argmax(s[1:])) + 1
    return {"Hm0": float(4.0 * np.std(eta)), "Tp": float(1.0 / f[peak]), "f_peak": float(f[peak]),
            "df": float(f[1] - f[0])}
