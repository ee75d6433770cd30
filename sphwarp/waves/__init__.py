"""Wave theory for the numerical wave flume: NumPy only, SI units, vectorised over x, t.

Linear dispersion; Stokes second-order (paper Eq. 1) and third-order (Fenton 1985)
elevation; second-order orbital velocity and a closed flume's return current; the Ursell number (Eq. 2) and
validity checks; piston wavemaker motion from the Biesel transfer function (Eq. 3), first order and second order
after Madsen (1971), and the first-order flap (Dean & Dalrymple 1991); the error measures of the objectives F_S /
F_T (normalisers, least-squares phase); a solitary wave and its piston after Goring (1978); irregular JONSWAP /
Pierson-Moskowitz seas, their first- and second-order piston signal, bound second-order waves and spectral
analysis; focused (NewWave) groups; the viscous decay of a progressive wave (Lamb interior, Hunt boundary layers)
and the kinematic viscosity of the artificial viscosity.
"""

from .dispersion import (
    GRAVITY,
    angular_frequency,
    celerity,
    depth_wavenumber,
    group_velocity,
    period_from_wavelength,
    wavelength,
    wavenumber,
)
from .error import (
    NORMALISERS,
    PHASES,
    first_harmonic_phase,
    fitted_phase_shift,
    relative_rms,
    rms,
    wave_normaliser,
)
from .flap import flap_angle, flap_stroke, flap_transfer
from .focused import focus_lead, newwave_components
from .irregular import (
    JONSWAP_GAMMA,
    IrregularComponents,
    irregular_elevation,
    irregular_piston_motion,
    jonswap_components,
    jonswap_shape,
    spectral_wave_parameters,
    welch_spectrum,
)
from .irregular_second_order import (
    SecondOrderPairs,
    bound_elevation,
    pair_transfer_functions,
    second_order_pairs,
    second_order_piston_motion,
)
from .solitary import (
    SOLITARY_HEIGHT_DEPTH_MAX,
    SolitaryWave,
    solitary_arrival_time,
    solitary_elevation,
    solitary_piston_displacement,
    solitary_piston_velocity,
    solitary_wave,
)
from .stokes import (
    StokesCoefficients,
    stokes2_elevation,
    stokes2_harmonic_amplitude,
    stokes2_velocity,
    stokes3_coefficients,
    stokes3_elevation,
    stokes3_wavenumber,
    stokes_return_current,
)
from .validity import WaveValidityWarning, check_validity, ursell_number, warn_validity
from .viscous_decay import ViscousDecay, artificial_viscosity_nu, fit_spatial_decay, viscous_wave_decay
from .wavemaker import (
    piston_displacement_linear,
    piston_displacement_madsen2,
    piston_second_harmonic_madsen,
    piston_stroke,
    piston_transfer,
    piston_velocity_linear,
    piston_velocity_madsen2,
    ramp_half_cosine,
)

__all__ = [
    "flap_angle",
    "flap_stroke",
    "flap_transfer",
    "focus_lead",
    "newwave_components",
    "JONSWAP_GAMMA",
    "IrregularComponents",
    "irregular_elevation",
    "irregular_piston_motion",
    "jonswap_components",
    "jonswap_shape",
    "spectral_wave_parameters",
    "welch_spectrum",
    "SecondOrderPairs",
    "bound_elevation",
    "pair_transfer_functions",
    "second_order_pairs",
    "second_order_piston_motion",
    "SOLITARY_HEIGHT_DEPTH_MAX",
    "SolitaryWave",
    "solitary_arrival_time",
    "solitary_elevation",
    "solitary_piston_displacement",
    "solitary_piston_velocity",
    "solitary_wave",
    "NORMALISERS",
    "PHASES",
    "first_harmonic_phase",
    "fitted_phase_shift",
    "relative_rms",
    "rms",
    "wave_normaliser",
    "GRAVITY",
    "StokesCoefficients",
    "WaveValidityWarning",
    "angular_frequency",
    "celerity",
    "check_validity",
    "depth_wavenumber",
    "group_velocity",
    "period_from_wavelength",
    "piston_displacement_linear",
    "piston_displacement_madsen2",
    "piston_second_harmonic_madsen",
    "piston_stroke",
    "piston_transfer",
    "piston_velocity_linear",
    "piston_velocity_madsen2",
    "ramp_half_cosine",
    "stokes2_elevation",
    "stokes2_harmonic_amplitude",
    "stokes2_velocity",
    "stokes_return_current",
    "stokes3_coefficients",
    "stokes3_elevation",
    "stokes3_wavenumber",
    "ursell_number",
    "ViscousDecay",
    "artificial_viscosity_nu",
    "fit_spatial_decay",
    "viscous_wave_decay",
    "warn_validity",
    "wavelength",
    "wavenumber",
]
