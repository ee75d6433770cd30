"""Stokes waves of second and third order: free-surface elevation about still water.

Phase convention: theta = k x - omega t + phase, so the wave travels towards +x and,
with phase = 0, has a crest at x = 0 at t = 0. Elevations in m; x, H, d in m; t, T in
s. All functions broadcast over their array arguments.

Second order is the paper's Eq. 1 with linear dispersion (second-order Stokes theory has
no frequency correction). Third order is Fenton (1985) truncated at O(eps^3), with its
third-order dispersion relation.

References:
  Fenton, J. D. (1985) "A fifth-order Stokes theory for steady waves", J. Waterway,
  Port, Coastal and Ocean Eng. 111(2), 216-234: Table 1 and the dispersion relations for
  zero Eulerian current and zero mass transport; the same expansion is in Fenton, J. D.
  (1990) "Nonlinear wave theories", The Sea, vol. 9, 3-25.
  Dean, R. G. & Dalrymple, R. A. (1991) "Water Wave Mechanics for Engineers and
  Scientists", Ch. 11 (second-order Stokes theory).
"""

from typing import NamedTuple

import numpy as np

from .dispersion import (
    GRAVITY,
    angular_frequency,
    depth_wavenumber,
    positive_array,
    wavenumber,
)

_ZERO_CURRENTS = ("mass_transport", "eulerian")
_FIXED_POINT_MAX_STEPS = 200
_FIXED_POINT_RTOL = 1e-13


class StokesCoefficients(NamedTuple):
    """Fenton's (1985) coefficients to third order, functions of kd (his Table 1)."""

    B22: np.ndarray
    """Second-harmonic elevation coefficient."""
    B31: np.ndarray
    """Third-order elevation coefficient, multiplying (cos theta - cos 3 theta)."""
    C0: np.ndarray
    """Linear wave speed, c (k/g)^(1/2) = C0 = tanh(kd)^(1/2)."""
    C2: np.ndarray
    """Second-order wave-speed coefficient (zero Eulerian mean current)."""
    D2: np.ndarray
    """Second-order volume-flux coefficient; C2 + D2 / kd is for zero mass transport."""


def stokes3_coefficients(kd):
    """Coefficients of Fenton's (1985) Stokes expansion up to third order, kd > 0.

    Fenton writes them with S = sech(2kd):
      B22 = coth(kd) (1 + 2S) / (2 (1 - S)),
      B31 = -3 (1 + 3S + 3S^2 + 2S^3) / (8 (1 - S)^3),
      C0 = tanh(kd)^(1/2),  C2 = C0 (2 + 7S^2) / (4 (1 - S)^2),
      D2 = -coth(kd)^(1/2) / 2.
    With sigma = tanh(kd), S = (1 - sigma^2) / (1 + sigma^2) these become the forms used
    here, which neither overflow in deep water nor cancel in 1 - S in shallow water:
      B22 = (3 - sigma^2) / (4 sigma^3),
      B31 = -(27 - 9 sigma^2 + 9 sigma^4 - 3 sigma^6) / (64 sigma^6),
      C2 = sigma^(1/2) (9 - 10 sigma^2 + 9 sigma^4) / (16 sigma^4),
      D2 = -sigma^(-1/2) / 2.
    k a^2 B22 is the paper's Eq. 1 term k a^2 cosh(kd) (2 + cosh 2kd) / (4 sinh^3 kd).
    Deep water (sigma -> 1): B22 = 1/2, B31 = -3/8, C2 = 1/2 (Stokes 1847).
    """
    sigma = np.tanh(positive_array("kd", kd))
    sigma2 = sigma**2
    root = np.sqrt(sigma)
    return StokesCoefficients(
        B22=(3.0 - sigma2) / (4.0 * sigma * sigma2),
        B31=(-27.0 + 9.0 * sigma2 - 9.0 * sigma2**2 + 3.0 * sigma2**3)
        / (64.0 * sigma2**3),
        C0=root,
        C2=root * (9.0 - 10.0 * sigma2 + 9.0 * sigma2**2) / (16.0 * sigma2**2),
        D2=-0.5 / root,
    )


def _phase(k, x, t, T, phase):
    """theta = k x - omega t + phase, broadcast over x and t."""
    x = np.asarray(x, dtype=float)
    return k * x - angular_frequency(T) * np.asarray(t, dtype=float) + phase


def stokes2_harmonic_amplitude(H, T, d, g=GRAVITY):
    """Second-harmonic amplitude in m of the paper's Eq. 1, a = H / 2:

    a2 = k a^2 cosh(kd) (2 + cosh 2kd) / (4 sinh^3 kd) = k a^2 B22.
    """
    kd = wavenumber(T, d, g) * d
    return kd / d * (0.5 * positive_array("H", H)) ** 2 * stokes3_coefficients(kd).B22


def stokes2_elevation(x, t, H, T, d, phase=0.0, g=GRAVITY):
    """Second-order Stokes free-surface elevation eta(x, t) in m (paper Eq. 1).

    eta = a cos theta + k a^2 cosh(kd) (2 + cosh 2kd) / (4 sinh^3 kd) cos 2 theta,
    a = H / 2, theta = k x - omega t + phase, k from the linear dispersion relation.
    The mean over a period is zero; the crest-to-trough height is H (the cos 2 theta
    term is equal at crest and trough) while no secondary crest appears, see
    ``check_validity``.
    """
    theta = _phase(wavenumber(T, d, g), x, t, T, phase)
    harmonic = stokes2_harmonic_amplitude(H, T, d, g)
    return 0.5 * positive_array("H", H) * np.cos(theta) + harmonic * np.cos(2.0 * theta)


def stokes2_velocity(x, z, t, H, T, d, phase=0.0, current=0.0, g=GRAVITY):
    """Second-order Stokes orbital velocity (u, w) in m/s at x [m], z [m] (from still water, up; -d is
    the bed), t [s] (broadcast), of the wave of :func:`stokes2_elevation`:

    u = a omega cosh k(z+d) / sinh kd cos theta + (3/4) a^2 omega k cosh 2k(z+d) / sinh^4 kd cos 2 theta + U,
    w = a omega sinh k(z+d) / sinh kd sin theta + (3/4) a^2 omega k sinh 2k(z+d) / sinh^4 kd sin 2 theta,

    a = H / 2, theta = k x - omega t + phase, from the potential
    phi = (a omega / k) cosh k(z+d) / sinh kd sin theta + (3/8) a^2 omega cosh 2k(z+d) / sinh^4 kd sin 2 theta
    (Dean & Dalrymple 1991, Sect. 11.2). `current` U is a uniform Eulerian mean current, e.g. a closed
    flume's return flow :func:`stokes_return_current`. Valid up to the surface eta (analytic continuation
    of the potential above z = 0 at crests).
    """
    k = wavenumber(T, d, g)
    omega = angular_frequency(T)
    a = 0.5 * positive_array("H", H)
    d = positive_array("d", d)
    theta = _phase(k, x, t, T, phase)
    zd = k * (np.asarray(z, dtype=float) + d)
    s1, s4 = np.sinh(k * d), np.sinh(k * d) ** 4
    u = (a * omega * np.cosh(zd) / s1 * np.cos(theta)
         + 0.75 * a**2 * omega * k * np.cosh(2 * zd) / s4 * np.cos(2 * theta))
    w = (a * omega * np.sinh(zd) / s1 * np.sin(theta)
         + 0.75 * a**2 * omega * k * np.sinh(2 * zd) / s4 * np.sin(2 * theta))
    return u + current, w


def stokes_return_current(H, T, d, g=GRAVITY):
    """Eulerian mean current in m/s of a wave in a closed flume, U = -g H^2 / (8 c d): the return flow that
    carries the Stokes drift's mass flux E / c (E = rho g H^2 / 8) back, spread over the depth d (linear
    theory; Dean & Dalrymple 1991, Sect. 10.4). Negative: against the wave."""
    c = angular_frequency(T) / wavenumber(T, d, g)
    return -g * positive_array("H", H) ** 2 / (8.0 * c * positive_array("d", d))


def stokes3_wavenumber(H, T, d, zero_current="mass_transport", g=GRAVITY):
    """Wavenumber k in rad/m of Fenton's (1985) third-order dispersion relation.

    With eps = k H / 2 and c = omega / k the wave speed satisfies
      c (k/g)^(1/2) = C0 + eps^2 C2               for zero Eulerian mean current,
      c (k/g)^(1/2) = C0 + eps^2 (C2 + D2 / kd)   for zero mass-transport velocity.
    The default, zero mass transport, is the state of a closed flume (no net flux past
    the piston): a return current carries the Stokes drift back and slows the wave.
    As H -> 0 both tend to the linear omega^2 = g k tanh(kd).

    Solved by fixed-point iteration from linear theory: the relation is
    omega^2 = g k tanh(kd) F^2 with F = 1 + eps^2 C / C0, so k_(n+1) is the linear
    wavenumber of omega / F(k_n). The map contracts like O(eps^2); it stops when every
    relative change is below 1e-13.
    """
    if zero_current not in _ZERO_CURRENTS:
        raise ValueError(
            f"zero_current must be in {_ZERO_CURRENTS}, got {zero_current!r}"
        )
    omega = angular_frequency(T)
    half_height = 0.5 * positive_array("H", H)
    d = positive_array("d", d)
    k = wavenumber(T, d, g)
    for _ in range(_FIXED_POINT_MAX_STEPS):
        kd = k * d
        coefficients = stokes3_coefficients(kd)
        speed = coefficients.C2
        if zero_current == "mass_transport":
            speed = speed + coefficients.D2 / kd
        factor = 1.0 + (k * half_height) ** 2 * speed / coefficients.C0
        k_next = depth_wavenumber(omega / factor, d, g) / d
        if np.all(np.abs(k_next - k) <= _FIXED_POINT_RTOL * k_next):
            return k_next[()]
        k = k_next
    raise RuntimeError("third-order Stokes dispersion: fixed point did not converge")


def stokes3_elevation(
    x, t, H, T, d, phase=0.0, zero_current="mass_transport", g=GRAVITY
):
    """Third-order Stokes elevation eta(x, t) in m, Fenton (1985) truncated at O(eps^3).

    k eta = eps cos theta + eps^2 B22 cos 2 theta + eps^3 B31 (cos theta - cos 3 theta),
    eps = k H / 2, theta = k x - omega t + phase, k from :func:`stokes3_wavenumber`,
    coefficients from :func:`stokes3_coefficients`; the mean over a period is zero.

    Crest-to-trough height: at the crest (theta = 0) and the trough (theta = pi) the
    cos 2 theta terms are equal and cos theta - cos 3 theta vanishes, so
    eta(0) - eta(pi) = 2 eps / k = H exactly. Fenton's expansion parameter thus fixes
    the first-order amplitude in closed form, a1 = (H/2) (1 + eps^2 B31), once k is
    solved from the third-order dispersion relation; no cubic for a1 remains, unlike
    in the expansion in k a1 of Skjelbreia (1959), which agrees to third order.
    max(eta) - min(eta) = H while theta = 0 and pi are the extremes, i.e. without a
    secondary crest (see ``check_validity``).
    """
    k = stokes3_wavenumber(H, T, d, zero_current, g)
    coefficients = stokes3_coefficients(k * d)
    eps = 0.5 * k * positive_array("H", H)
    theta = _phase(k, x, t, T, phase)
    cos_theta = np.cos(theta)
    return (
        eps * cos_theta
        + eps**2 * coefficients.B22 * np.cos(2.0 * theta)
        + eps**3 * coefficients.B31 * (cos_theta - np.cos(3.0 * theta))
    ) / k
