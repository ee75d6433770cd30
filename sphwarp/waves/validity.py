"""Range of validity of Stokes wave theory: Ursell number and readable warnings."""

import warnings

import numpy as np

from .dispersion import GRAVITY, positive_array, wavelength
from .stokes import stokes2_harmonic_amplitude

URSELL_MAX = 10.0
"""Default Ursell-number limit of Stokes theory; the paper (Sect. 2) asks Ur << 10."""

HEIGHT_DEPTH_MAX = 0.78
"""Default limit of H/d: depth-limited breaking of a solitary wave (McCowan 1894)."""


class WaveValidityWarning(UserWarning):
    """A wave lies outside the range where the Stokes theory used for it holds."""


def ursell_number(H, L, d):
    """Ursell number Ur = H L^2 / d^3 (paper Eq. 2), dimensionless; H, L, d in m."""
    H, L, d = positive_array("H", H), positive_array("L", L), positive_array("d", d)
    return H * L**2 / d**3


def check_validity(
    H, T, d, g=GRAVITY, ursell_max=URSELL_MAX, height_depth_max=HEIGHT_DEPTH_MAX
):
    """Readable warnings, empty when valid, for one wave: H in m, T in s, d in m.

    Checks, with L and k from linear theory:
      - Ursell number H L^2 / d^3 > ``ursell_max`` (paper Eq. 2): too long a wave for
        Stokes theory at this depth; second-order generation after Madsen (1971) needs
        Ur < 8 pi^2 / 3.
      - Steepness H/L > 0.142 tanh(kd): beyond the breaking limit of Miche (1944).
      - H/d > ``height_depth_max``: depth-limited breaking (McCowan 1894).
      - The second harmonic of Eq. 1 above a/4, a = H/2: then eta'' = a - 4 a2 at the
        trough changes sign, the trough becomes a secondary crest, the expansion fails.
    """
    H, T, d = float(H), float(T), float(d)
    length = float(wavelength(T, d, g))
    messages = []
    ursell = float(ursell_number(H, length, d))
    if ursell > ursell_max:
        messages.append(
            f"Ursell number H L^2/d^3 = {ursell:.3g} exceeds {ursell_max:g}: the wave "
            f"is too long for Stokes theory at this depth (second-order generation "
            f"after Madsen 1971 needs Ur < 8 pi^2/3 = {8 * np.pi**2 / 3:.1f}); "
            f"cnoidal theory fits better"
        )
    steepness_max = 0.142 * np.tanh(2.0 * np.pi * d / length)
    if H / length > steepness_max:
        messages.append(
            f"Steepness H/L = {H / length:.3g} exceeds the Miche (1944) breaking limit "
            f"0.142 tanh(kd) = {steepness_max:.3g}: the wave breaks"
        )
    if H / d > height_depth_max:
        messages.append(
            f"Relative height H/d = {H / d:.3g} exceeds {height_depth_max:g} "
            f"(depth-limited breaking, McCowan 1894): Stokes theory needs H/d << 1"
        )
    harmonic = float(stokes2_harmonic_amplitude(H, T, d, g))
    if harmonic > 0.125 * H:
        messages.append(
            f"Second-harmonic amplitude {harmonic:.3g} m exceeds a/4 = "
            f"{0.125 * H:.3g} m: the Stokes profile grows a secondary crest in its "
            f"trough, beyond the reach of Stokes theory"
        )
    return messages


def warn_validity(
    H, T, d, g=GRAVITY, ursell_max=URSELL_MAX, height_depth_max=HEIGHT_DEPTH_MAX
):
    """:func:`check_validity`, each message emitted as a :class:`WaveValidityWarning`.

    Returns the messages.
    """
    messages = check_validity(H, T, d, g, ursell_max, height_depth_max)
    for message in messages:
        warnings.warn(message, WaveValidityWarning, stacklevel=2)
    return messages
