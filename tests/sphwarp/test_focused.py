"""Focused wave groups (NewWave, `wave.theory: focused`): the components and the piston signal against an
independent NumPy construction (tests/reference/newwave_linear.py), the metrics on the target itself, the config's
refusals and validate's warnings, and (slow) a coarse SPH group against the linear group at its focus."""

import numpy as np
import pytest
from helpers import ROOT, one_error_line, sphwarp_cli
from reference.newwave_linear import elevation as reference_elevation
from reference.newwave_linear import newwave

from sphwarp.api import build_scene, derive, load_config, run_case
from sphwarp.cases.flume import FlumeCase
from sphwarp.config.loader import ConfigError

FOCUSED = ROOT / "configs" / "flume" / "focused.yaml"
LINEAR = {"wave.generation": "linear"}
A, D, XF, TF = 0.05, 0.4, 1.5, 5.5  # the config's crest, depth and focus


def _case(over=None):
    cfg = load_config(FOCUSED, {**LINEAR, **(over or {})})
    return cfg, FlumeCase(cfg, derive(cfg), None)


def _reference(case):
    w = case.cfg.wave
    return newwave(A, case.T, D, XF, TF, gamma=3.3, n=w.components, r_lo=w.f_range[0], r_hi=w.f_range[1])


def test_components_are_the_newwave_group():
    """Frequencies, amplitudes A S_i / sum S and wavenumbers equal the reference's (rel 1e-9); the phases put every
    crest at (x_f, t_f): k_i x_f - omega_i t_f - phi_i = 0 mod 2 pi; the linear target at x_f is the reference's
    after the components have arrived (within 1e-6 A from 4.5 s, the ramp's delay being over), A at t_f."""
    _, case = _case()
    comp, ref = case.target.components, _reference(case)
    np.testing.assert_allclose(comp.f, ref["f"], rtol=1e-12)
    np.testing.assert_allclose(comp.amplitude, ref["a"], rtol=1e-9)
    np.testing.assert_allclose(comp.k, ref["k"], rtol=1e-9)
    assert comp.amplitude.sum() == pytest.approx(A, rel=1e-12)
    arg = np.mod(comp.k * XF - 2 * np.pi * comp.f * TF - comp.phase + np.pi, 2 * np.pi) - np.pi
    np.testing.assert_allclose(arg, 0.0, atol=1e-9)
    t = np.arange(4.5, 7.5, 0.01)
    np.testing.assert_allclose(case.target.elevation(XF, t), reference_elevation(ref, XF, t), atol=1e-6 * A)
    assert case.target.elevation(XF, TF) == pytest.approx(A, rel=1e-6)


def test_the_group_focuses_at_x_f_t_f():
    """Over x in [0, 3] m and t in [0, 7.5] s the linear target's highest crest stands at (x_f, t_f) (grid 0.05 m,
    0.01 s), and the group's highest crest at each x rises from 0.5 m to x_f and falls past it to 2.5 m (from
    0.81 A: a JONSWAP group of gamma 3.3 is narrow and disperses slowly)."""
    _, case = _case()
    xs, t = np.arange(0.0, 3.0001, 0.05), np.arange(0.0, 7.5, 0.01)
    eta = np.array([case.target.elevation(x, t) for x in xs])
    i, j = np.unravel_index(np.argmax(eta), eta.shape)
    assert xs[i] == pytest.approx(XF, abs=0.026) and t[j] == pytest.approx(TF, abs=0.006)
    crest = eta.max(axis=1)
    rise, fall = (xs > 0.49) & (xs < XF + 1e-9), (xs > XF - 1e-9) & (xs < 2.51)
    assert np.all(np.diff(crest[rise]) > 0) and np.all(np.diff(crest[fall]) < 0) and crest[rise][0] < 0.85 * A


def test_piston_is_biesel_per_component_in_phase_with_the_group_at_the_paddle():
    """After its ramp (one peak period) the piston's displacement is sum_i (S_i/2) sin(omega_i (t - t_f) + k_i x_f),
    the reference's half strokes, its velocity in phase with the reference group's elevation at x = 0 (rel 1e-9 of
    the largest excursion); from rest at t = 0."""
    cfg, case = _case()
    motion = build_scene(cfg, derived=derive(cfg)).motions[0]
    ref = _reference(case)
    t = np.arange(case.T, cfg.tmax, 0.005)
    want = np.sin(np.outer(t - TF, ref["omega"]) + ref["k"] * XF) @ ref["half_stroke"]
    got = motion.displacement(t)[:, 0]
    np.testing.assert_allclose(got, want, atol=1e-9 * np.abs(want).max())
    assert motion.displacement(np.array([0.0]))[0, 0] == 0.0 and motion.velocity(np.array([0.0]))[0, 0] == 0.0


def test_metrics_on_the_target_itself_and_the_window():
    """A gauge reading the target scores crest error 0, lag 0 and RMS error 0; the window at x_bar (x_f by
    default) is the group's passage t_f -+ 4 Tp, cut at the ramp's end and at tmax (a damping zone: no reflection
    cut); without the damping zone it ends when the fastest component is back from the beach toe."""
    cfg, case = _case()
    t = np.arange(0.0, cfg.tmax + 1e-9, cfg.gauges.interval)
    m = case.target.gauge_metrics(XF, t, case.target.elevation(XF, t))
    assert m["crest_error"] == 0.0 and m["crest_time_lag"] == 0.0 and m["rms_error"] == 0.0
    assert m["crest_time"] == pytest.approx(TF, abs=0.006) and m["crest"] == pytest.approx(A, rel=1e-3)
    assert case.windows.x_bar == XF and m["window"] == [pytest.approx(max(TF - 4 * case.T, case.T)), cfg.tmax]
    _, bare = _case({"flume.damping": None})
    back = TF + (2 * bare.layout.x_toe - 2 * XF) / bare.target.components.group_velocity.max()
    assert bare.target.t_window(XF)[1] == pytest.approx(min(back, cfg.tmax))


@pytest.mark.parametrize("over, message", [
    ({"wave.focus_x": None}, "wave.focus_x: a focused group needs where and when its crests meet"),
    ({"wave.focus_t": None}, "wave.focus_t: a focused group needs"),
    ({"wave.seed": 3}, "wave.seed: read by wave.theory irregular only"),
    ({"wave.focus_x": 9.0}, "wave.focus_x"),
    ({"wave.theory": "irregular"}, "wave.focus_x: read by wave.theory focused only"),
    ({"wave.generation": "goring"}, "goring makes a solitary wave; a focused group takes linear"),
    ({"flume.wavemaker": "flap"}, "flume.wavemaker: flap makes regular waves only"),
])
def test_config_refusals_name_the_key(over, message):
    with pytest.raises(ConfigError, match=message.replace("(", r"\(")):
        load_config(FOCUSED, over)


def test_validate_rows_and_warnings(capsys):
    """validate prints the group (crest, focus, steepness) and warns when the focus comes before the slow
    components can arrive, when the run ends before the group has passed, and at kp A > 0.1 with first-order
    generation."""
    code, out = sphwarp_cli(capsys, "validate", FOCUSED, "--device", "cpu")
    assert code == 0 and "focused (NewWave) group of a jonswap spectrum" in out and "crest A 0.05 m at x = 1.5 m" in out
    assert "warning" not in out, out
    code, out = sphwarp_cli(capsys, "validate", FOCUSED, "--device", "cpu", "--set", "wave.focus_t=3.0",
                            "--set", "tmax=3.5", "--set", "wave.generation=linear")
    assert code == 0 and "focus_t 3 s comes before" in out and "tmax 3.5 s ends before the group has passed" in out
    assert "steepness kp A = 0.157" in out
    code, out = sphwarp_cli(capsys, "validate", FOCUSED, "--device", "cpu", "--set", "wave.focus_x=-1")
    assert code == 2 and "wave.focus_x" in one_error_line(out)


@pytest.mark.slow
def test_sph_group_focuses_as_the_linear_group(tmp_path):
    """configs/flume/focused.yaml (dp 0.025 m, A/dp = 2, second-order piston) to 6.5 s, 1 s past the focus,
    against the reference's linear group at the focus gauge: the SPH crest comes within 0.1 Tp of t_f and the half
    crest-to-trough height (crest - deepest trough) / 2 within 10 % of the linear group's over the same window
    (the bound second-order waves raise the crest and lift the trough alike); against the second-order target the
    crest is within 12 % and the RMS error over the window below 0.12 A. Measured over the config's 7.5 s (2-core
    CPU, docs/physics.md): crest 0.0498 m at 5.47 s (-0.024 Tp), half height -5.2 % of the linear group's, crest
    -7.3 % of the second-order target's, RMS error 0.073 A."""
    s = run_case(FOCUSED, tmp_path, device="cpu",
                 overrides={"tmax": 6.5, "output.vtk": False, "output.frame_interval": 0.0})
    assert s["status"] == "completed", s["reason"]
    g = s["metrics"]["gauges"]["G1.5"]
    case = FlumeCase.from_run(tmp_path)
    t = np.arange(*g["window"], 0.01)
    lin = reference_elevation(_reference(case), XF, t)
    assert abs(g["crest_time"] - TF) < 0.1 * case.T, g
    assert 0.5 * (g["crest"] - g["trough"]) == pytest.approx(0.5 * (lin.max() - lin.min()), rel=0.10), g
    assert abs(g["crest_error"]) < 0.12 and g["rms_error"] < 0.12, g
