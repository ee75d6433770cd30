"""The wave flume in 3D: the layout (parts, side walls, the channel, hydrostatic start, the piston across the
width), mDBC ghost nodes of side walls and corners, the keys, and (slow) a narrow 3D flume against the 2D one, with
side walls and with periodic side boundaries, and with a flap between side walls (the flap's kinematics:
tests/sphwarp/test_flap3d.py; the rest of periodic y: tests/sphwarp/test_periodic.py)."""

import json
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest
from helpers import ROOT, read_vtp, sphwarp_cli

from sphwarp.api import build_scene, derive, load_config, run_case
from sphwarp.cases.flume import FlumeCase
from sphwarp.core.codes import CODE_FIXED, CODE_MOVING
from sphwarp.core.resources import estimate_particles
from sphwarp.solver import Solver

DP, W = 0.04, 0.16  # 4 dp across the channel
# configs/flume/quick.yaml made small: 2 m of flat bottom, a 1:1 beach, 0.08 m of freeboard, 2 layers
SMALL = {"dp": DP, "flume.length": 2.0, "flume.beach_slope": 1.0, "flume.freeboard": 0.08, "flume.layers": 2,
         "gauges.probes": [{"name": "P", "x": 0.6, "z": 0.2}], "gauges.height_spacing": None}


def _cfg(dim=3, **over):
    o = {**SMALL, **({"dim": 3, "flume.width": W} if dim == 3 else {}), **over}
    return load_config(ROOT / "configs" / "flume" / "quick.yaml", o)


def _scene(cfg):
    d = derive(cfg)
    return d, build_scene(cfg, derived=d)


def _parts(cfg):
    """The boundary particles of each part, from the scene's labels (forces on every part turn them on)."""
    names = ["bottom", "beach", "end_wall", "piston"] + (["side_walls"] if cfg.dim == 3 else [])
    cfg = load_config({**cfg.model_dump(exclude_none=True), "forces": {"bodies": [{"name": n, "part": n}
                                                                                 for n in names]}})
    sc = build_scene(cfg, derived=derive(cfg))
    labels = np.array(sc.part_names, dtype=object)[sc.part[sc.n_fluid:]]
    return {n: sc.positions[sc.n_fluid:][labels == n] for n in names}


def test_layout_of_a_3d_flume():
    """Every x-z part of the 2D flume repeats once per particle column across the channel (W / dp = 4), the
    bottom also under the side walls (4 + 2 L columns); the side walls are L layers at y < 0 and y > W over the
    whole length (from the bottom's back to its far end) and height (0 to the walls' top); the fluid fills the
    channel and nothing else, ny times the 2D fluid; the piston spans 0 < y < W and moves along x only, as the 2D
    piston does."""
    c2, c3 = _cfg(2), _cfg(3)
    (_, s2), (d3, s3) = _scene(c2), _scene(c3)
    p2, p3 = _parts(c2), _parts(c3)
    ny, L = round(W / DP), c3.flume.layers
    for name in ("beach", "end_wall", "piston"):
        assert len(p3[name]) == ny * len(p2[name]), name
        np.testing.assert_allclose(np.unique(p3[name][:, 1]), (np.arange(ny) + 0.5) * DP, atol=1e-12)
    assert len(p3["bottom"]) == (ny + 2 * L) * len(p2["bottom"])
    side = p3["side_walls"]
    lo, hi = p2["bottom"][:, 0].min(), p2["bottom"][:, 0].max()
    nx, nz = round((hi - lo) / DP) + 1, int(np.floor(d3.layout.top / DP + 1e-6))
    assert len(side) == 2 * L * nx * nz
    assert np.all((side[:, 1] < 0) | (side[:, 1] > W)) and np.all(side[:, 2] > 0)
    assert side[:, 1].min() == pytest.approx(-(L - 0.5) * DP) and side[:, 1].max() == pytest.approx(W + (L - 0.5) * DP)
    assert side[:, 0].min() == pytest.approx(lo) and side[:, 0].max() == pytest.approx(hi)
    # the fluid: inside the channel, the 2D fluid once per column
    f3 = s3.positions[: s3.n_fluid]
    assert s3.n_fluid == ny * s2.n_fluid
    assert np.all((f3[:, 1] > 0) & (f3[:, 1] < W) & (f3[:, 0] > 0) & (f3[:, 2] > 0))
    assert np.all(f3[:, 2] < c3.flume.depth)
    # every fluid and boundary particle lies inside the domain, the side walls' outer layer included
    lo_d, hi_d = np.asarray(d3.domain_min), np.asarray(d3.domain_max)
    assert np.all((s3.positions > lo_d) & (s3.positions < hi_d))
    # the piston moves along x as the 2D piston does
    t = np.linspace(0.0, 3.0, 301)
    m2, m3 = s2.motions[0], s3.motions[0]
    assert m3.displacement(t).shape == (301, 3)
    np.testing.assert_array_equal(m3.displacement(t)[:, [0, 2]], m2.displacement(t))
    np.testing.assert_array_equal(m3.velocity(t)[:, 1], 0.0)
    assert np.all(s3.types[s3.n_fluid:][np.isin(s3.positions[s3.n_fluid:, 1], p3["piston"][:, 1])] >= CODE_FIXED)
    assert np.count_nonzero(s3.types == CODE_MOVING) == len(p3["piston"])
    # the estimate validate prints (no particle built) within 3 % of the built scene
    est = sum(estimate_particles(c3, d3.layout)[:3])
    assert est == pytest.approx(len(s3.types), rel=0.03)


def test_hydrostatic_start_in_3d():
    """Fluid density from the Tait law of rho0 g (z_s - z) (z_s the still-water level), computed here by NumPy; the
    side walls beside the water carry the same law up to z_s and rho0 above it."""
    c3 = _cfg(3)
    d, sc = _scene(c3)
    rho0, g, gamma = 1000.0, 9.81, 7.0
    zs = d.layout.fill_depth
    x = sc.positions
    want = rho0 * (1.0 + rho0 * g * np.maximum(zs - x[:, 2], 0.0) / d.b) ** (1.0 / gamma)
    fl = slice(0, sc.n_fluid)
    np.testing.assert_allclose(sc.density[fl], want[fl], rtol=1e-12)
    wall = (x[:, 1] < 0) & (x[:, 0] > 0.5) & (x[:, 0] < 1.5) & (x[:, 2] > 0)
    assert wall.sum() > 50
    np.testing.assert_allclose(sc.density[wall], want[wall], rtol=1e-12)
    assert np.all(sc.density[wall & (x[:, 2] > zs)] == rho0)


def test_mdbc_ghosts_of_side_walls_and_corners():
    """mDBC: a side-wall particle mirrors through its wall face (offset (0, -2y, 0) at y < 0, (0, 2(W - y), 0) at
    y > W), a bottom particle under the channel through the bottom (0, 0, -2z), one under a side wall through the
    edge where bottom and wall meet ((0, -2y, -2z)), the piston through its face; none farther than 2h."""
    c3 = _cfg(3, **{"physics.boundary": "mdbc", "flume.layers": 4})
    d, sc = _scene(c3)
    x, off = sc.positions, sc.ghost_offset
    flat = (x[:, 0] > 0.2) & (x[:, 0] < c3.flume.length - 0.3)
    reach = np.linalg.norm(off, axis=1) > 0
    near = x[:, 1] < 0
    sel = flat & near & (x[:, 2] > 0) & (sc.types == CODE_FIXED)
    np.testing.assert_allclose(off[sel], np.stack([0 * x[sel, 1], -2 * x[sel, 1], 0 * x[sel, 1]], 1), atol=1e-12)
    sel = flat & (x[:, 1] > W) & (x[:, 2] > 0)
    np.testing.assert_allclose(off[sel & reach], np.stack([0 * x[sel & reach, 1], 2 * (W - x[sel & reach, 1]),
                                                           0 * x[sel & reach, 1]], 1), atol=1e-12)
    sel = flat & (x[:, 2] < 0) & (x[:, 1] > 0) & (x[:, 1] < W)
    np.testing.assert_allclose(off[sel], np.stack([0 * x[sel, 2], 0 * x[sel, 2], -2 * x[sel, 2]], 1), atol=1e-12)
    corner = flat & (x[:, 2] < 0) & near & reach
    assert corner.sum() > 20
    np.testing.assert_allclose(off[corner], np.stack([0 * x[corner, 2], -2 * x[corner, 1], -2 * x[corner, 2]], 1),
                               atol=1e-12)
    piston = sc.types == CODE_MOVING
    np.testing.assert_allclose(off[piston], np.stack([-2 * x[piston, 0], 0 * x[piston, 0], 0 * x[piston, 0]], 1),
                               atol=1e-12)
    assert np.all(np.linalg.norm(off, axis=1) <= 2 * d.support + 1e-12) and np.all(off[: sc.n_fluid] == 0)


def test_gauges_stand_on_the_centre_line():
    """Point gauges (x_bar among them), the profile and the probes without a y stand at y = W / 2; a given y is
    kept; a y outside the channel is refused naming the key."""
    c3 = _cfg(3, **{"gauges.points": [{"name": "G1", "x": 0.8}, {"name": "G2", "x": 1.0, "y": 0.05}]})
    d, sc = _scene(c3)
    case = FlumeCase(c3, d, sc)
    case.observers(Solver(c3, d, sc, device="cpu"), None)
    rec = case.record
    assert rec.point_names == ["G1", "G2", "x_bar"] and rec.point_y == [W / 2, 0.05, W / 2]
    assert rec.line_y == W / 2 and rec.probe_at["P"] == (0.6, W / 2, 0.2)
    with pytest.raises(ValueError, match=r"gauges.points\[0\].y: 0.3 m lies outside the channel"):
        _cfg(3, **{"gauges.points": [{"name": "G1", "x": 0.8, "y": 0.3}]})


def test_validate_reports_the_3d_count_and_cost(capsys):
    """`validate` of a 3D flume prints the built particle count (fluid + boundary) and the steps, particle-steps,
    neighbours and wall-time estimate."""
    c3 = _cfg(3)
    _, sc = _scene(c3)
    args = [f"{k}={json.dumps(v)}" for k, v in {**SMALL, "dim": 3, "flume.width": W}.items()]
    code, out = sphwarp_cli(capsys, "validate", ROOT / "configs" / "flume" / "quick.yaml",
                            *[a for kv in args for a in ("--set", kv)])
    assert code == 0, out
    assert f"{sc.n_fluid} fluid + {sc.n_boundary} boundary = {len(sc.types)}" in out
    neighbours = 4.0 / 3.0 * np.pi * (2 * c3.physics.coefh * np.sqrt(3.0)) ** 3  # quick.yaml's coefh 1.8: 2h = 6.2 dp
    assert f"(~{neighbours:.0f} neighbours a particle in the bulk)" in out and "wall time (estimate)  cpu ~" in out


@pytest.mark.parametrize("dim, r", [(2, 5.09), (3, 2.6), (3, 3.46), (3, 4.16)])
def test_neighbour_count_of_the_cost_estimate(dim, r):
    """`lattice_neighbours`, which scales the cost estimate, is the number of lattice points of spacing 1 within
    the radius r = 2h / dp of a point, counted here, within 10 % (the ball's volume against its points)."""
    from sphwarp.core.derived import lattice_neighbours

    k = np.arange(-6, 7)
    grid = np.stack(np.meshgrid(*[k] * dim), -1).reshape(-1, dim)
    counted = np.count_nonzero(np.linalg.norm(grid, axis=1) <= r) - 1  # not the point itself
    assert lattice_neighbours(dim, r) == pytest.approx(counted, rel=0.10)


def test_width_keys():
    """flume.width: refused in 2D, required in 3D, each with the key named."""
    with pytest.raises(ValueError, match="flume.width: a 2D flume has no width"):
        _cfg(2, **{"flume.width": 0.2})
    with pytest.raises(ValueError, match="flume.width: a 3D flume needs the width"):
        load_config(ROOT / "configs" / "flume" / "quick.yaml", {**SMALL, "dim": 3})


# ------------------------------------------------------------------------------------------------
# a narrow 3D flume against the 2D flume

def _gauge(run, name):
    with h5py.File(run / "run.h5", "r") as f:
        return f[f"gauges/{name}/time"][:], f[f"gauges/{name}/elevation"][:]


@pytest.mark.slow
def test_narrow_3d_flume_reproduces_the_2d_wave(tmp_path):
    """A channel 4 dp wide between side walls makes the 2D flume's wave at the same dp and h (3D coefh 0.75, 2D
    coefh 0.75 sqrt(3/2): h = 1.30 dp in both), with mDBC (3 layers) and Fourtakas diffusion in both: at G1
    (x = 0.6 m) and G2 (1.2 m), over t >= 1.4 s (after the ramped train's first crest arrives, before the beach
    reflection returns), the crest-to-trough height agrees within 10 % (measured +4.8 % and -6.9 %); against
    Stokes 2 at x_bar = 0.6 m over [1.5 s, 2.8 s] (objectives.t_window), the best-fit phase of the theory agrees
    within 2 pi / 20 (T / 20; measured 0.019 and 0.016 rad) and F_T in the paper's convention within 0.03
    (measured 0.066 in 2D, 0.054 in 3D), both below 0.1; no particle is excluded, and no fluid particle of the 3D
    frames (t = 0, 1.4, 2.8 s) lies dp/4 past a side wall's face. H/dp = 2, coefsound 8, CFL 0.3, 2.8 s: 4 min on
    the shared 2-core CPU (docs/three_d.md; at CFL 0.2 the same numbers within 0.002, 6 min)."""
    runs = _wave_runs(tmp_path, {"dim": 3, "flume.width": W, "physics.coefh": 0.75})
    _compare_2d_3d(*runs[2], *runs[3])
    _fluid_in_the_channel(runs[3][0])


@pytest.mark.slow
def test_narrow_periodic_3d_flume_reproduces_the_2d_wave(tmp_path):
    """The same pair with periodic side boundaries instead of side walls (`flume.side_boundaries: periodic`,
    W = 8 dp, the narrowest periodic channel at this h: 3 cells of 2h = 2.6 dp) and the side-wall test's
    tolerances: heights at G1 and G2 within 10 % of the 2D wave's (measured -0.04 % and +6.0 %), the fitted phase
    within 2 pi / 20 (-0.014 rad against 0.019), F_T within 0.03 and below 0.1 (0.068 against 0.066); no particle
    excluded, every fluid particle of the 3D frames inside 0 <= y < W; and the two series at G1 over the F_T window
    differ by less than 0.06 H RMS (measured 0.029 H; the walled pair's differ by 0.12-0.14 H, its level ~6 mm
    higher: docs/three_d.md). 7 200 particles, 3 075 steps, 4 min on the
    shared 2-core CPU (docs/three_d.md)."""
    runs = _wave_runs(tmp_path, {"dim": 3, "flume.width": 8 * DP, "physics.coefh": 0.75,
                                 "flume.side_boundaries": "periodic"})
    _compare_2d_3d(*runs[2], *runs[3])
    assert _signal_difference(runs[2][0], runs[3][0]) < 0.06
    for path in _frames(runs[3][0]):
        _, arrays = read_vtp(path)
        y = arrays["Points/Points"][arrays["PointData/type"] == 0, 1]
        assert y.min() >= 0.0 and y.max() < 8 * DP, (path.name, y.min(), y.max())


@pytest.mark.slow
def test_narrow_3d_flap_flume_reproduces_the_2d_flap_wave(tmp_path):
    """The side-wall pair with a bottom-hinged flap instead of the piston (`flume.wavemaker: flap`, linear
    generation, the flap turning about the hinge line across the channel) and the piston pair's tolerances: heights
    at G1 and G2 within 10 % of the 2D flap's wave, the fitted phase within 2 pi / 20, F_T within 0.03 and below
    0.1; no particle excluded, no fluid particle dp/4 past a side wall's face. Measured: heights +0.7 % (G1, 0.0759
    against 0.0754 m) and +0.7 % (G2, 0.0645 against 0.0640 m), fitted phases -0.041 (2D) and -0.010 rad (3D), F_T
    0.090 (2D) and 0.089 (3D); 9 912 particles in 3D, 3 091 steps, 3.4 min on the shared 2-core CPU
    (docs/three_d.md)."""
    runs = _wave_runs(tmp_path, {"dim": 3, "flume.width": W, "physics.coefh": 0.75},
                      {"flume.wavemaker": "flap", "wave.generation": "linear"})
    _compare_2d_3d(*runs[2], *runs[3])
    _fluid_in_the_channel(runs[3][0])


# the runs of the 2D / 3D comparisons: configs/flume/quick.yaml made small (SMALL), 2.8 s of a wave at H/dp = 2
_WAVE_RUN = {"tmax": 2.8, "physics.coefsound": 8.0, "physics.cfl": 0.3, "physics.boundary": "mdbc", "flume.layers": 3,
             "physics.density_diffusion": "fourtakas2019", "output.frame_interval": 1.4, "output.plot": False,
             "output.frame_particles": "fluid", "output.checkpoint": False, "gauges.probes": [],
             "objectives.x_bar": 0.6, "objectives.t_window": [1.5, 2.8],
             "gauges.points": [{"name": "G1", "x": 0.6}, {"name": "G2", "x": 1.2}]}


def _wave_runs(tmp_path, over3: dict, common: dict | None = None) -> dict:
    """{2: (folder, metrics), 3: (folder, metrics)} of the 2D flume (h = 1.30 dp) and the 3D one `over3` sets, both
    with `common` (e.g. the flap)."""
    runs = {}
    for dim, over in ((2, {"physics.coefh": 0.75 * 1.5 ** 0.5, **(common or {})}), (3, {**over3, **(common or {})})):
        out = tmp_path / f"d{dim}"
        s = run_case(ROOT / "configs" / "flume" / "quick.yaml", out, device="cpu",
                     overrides={**SMALL, **_WAVE_RUN, **over})
        assert s["status"] == "completed", s["reason"]
        assert s["particles_excluded"] == 0
        runs[dim] = (out, s["metrics"])
    return runs


def _frames(run) -> list:
    """The ParaView frames of a run (t = 0, 1.4, 2.8 s)."""
    frames = [run / ds.get("file") for ds in ET.parse(run / "particles.pvd").getroot().iter("DataSet")]
    assert len(frames) == 3
    return frames


def _fluid_in_the_channel(run):
    """Every fluid particle of the 3D run's frames (t = 0, 1.4, 2.8 s) lies less than dp/4 past a side wall's face
    (the wall's first layer stands dp/2 past it; measured: 0.034 dp at t = 2.8 s, 1 particle of 2180)."""
    for path in _frames(run):
        _, arrays = read_vtp(path)
        y = arrays["Points/Points"][arrays["PointData/type"] == 0, 1]
        assert y.min() > -0.25 * DP and y.max() < W + 0.25 * DP, (path.name, y.min(), y.max())


def _signal_difference(run2, run3, name="G1", window=(1.5, 2.8)) -> float:
    """RMS over `window` [s] of the difference between the two runs' elevations at gauge `name`, the 3D series
    interpolated onto the 2D one's sample times, over H = 0.08 m."""
    t2, e2 = _gauge(run2, name)
    t3, e3 = _gauge(run3, name)
    m = (t2 >= window[0]) & (t2 <= window[1])
    return float(np.sqrt(np.mean((np.interp(t2[m], t3, e3) - e2[m]) ** 2)) / 0.08)


def _compare_2d_3d(run2, m2, run3, m3):
    """The checks of `test_narrow_3d_flume_reproduces_the_2d_wave` on two finished runs (folders, metrics)."""
    for name in ("G1", "G2"):
        heights = []
        for run in (run2, run3):  # each run samples at the first step past each gauges.interval: its own times
            t, eta = _gauge(run, name)
            heights.append(np.ptp(eta[t >= 1.4]))
        assert heights[1] == pytest.approx(heights[0], rel=0.10), (name, heights)
    shift2, shift3 = (m["fitted_phase_shift"]["stokes2"]["F_T"] for m in (m2, m3))
    assert abs(shift3 - shift2) < 2 * np.pi / 20, (shift2, shift3)
    assert abs(m3["F_T_paper"] - m2["F_T_paper"]) < 0.03 and max(m2["F_T_paper"], m3["F_T_paper"]) < 0.1
