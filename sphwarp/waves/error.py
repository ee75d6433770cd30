"""Error measures of a computed wave against theory (NumPy only).

The flume's objectives F_S and F_T (paper Eq. 23-24, made concrete in sphwarp.cases.flume) are

    F = RMS(eta_SPH - eta) / eta_bar

over a window of samples, with the normaliser eta_bar one of :data:`NORMALISERS` and the theory's
phase either the wavemaker's or fitted to the computed wave (:func:`fitted_phase_shift`).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

#: eta_bar of F = RMS(error) / eta_bar: the RMS of the theory over the window, the wave height H, or the
#: amplitude H / 2.
NORMALISERS = ("rms", "height", "amplitude")

#: Phase of the theory: in phase with the piston, or shifted to fit the computed wave best.
PHASES = ("piston", "fitted")

_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
_SHIFT_BRACKET = math.pi / 4.0  # rad either side of the first-harmonic estimate
_SHIFT_TOL = 1e-10  # rad


def rms(values) -> float:
    """sqrt(mean(values^2))."""
    values = np.asarray(values, dtype=float)
    return float(np.sqrt(np.mean(values**2)))


def relative_rms(computed, theory) -> float:
    """RMS(computed - theory) / RMS(theory) over the samples given: 0 for a perfect wave, 1 for still
    water, 2 for a wave in antiphase and sqrt(2) for one a quarter period off."""
    computed, theory = np.asarray(computed, dtype=float), np.asarray(theory, dtype=float)
    return rms(computed - theory) / rms(theory)


def wave_normaliser(normaliser: str, theory, wave_height: float) -> float:
    """eta_bar in m: RMS of the theory samples (``rms``), the wave height H (``height``) or H / 2
    (``amplitude``). For a linear wave over whole periods RMS(theory) = H / (2 sqrt 2) = 0.354 H."""
    if normaliser == "rms":
        return rms(theory)
    if normaliser == "height":
        return float(wave_height)
    if normaliser == "amplitude":
        return 0.5 * float(wave_height)
    raise ValueError(f"normaliser must be one of {NORMALISERS}, got {normaliser!r}")


def first_harmonic_phase(values, theta) -> float:
    """Phase psi in rad of the least-squares fit c + A cos(theta + psi) to ``values`` sampled at the
    phases ``theta`` (rad): the linear fit of c + p cos theta + q sin theta, psi = atan2(-q, p).
    Exact for a sinusoid over any window, not only whole periods."""
    theta = np.asarray(theta, dtype=float).ravel()
    basis = np.stack([np.ones_like(theta), np.cos(theta), np.sin(theta)], axis=1)
    (_, p, q), *_ = np.linalg.lstsq(basis, np.asarray(values, dtype=float).ravel(), rcond=None)
    return float(math.atan2(-q, p))


def fitted_phase_shift(computed, theory_at: Callable[[float], np.ndarray], theta) -> float:
    """The shift s in rad of the theory's phase theta -> theta + s that minimises
    sum_i (computed_i - theory_at(s)_i)^2: the least-squares phase of the theory against ``computed``.

    ``theory_at(s)`` gives the theory at the samples with its phase shifted by s; ``theta`` are the
    samples' unshifted theory phases (k x - omega t + phase). The first-harmonic phases of both
    (:func:`first_harmonic_phase`) give the estimate s0 = psi_computed - psi_theory, which picks the branch;
    a golden-section search over [s0 - pi/4, s0 + pi/4] then minimises the squared error of the whole
    wave (all harmonics), to 1e-10 rad. A computed wave that is the theory shifted by s returns s
    (modulo 2 pi), whatever the window.
    """
    computed = np.asarray(computed, dtype=float)
    s0 = first_harmonic_phase(computed, theta) - first_harmonic_phase(theory_at(0.0), theta)
    s0 = math.remainder(s0, 2.0 * math.pi)

    def cost(s):
        return float(np.sum((computed - theory_at(s)) ** 2))

    lo, hi = s0 - _SHIFT_BRACKET, s0 + _SHIFT_BRACKET
    a, b = hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo)
    fa, fb = cost(a), cost(b)
    while hi - lo > _SHIFT_TOL:
        if fa < fb:
            hi, b, fb = b, a, fa
            a = hi - _GOLDEN * (hi - lo)
            fa = cost(a)
        else:
            lo, a, fa = a, b, fb
            b = lo + _GOLDEN * (hi - lo)
            fb = cost(b)
    return 0.5 * (lo + hi)
