"""Focused wave groups (NewWave): the linear components of a spectrum phased so that their crests meet at one place
and time. NumPy only, SI units.

NewWave (Tromans, Anaturk & Hagemeijer 1991) is the most probable shape of a large linear crest of a sea of spectrum
S(f): the autocorrelation of the sea, scaled to the crest amplitude A. Discretised on the N frequencies f_i of an
irregular sea (``sphwarp.waves.irregular``: midpoints of N equal bands of [f_min, f_max]), component i has

    a_i = A S(f_i) / sum_j S(f_j),      phi_i = k_i x_f - omega_i t_f,

and with the irregular sea's convention eta_i = a_i cos(k_i x - omega_i t - phi_i) the linear elevation is

    eta(x, t) = sum_i a_i cos(k_i (x - x_f) - omega_i (t - t_f)),

whose crest at the focus (x_f, t_f) is sum_i a_i = A; away from the focus the group disperses (the components
travel at their own phase and group velocities), so the paddle, at x = 0, makes a long low group that sharpens
as it travels. Only the phases differ from an irregular sea: the first-order piston (Biesel per component), the
second-order paddle correction (``sphwarp.waves.irregular_second_order``, Madsen's condition per pair) and the
target with its ramp delayed by the group velocity are the irregular sea's. A component that the ramp (from
t = 0) would have had to start before t = 0 arrives at the focus reduced: the focus time must leave the slowest
component's travel time, t_f > t_r + x_f / c_g(f_max) (`focus_lead`).

Reference: Tromans, P. S., Anaturk, A. R. & Hagemeijer, P. (1991) "A new model for the kinematics of large ocean
waves - application as a design wave", Proc. 1st ISOPE, Edinburgh, 3, 64-71; Baldock, T. E., Swan, C. & Taylor,
P. H. (1996) "A laboratory study of nonlinear surface waves on water", Phil. Trans. R. Soc. Lond. A 354, 649-676
(focused groups made by a paddle this way).
"""

from __future__ import annotations

import numpy as np

from .dispersion import GRAVITY, angular_frequency, positive_array
from .irregular import JONSWAP_GAMMA, IrregularComponents, component_frequencies, components_of, jonswap_shape


def newwave_components(A, Tp, d, x_focus, t_focus, gamma=JONSWAP_GAMMA, n=64, f_range=(0.5, 2.5), g=GRAVITY):
    """The N = ``n`` components of a NewWave group of linear crest amplitude ``A`` [m] at ``x_focus`` [m],
    ``t_focus`` [s], from a JONSWAP spectrum of peak period ``Tp`` [s] (``gamma``; 1: Pierson-Moskowitz) over f in
    ``f_range`` times f_p, in depth ``d`` [m] (module docstring); as an irregular sea's (phases not random)."""
    A, Tp = float(positive_array("A", A)), float(positive_array("Tp", Tp))
    f, df = component_frequencies(Tp, n, f_range)
    shape = jonswap_shape(f, Tp, gamma, g)
    comp = components_of(f, df, A * shape / float(np.sum(shape)), np.zeros_like(f), d, g)
    phase = np.mod(comp.k * float(x_focus) - angular_frequency(1.0 / f) * float(t_focus), 2.0 * np.pi)
    return comp._replace(phase=phase)


def focus_lead(comp: IrregularComponents, x_focus: float, ramp_time: float, share: float = 0.99) -> float:
    """The earliest focus time [s] at ``x_focus`` [m] by which the components that carry ``share`` of the crest
    amplitude (sum a_i, from the low frequencies up) have all arrived: ramp_time + x_focus / c_g of the highest of
    them (module docstring)."""
    cum = np.cumsum(comp.amplitude) / float(np.sum(comp.amplitude))
    last = int(np.searchsorted(cum, share))
    slowest = float(np.min(comp.group_velocity[: last + 1]))
    return float(ramp_time) + float(x_focus) / slowest
