"""Tests of sphwarp.waves against independently known values.

Each tolerance comes with the reason for its size.
"""

import warnings

import numpy as np
import pytest
from scipy.optimize import brentq

from sphwarp import waves

G = 9.81
# The paper's wave (Sect. 5): H = 0.1 m, L = 2 m, d = 1.2 m.
PAPER_H, PAPER_L, PAPER_D = 0.1, 2.0, 1.2
PAPER_T = waves.period_from_wavelength(PAPER_L, PAPER_D)


def period_samples(count=4096):
    """Fractions of one period, endpoint excluded: means and FFTs on them are exact."""
    return np.arange(count) / count


def harmonic_amplitudes(signal):
    """Fourier amplitudes c_n over whole periods: signal = sum_n Re(c_n e^(i n psi))."""
    return 2.0 * np.fft.rfft(signal) / signal.size


# --- dispersion -----------------------------------------------------------------------


def test_wavenumber_deep_water_limit():
    # kd = 4000: tanh(kd) == 1 in double precision, so k = omega^2/g up to rounding.
    omega = 2 * np.pi / 1.0
    assert waves.wavenumber(1.0, 1000.0) == pytest.approx(omega**2 / G, rel=1e-14)


def test_wavenumber_shallow_water_limit():
    # x tanh x = y with x = kd gives x = sqrt(y) (1 + y/6 + O(y^2)), y = omega^2 d / g =
    # 4e-5 here: k / (omega / sqrt(g d)) - 1 equals y/6 to within y^2.
    T, d = 100.0, 0.1
    omega = 2 * np.pi / T
    y = omega**2 * d / G
    ratio = waves.wavenumber(T, d) / (omega / np.sqrt(G * d))
    assert abs(ratio - 1 - y / 6) < y**2


def test_wavenumber_tabulated_value_and_residual():
    # T = 1.13 s in d = 1.2 m is the paper's L ~ 2.0 m wave (to 1 %, the rounding of T);
    # substituting k back into omega^2 = g k tanh(kd) must hold to 1e-10 (Newton
    # converges to rounding).
    k = waves.wavenumber(1.13, 1.2)
    assert 2 * np.pi / k == pytest.approx(2.0, rel=1e-2)
    omega = 2 * np.pi / 1.13
    assert abs(G * k * np.tanh(k * 1.2) / omega**2 - 1) < 1e-10


def test_wavenumber_against_bracketing_root_finder():
    # An independent solver (Brent's method, xtol 1e-15) over shallow to deep water, and
    # broadcasting.
    periods = np.array([0.5, 1.13, 3.0, 12.0])[:, None]
    depths = np.array([0.05, 1.2, 30.0])
    k = waves.wavenumber(periods, depths)
    assert k.shape == (4, 3)
    for i, T in enumerate(periods[:, 0]):
        for j, d in enumerate(depths):

            def residual(kk, d=d, omega=2 * np.pi / T):
                return G * kk * np.tanh(kk * d) - omega**2

            reference = brentq(residual, 1e-8, 100.0, xtol=1e-15)
            assert k[i, j] == pytest.approx(reference, rel=1e-12)


def test_celerity_and_group_velocity_limits():
    # Deep water: c = g/omega and c_g = c/2; shallow: c = c_g = sqrt(g d) up to (kd)^2 /
    # 2 = 2e-5 (T = 100 s, d = 0.1 m).
    assert waves.celerity(1.0, 1000.0) == pytest.approx(G / (2 * np.pi), rel=1e-14)
    assert waves.group_velocity(1.0, 1000.0) == pytest.approx(
        G / (4 * np.pi), rel=1e-14
    )
    assert waves.celerity(100.0, 0.1) == pytest.approx(np.sqrt(G * 0.1), rel=1e-4)
    assert waves.group_velocity(100.0, 0.1) == pytest.approx(np.sqrt(G * 0.1), rel=1e-4)
    assert waves.wavelength(2.0, 3.0) == pytest.approx(
        waves.celerity(2.0, 3.0) * 2.0, rel=1e-14
    )


def test_invalid_input_raises():
    with pytest.raises(ValueError):
        waves.wavenumber(-1.0, 1.0)
    with pytest.raises(ValueError):
        waves.wavenumber(1.0, np.array([1.0, 0.0]))


# --- the paper's wave and the Biesel transfer function --------------------------------


def test_paper_wave_period_and_stroke():
    # Hand computation: kd = 2 pi 1.2 / 2 = 3.76991, tanh kd = 0.998934, T = sqrt(2 pi L
    # / (g tanh kd)) = 1.13240 s; H/S = 2 (cosh 2kd - 1)/(sinh 2kd + 2kd) = 1.98199, S =
    # 0.050454 m. Tolerance 1e-5: the digits kept by hand.
    assert PAPER_T == pytest.approx(1.13240, rel=1e-5)
    # Round trip through the dispersion solver.
    assert waves.wavelength(PAPER_T, PAPER_D) == pytest.approx(PAPER_L, rel=1e-12)
    assert waves.piston_stroke(PAPER_H, PAPER_T, PAPER_D) == pytest.approx(
        0.050454, rel=1e-5
    )


def test_biesel_limits_and_paper_form():
    # H/S = kd (1 + O((kd)^4)) in shallow water (series of 2 tanh x / (1 + 2x / sinh
    # 2x)), 2 in deep water.
    assert waves.piston_transfer(1e-3) == pytest.approx(1e-3, rel=1e-11)
    assert waves.piston_transfer(50.0) == pytest.approx(2.0, rel=1e-14)
    kd = np.linspace(0.05, 6.0, 50)
    paper_eq3 = 2 * (np.cosh(2 * kd) - 1) / (np.sinh(2 * kd) + 2 * kd)
    np.testing.assert_allclose(waves.piston_transfer(kd), paper_eq3, rtol=1e-12)


# --- Stokes second order --------------------------------------------------------------


def test_stokes2_reduces_to_linear_and_has_zero_mean():
    # At H = 1e-6 m the second harmonic is k a B22 ~ 8e-7 of the first: linear to 1e-6
    # relative.
    t = period_samples() * PAPER_T
    H = 1e-6
    eta = waves.stokes2_elevation(0.3, t, H, PAPER_T, PAPER_D)
    k = waves.wavenumber(PAPER_T, PAPER_D)
    linear = 0.5 * H * np.cos(k * 0.3 - 2 * np.pi * t / PAPER_T)
    assert np.max(np.abs(eta - linear)) < 1e-6 * 0.5 * H
    # Mean over a period: zero up to rounding of a sum of 4096 terms of size 0.05 m.
    eta = waves.stokes2_elevation(0.3, t, PAPER_H, PAPER_T, PAPER_D)
    assert abs(np.mean(eta)) < 1e-15


def test_stokes2_second_harmonic_matches_hand_computation():
    # Hand computation for the paper's wave: sinh kd = 21.6765, cosh kd = 21.6996, cosh
    # 2kd = 940.95, cosh kd (2 + cosh 2kd) / (4 sinh^3 kd) = 0.50213; a2 = k a^2 *
    # 0.50213 = pi * 0.05^2 * 0.50213 = 3.9437e-3 m. Read from the elevation by FFT over
    # one period at x = 0; tolerance 1e-4: the hand digits.
    t = period_samples() * PAPER_T
    eta = waves.stokes2_elevation(0.0, t, PAPER_H, PAPER_T, PAPER_D)
    amplitudes = harmonic_amplitudes(eta)
    assert amplitudes[1].real == pytest.approx(0.05, rel=1e-12)
    assert amplitudes[2].real == pytest.approx(3.9437e-3, rel=1e-4)
    assert waves.stokes2_harmonic_amplitude(PAPER_H, PAPER_T, PAPER_D) == pytest.approx(
        3.9437e-3, rel=1e-4
    )


def test_stokes2_broadcasts_over_x_and_t():
    x = np.linspace(0.0, 4.0, 7)[:, None]
    t = np.linspace(0.0, 2.0, 5)
    eta = waves.stokes2_elevation(x, t, PAPER_H, PAPER_T, PAPER_D)
    assert eta.shape == (7, 5)
    assert eta[3, 2] == pytest.approx(
        waves.stokes2_elevation(x[3, 0], t[2], PAPER_H, PAPER_T, PAPER_D), rel=1e-14
    )


# --- Stokes third order ---------------------------------------------------------------


def _surface_residual(H, T=1.13, d=1.2):
    """max |eta_t + u eta_x - w| at z = eta(x) over a wavelength (kinematic free-surface condition), with eta
    from Eq. 1 and (u, w) from stokes2_velocity; derivatives by central differences."""
    x, t, e = np.linspace(0.0, 2.0, 2001), 0.3, 1e-6
    eta = waves.stokes2_elevation(x, t, H, T, d)
    eta_t = (waves.stokes2_elevation(x, t + e, H, T, d) - waves.stokes2_elevation(x, t - e, H, T, d)) / (2 * e)
    eta_x = (waves.stokes2_elevation(x + e, t, H, T, d) - waves.stokes2_elevation(x - e, t, H, T, d)) / (2 * e)
    u, w = waves.stokes2_velocity(x, eta, t, H, T, d)
    return np.abs(eta_t + u * eta_x - w).max()


def test_stokes2_velocity_satisfies_the_surface_condition_to_second_order():
    """A second-order solution leaves an O(H^3) residual in the kinematic surface condition: halving H divides
    it by 8 (a wrong second-order velocity coefficient leaves O(H^2): a factor 4). Tolerance [7, 9]: the
    O(H^4) terms shift the ratio by a few % at these steepnesses."""
    r = [_surface_residual(H) for H in (0.04, 0.02, 0.01)]
    assert 7.0 < r[0] / r[1] < 9.0 and 7.0 < r[1] / r[2] < 9.0


def test_stokes2_velocity_is_irrotational_and_divergence_free_with_linear_limits():
    """du/dz = dw/dx and du/dx + dw/dz = 0 (a potential flow) at interior points, to finite-difference accuracy;
    deep water, small H: the largest u at the surface is a omega (linear theory, cosh kz / sinh kd -> 1)."""
    H, T, d, e = 0.1, 1.13, 1.2, 1e-5
    x, z, t = np.linspace(0.0, 2.0, 41), -0.4, 0.7
    u = lambda x, z: waves.stokes2_velocity(x, z, t, H, T, d)[0]  # noqa: E731
    w = lambda x, z: waves.stokes2_velocity(x, z, t, H, T, d)[1]  # noqa: E731
    curl = (u(x, z + e) - u(x, z - e)) / (2 * e) - (w(x + e, z) - w(x - e, z)) / (2 * e)
    div = (u(x + e, z) - u(x - e, z)) / (2 * e) + (w(x, z + e) - w(x, z - e)) / (2 * e)
    scale = np.abs((u(x + e, z) - u(x - e, z)) / (2 * e)).max()
    assert np.abs(curl).max() < 1e-6 * scale and np.abs(div).max() < 1e-6 * scale
    Tdeep, a = 0.8, 1e-4  # kd = 6 at d = 1.2: tanh 1 - 1e-5
    omega = 2 * np.pi / Tdeep
    uu, _ = waves.stokes2_velocity(0.0, 0.0, np.linspace(0, Tdeep, 401), 2 * a, Tdeep, d)
    assert uu.max() == pytest.approx(a * omega, rel=1e-3)


def test_return_current_cancels_the_stokes_drift():
    """A closed flume carries no net mass: the depth integral of the second-order Stokes drift
    u_s(z) = a^2 omega k cosh 2k(z+d) / (2 sinh^2 kd) (Dean & Dalrymple Sect. 10.4) plus U d is zero."""
    H, T, d = 0.1, 1.13, 1.2
    k, omega, a = waves.wavenumber(T, d), 2 * np.pi / T, H / 2
    z = np.linspace(-d, 0.0, 20001)
    drift = a**2 * omega * k * np.cosh(2 * k * (z + d)) / (2 * np.sinh(k * d) ** 2)
    flux = np.sum(0.5 * (drift[1:] + drift[:-1]) * np.diff(z))
    assert waves.stokes_return_current(H, T, d) * d == pytest.approx(-flux, rel=1e-6)


def test_stokes3_coefficients_match_fenton_forms_and_limits():
    # The tanh-based forms used in the code against Fenton's (1985) Table 1 in S = sech
    # 2kd: equal up to rounding of the hyperbolic functions (1e-12 relative).
    kd = np.linspace(0.2, 5.0, 40)
    S = 1 / np.cosh(2 * kd)
    c = waves.stokes3_coefficients(kd)
    np.testing.assert_allclose(
        c.B22, (1 + 2 * S) / (2 * (1 - S)) / np.tanh(kd), rtol=1e-12
    )
    np.testing.assert_allclose(
        c.B31, -3 * (1 + 3 * S + 3 * S**2 + 2 * S**3) / (8 * (1 - S) ** 3), rtol=1e-12
    )
    np.testing.assert_allclose(
        c.C2, np.sqrt(np.tanh(kd)) * (2 + 7 * S**2) / (4 * (1 - S) ** 2), rtol=1e-12
    )
    np.testing.assert_allclose(c.D2, -0.5 * np.sqrt(1 / np.tanh(kd)), rtol=1e-12)
    # Deep water (Stokes 1847): eta k = eps cos + eps^2/2 cos 2 + 3/8 eps^3 cos 3, c^2
    # k/g = 1 + eps^2.
    deep = waves.stokes3_coefficients(40.0)
    assert (deep.B22, deep.B31, deep.C0, deep.C2) == pytest.approx(
        (0.5, -0.375, 1.0, 0.5), rel=1e-14
    )


@pytest.mark.parametrize("zero_current", ["mass_transport", "eulerian"])
def test_stokes3_dispersion_relation(zero_current):
    # The returned k satisfies Fenton's relation c (k/g)^(1/2) = C0 + eps^2 C to 1e-12
    # (iteration stops at 1e-13); as H -> 0 it is the linear k (difference O(eps^2) ~
    # 1e-12 at H = 1e-6 m).
    H, T, d = 0.15, 1.5, 0.8
    k = waves.stokes3_wavenumber(H, T, d, zero_current)
    c = waves.stokes3_coefficients(k * d)
    correction = c.C2 + (c.D2 / (k * d) if zero_current == "mass_transport" else 0.0)
    speed = 2 * np.pi / T / k * np.sqrt(k / G)
    assert speed == pytest.approx(c.C0 + (k * H / 2) ** 2 * correction, rel=1e-12)
    assert waves.stokes3_wavenumber(1e-6, T, d, zero_current) == pytest.approx(
        waves.wavenumber(T, d), rel=1e-10
    )


def test_stokes3_deep_water_dispersion_is_stokes_1847():
    # Deep water, both current definitions coincide (D2/kd -> 0): omega / sqrt(g k) = 1
    # + eps^2/2. Here kd = 310, so the mass-transport term eps^2 D2/kd = -0.038 / 620 =
    # -6e-5: tolerance 1e-4.
    H, T, d = 0.1, 1.0, 80.0
    k = waves.stokes3_wavenumber(H, T, d)
    assert 2 * np.pi / T / np.sqrt(G * k) == pytest.approx(
        1 + (k * H / 2) ** 2 / 2, rel=1e-4
    )


@pytest.mark.parametrize(
    "H, T, d",
    [
        (PAPER_H, PAPER_T, PAPER_D),
        (0.25, PAPER_T, PAPER_D),
        (0.05, 2.0, 0.5),
        (0.3, 3.0, 2.0),
    ],
)
def test_stokes3_crest_to_trough_is_H(H, T, d):
    # Valid waves, without a secondary crest, so theta = 0 and pi are the extremes.
    # Sampled on a grid offset from the crest, so the extremes are found, not hit by
    # construction: the sampling error is eta'' dx^2 / 2 < 1e-9 m for 20001 points over
    # one wavelength.
    assert waves.check_validity(H, T, d) == []
    length = 2 * np.pi / waves.stokes3_wavenumber(H, T, d)
    x = (np.arange(20001) + 0.37) / 20001 * length
    eta = waves.stokes3_elevation(x, 0.0, H, T, d)
    assert np.max(eta) - np.min(eta) == pytest.approx(H, abs=1e-6)
    assert abs(np.mean(eta)) < 1e-12


def test_stokes3_approaches_stokes2_for_small_steepness():
    # Stokes-3 minus Stokes-2 is O(eps^3) in amplitude plus an O(eps^2) frequency shift
    # accumulated over the one period compared: the relative difference must fall like
    # eps^2 (factor 4 per halving of H).
    t = period_samples(1024) * PAPER_T
    differences = []
    for H in (4e-3, 2e-3, 1e-3):
        eta2 = waves.stokes2_elevation(0.0, t, H, PAPER_T, PAPER_D)
        eta3 = waves.stokes3_elevation(0.0, t, H, PAPER_T, PAPER_D)
        differences.append(np.max(np.abs(eta3 - eta2)) / (H / 2))
    eps = np.pi * 1e-3 / 2
    assert differences[-1] < 10 * eps**2
    assert differences[0] / differences[1] == pytest.approx(4, rel=0.05)
    assert differences[1] / differences[2] == pytest.approx(4, rel=0.05)


# --- Ursell number and validity warnings ----------------------------------------------


def test_ursell_number_of_paper_wave():
    # 0.1 * 2^2 / 1.2^3 = 0.4 / 1.728, exact up to rounding.
    assert waves.ursell_number(PAPER_H, PAPER_L, PAPER_D) == pytest.approx(
        0.4 / 1.728, rel=1e-14
    )


def topics(messages):
    return {message.split()[0] for message in messages}


def test_validity_quiet_for_paper_wave():
    assert waves.check_validity(PAPER_H, PAPER_T, PAPER_D) == []
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert waves.warn_validity(PAPER_H, PAPER_T, PAPER_D) == []


def test_validity_flags_steep_wave_only():
    # H/L = 0.15 > 0.142 tanh(3.77) = 0.1418, while Ur = 0.69, H/d = 0.25, a2/a = 0.237
    # < 1/4.
    assert topics(waves.check_validity(0.3, PAPER_T, PAPER_D)) == {"Steepness"}
    assert waves.check_validity(0.28, PAPER_T, PAPER_D) == []


def test_validity_flags_long_shallow_wave():
    # T = 10 s, d = 1 m: L = 31 m, Ur = 98 and a2/a = 0.9; steepness and H/d are fine.
    assert topics(waves.check_validity(0.1, 10.0, 1.0)) == {"Ursell", "Second-harmonic"}


def test_validity_ursell_threshold():
    # Ur is linear in H: just above and just below the limit of 10 (T = 3 s, d = 1 m, L
    # = 8.7 m).
    length = waves.wavelength(3.0, 1.0)
    height_at_limit = 10.0 / length**2
    assert "Ursell" in topics(waves.check_validity(1.01 * height_at_limit, 3.0, 1.0))
    assert "Ursell" not in topics(
        waves.check_validity(0.99 * height_at_limit, 3.0, 1.0)
    )


def test_validity_flags_height_over_depth():
    # H/d = 0.8 > 0.78 (McCowan). In shallow water Miche's limit 0.142 tanh(kd) L tends
    # to 0.142 * 2 pi d = 0.89 d, so the steepness check stays quiet (Ursell and the
    # second harmonic fire, as for any such wave).
    messages = waves.check_validity(0.8, 20.0, 1.0)
    assert "Relative" in topics(messages)
    assert "Steepness" not in topics(messages)


def test_warn_validity_emits_warnings():
    with pytest.warns(waves.WaveValidityWarning, match="Miche"):
        waves.warn_validity(0.3, PAPER_T, PAPER_D)


# --- piston motion --------------------------------------------------------------------


@pytest.mark.parametrize(
    "displacement, velocity",
    [
        (waves.piston_displacement_linear, waves.piston_velocity_linear),
        (waves.piston_displacement_madsen2, waves.piston_velocity_madsen2),
    ],
)
def test_piston_velocity_is_derivative_of_displacement(displacement, velocity):
    # Central difference, step 1e-6 s: truncation X''' h^2 / 6 ~ 1e-11 m/s, rounding eps
    # X / h ~ 1e-11 m/s.
    t = np.linspace(-0.5, 5 * PAPER_T, 997)  # before, through and after the 2 T ramp
    h = 1e-6
    numeric = (
        displacement(t + h, PAPER_H, PAPER_T, PAPER_D, phase=0.4)
        - displacement(t - h, PAPER_H, PAPER_T, PAPER_D, phase=0.4)
    ) / (2 * h)
    np.testing.assert_allclose(
        velocity(t, PAPER_H, PAPER_T, PAPER_D, phase=0.4), numeric, rtol=0, atol=1e-8
    )


def test_ramp_starts_at_zero_and_reaches_full_stroke():
    ramp, rate = waves.ramp_half_cosine(np.array([-1.0, 0.0, 1.0, 2.0, 3.0]), 2.0)
    # Exactly 0 up to the start; 1/2 at mid-ramp up to cos(pi/2), which rounds to 6e-17.
    np.testing.assert_allclose(ramp, [0.0, 0.0, 0.5, 1.0, 1.0], rtol=0, atol=1e-16)
    assert ramp[0] == ramp[1] == 0.0
    assert rate[0] == rate[1] == rate[3] == rate[4] == 0.0
    assert rate[2] == pytest.approx(np.pi / 4, rel=1e-15)
    for displacement, velocity in [
        (waves.piston_displacement_linear, waves.piston_velocity_linear),
        (waves.piston_displacement_madsen2, waves.piston_velocity_madsen2),
    ]:
        assert displacement(
            np.array([-0.3, 0.0]), PAPER_H, PAPER_T, PAPER_D, phase=1.0
        ).tolist() == [0.0, 0.0]
        assert velocity(
            np.array([-0.3, 0.0]), PAPER_H, PAPER_T, PAPER_D, phase=1.0
        ).tolist() == [0.0, 0.0]
    # After the ramp, X = (S/2) sin(omega t) exactly; at t = T/4 + 3 T it is S/2.
    stroke = waves.piston_stroke(PAPER_H, PAPER_T, PAPER_D)
    assert waves.piston_displacement_linear(
        3.25 * PAPER_T, PAPER_H, PAPER_T, PAPER_D
    ) == pytest.approx(stroke / 2)
    # ramp_time=0: no ramp, the full velocity from t = 0.
    v0 = waves.piston_velocity_linear(0.0, PAPER_H, PAPER_T, PAPER_D, ramp_time=0.0)
    assert v0 == pytest.approx(stroke / 2 * 2 * np.pi / PAPER_T, rel=1e-14)


def test_madsen2_harmonics():
    # After the ramp the signal holds exactly two harmonics: S/2 at omega and X2 at 2
    # omega (FFT over 3 periods). Hand computation of X2 for the paper's wave: H^2/(32
    # d) = 2.6042e-4 m, 3 cosh kd / sinh^3 kd = 0.0063913, 2 / m1 = 1.00909, X2 =
    # 2.6042e-4 * (0.0063913 - 1.00909) = -2.6112e-4 m (tolerance 1e-4: hand digits).
    t = 3 * PAPER_T + 3 * PAPER_T * period_samples(3 * 512)
    x = waves.piston_displacement_madsen2(t, PAPER_H, PAPER_T, PAPER_D)
    amplitudes = harmonic_amplitudes(x)  # sin(n omega t) appears as -imag of c_(3n)
    assert -amplitudes[3].imag == pytest.approx(
        waves.piston_stroke(PAPER_H, PAPER_T, PAPER_D) / 2, rel=1e-12
    )
    assert -amplitudes[6].imag == pytest.approx(-2.6112e-4, rel=1e-4)
    assert np.max(np.abs(np.delete(amplitudes, [3, 6]))) < 1e-15


def test_madsen2_shallow_water_limit():
    # Long-wave limit, H^2/(32 d) (3/(kd)^3 - 2/kd): 3/(kd)^3 carries the flux of the
    # bound second harmonic, -2/kd cancels the flux d/dt(X1 eta1) of the moving paddle
    # (volume balance Q = d/dt[X (d + eta)]). The next term of the series is -kd/5,
    # relative (kd)^4/15 ~ 1e-7 at kd ~ 0.03: tolerance (kd)^4.
    H, T, d = 0.01, 50.0, 0.5
    kd = waves.wavenumber(T, d) * d
    expected = H**2 / (32 * d) * (3 / kd**3 - 2 / kd)
    assert waves.piston_second_harmonic_madsen(H, T, d) == pytest.approx(
        expected, rel=kd**4
    )
