"""Wave-flume layout (2D, x–z): piston at x = 0, flat bottom at z = 0 up to the beach toe, a sloped
beach to the end wall, still water of depth d.

                 piston                                                        /|
    z = d     ~~~~|~~~~~~~~~~~~~~~~~~~~~ fluid ~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~/ | beach
                  |                                                        /   |
    z = 0   ======+====================== bottom ===========================+----+
                 x = 0                                           x = length   x_end

In 3D (`dim: 3`, `flume.width` W) the same x–z section is extruded across a channel 0 <= y <= W: the fluid
fills the channel, two side walls of `flume.layers` layers stand outside it (y < 0 and y > W) along the whole
flume, from behind the piston's furthest retreat to past the end wall and from under the bottom to the top of
the walls, the bottom and beach run across the channel (the bottom also under the side walls), and the piston
spans the channel, 0 <= y <= W, moving along x between the side walls. With `flume.side_boundaries: periodic` there
are no side walls: y is periodic with period W (`sphwarp.config.periodic`), the fluid, bottom, beach, end wall and
piston span 0 <= y < W on the lattice (j + 1/2) dp (W a whole number of dp: the spacing across the seam is dp), and
the domain spans exactly 0 <= y <= W.

Derived numbers used by the scene builder, the domain and the flume case live in `FlumeLayout`.
"""

from dataclasses import dataclass

import numpy as np

from ..config.schema import Config
from ..waves import (
    JONSWAP_GAMMA,
    IrregularComponents,
    SecondOrderPairs,
    SolitaryWave,
    flap_stroke,
    irregular_piston_motion,
    jonswap_components,
    newwave_components,
    period_from_wavelength,
    piston_stroke,
    second_order_pairs,
    second_order_piston_motion,
    solitary_wave,
)
from .lattice import extrude_y, lattice_box, lattice_top, polygon_layers
from .motion import FlapAngle, IrregularPistonMotion, PistonMotion, RotatingMotion, SolitaryPistonMotion


@dataclass(frozen=True)
class FlumeLayout:
    depth: float              # still-water depth d [m] of the config (wave theory, piston law)
    fill_depth: float         # the particles' still-water level: whole layers of dp, <= d (gauges measure from it)
    x_toe: float              # beach toe [m]
    x_end: float              # top of the beach / end wall [m]
    top: float                # height of walls, beach and piston [m]
    stroke: float             # piston full stroke S [m] (second-order correction included in the motion; solitary:
                              # the forward stroke; irregular, focused: twice the largest excursion over the run)
    period: float             # wave period T [s] (irregular, focused: the peak period Tp; solitary: the piston's
                              # duration)
    domain_min: tuple
    domain_max: tuple
    beach: np.ndarray         # beach polygon [[x, z], ...]
    width: float | None = None  # 3D: channel width W [m] (y from 0 to W); None in 2D

    @property
    def centre_y(self) -> float:
        """y of the channel's centre line [m] (3D; 0 in 2D, where gauges have no y)."""
        return 0.5 * self.width if self.width is not None else 0.0


def wave_period(cfg: Config) -> float:
    """T [s] of a regular wave, Tp of an irregular sea, the piston's duration 2 t_c of a solitary wave."""
    w, d = cfg.wave, cfg.flume.depth
    if w.theory == "solitary":
        return solitary_of(cfg).duration
    return float(w.T) if w.T is not None else float(period_from_wavelength(w.L, d, -cfg.physics.gravity[2]))


def solitary_of(cfg: Config) -> SolitaryWave:
    """The solitary wave of `wave.theory: solitary` (sphwarp.waves.solitary)."""
    return solitary_wave(cfg.wave.H, cfg.flume.depth, -cfg.physics.gravity[2])


def irregular_of(cfg: Config) -> IrregularComponents:
    """The components of `wave.theory: irregular` (sphwarp.waves.irregular) or `focused` (sphwarp.waves.focused);
    Tp from wave.T or wave.L."""
    w = cfg.wave
    if w.theory == "focused":
        return newwave_components(w.H, wave_period(cfg), cfg.flume.depth, w.focus_x, w.focus_t, irregular_gamma(cfg),
                                  w.components, w.f_range, -cfg.physics.gravity[2])
    return jonswap_components(w.H, wave_period(cfg), cfg.flume.depth, irregular_gamma(cfg), w.components,
                              w.f_range, w.seed, -cfg.physics.gravity[2])


def irregular_second_order_of(cfg: Config, components: IrregularComponents) -> SecondOrderPairs | None:
    """The second-order pair terms of `wave.theory: irregular` with `wave.generation: madsen2`
    (sphwarp.waves.irregular_second_order; O(N^2), built once per sea: the stroke, the piston and the target share
    them); None with generation linear: nothing computed."""
    if cfg.wave.generation != "madsen2":
        return None
    key = (components.f.tobytes(), components.amplitude.tobytes(), components.phase.tobytes(), float(components.df),
           float(cfg.flume.depth), float(-cfg.physics.gravity[2]))
    if _PAIRS_CACHE.get("key") != key:
        _PAIRS_CACHE.update(key=key, pairs=second_order_pairs(components, cfg.flume.depth, -cfg.physics.gravity[2]))
    return _PAIRS_CACHE["pairs"]


_PAIRS_CACHE: dict = {}  # the last sea's pair terms (one entry: N x N arrays are large); never mutated by callers


def irregular_gamma(cfg: Config) -> float:
    """The JONSWAP gamma of the config: wave.gamma, else 3.3 (jonswap) or 1 (pierson_moskowitz)."""
    w = cfg.wave
    return float(w.gamma) if w.gamma is not None else (1.0 if w.spectrum == "pierson_moskowitz" else JONSWAP_GAMMA)


def piston_motion(cfg: Config, layout: FlumeLayout):
    """The wavemaker's motion for the config's wave theory (sphwarp.geometry.motion): the piston's, or with
    `flume.wavemaker: flap` the flap's rotation about its hinge at (0, hinge_height) (sphwarp.waves.flap)."""
    w, d = cfg.wave, cfg.flume.depth
    stop = w.group_periods * layout.period if w.group_periods is not None else None
    if cfg.flume.wavemaker == "flap":
        hinge = cfg.flume.hinge_height
        law = FlapAngle(w.H, layout.period, d, d - hinge, w.ramp_periods * layout.period, w.phase,
                        -cfg.physics.gravity[2], stop)
        return RotatingMotion(law, (0.0, hinge))
    if w.theory == "solitary":
        return SolitaryPistonMotion(solitary_of(cfg))
    if w.theory in ("irregular", "focused"):
        comp = irregular_of(cfg)
        return IrregularPistonMotion(comp, layout.period, w.ramp_periods * layout.period,
                                     irregular_second_order_of(cfg, comp))
    return PistonMotion(w.H, layout.period, d, w.generation, w.ramp_periods * layout.period, w.phase, stop)


def _stroke(cfg: Config, period: float) -> float:
    w, f = cfg.wave, cfg.flume
    if w.theory == "solitary":
        return solitary_of(cfg).stroke
    if w.theory in ("irregular", "focused"):
        t = np.arange(0.0, cfg.tmax + period, period / 100.0)
        comp = irregular_of(cfg)
        x = irregular_piston_motion(t, comp, w.ramp_periods * period)[0]
        pairs = irregular_second_order_of(cfg, comp)
        if pairs is not None:
            x = x + second_order_piston_motion(t, pairs, w.ramp_periods * period)[0]
        return 2.0 * float(np.abs(x).max())
    if f.wavemaker == "flap":
        return float(flap_stroke(w.H, period, f.depth, f.depth - f.hinge_height, -cfg.physics.gravity[2]))
    return float(piston_stroke(w.H, period, f.depth, -cfg.physics.gravity[2]))


def paddle_reach(cfg: Config, stroke: float) -> float:
    """How far behind x = 0 the wavemaker's face retreats at most [m]: S/2 for a piston, S/2 (top - hinge) / l for a
    flap (its top, `freeboard` above still water, swings farther than its face at the still-water level); an absorbing
    paddle's correction adds up to its clamp at the still-water level (sphwarp.cases.flume.absorption)."""
    f = cfg.flume
    reach = 0.5 * stroke
    if f.absorption is not None:
        reach += absorption_limit(cfg, stroke)
    if f.wavemaker == "flap":
        return reach * (f.depth + f.freeboard - f.hinge_height) / (f.depth - f.hinge_height)
    return reach


def absorption_limit(cfg: Config, stroke: float) -> float:
    """The largest |correction displacement| of an absorbing paddle [m] (a flap's at the still-water level):
    `flume.absorption.max_displacement`, default one stroke S."""
    a = cfg.flume.absorption
    return float(a.max_displacement) if a.max_displacement is not None else float(stroke)


def flume_layout(cfg: Config) -> FlumeLayout:
    f, dp = cfg.flume, cfg.dp
    period = wave_period(cfg)
    stroke = _stroke(cfg, period)
    top = f.depth + f.freeboard
    x_end = f.length + top / f.beach_slope
    pad = (f.layers + 2) * dp
    lo = (-1.5 * paddle_reach(cfg, stroke) - pad - 2.0 * dp, -pad)
    hi = (x_end + pad, f.depth + 2.0 * f.freeboard)
    if cfg.dim == 3:  # the side walls' layers and two dp of margin on either side of the channel; periodic: the period
        y_pad = 0.0 if f.side_boundaries == "periodic" else pad
        lo, hi = (lo[0], -y_pad, lo[1]), (hi[0], f.width + y_pad, hi[1])
    beach = np.array([[f.length, 0.0], [x_end, top], [x_end, 0.0]])
    fill = _fill_top([0.0, 0.0], [x_end, f.depth], dp)
    return FlumeLayout(f.depth, fill, f.length, x_end, top, stroke, period, lo, hi, beach,
                       f.width if cfg.dim == 3 else None)


def flume_pieces(cfg: Config, layout: FlumeLayout):
    """(fluid blocks [(min, max)], (fixed boundary points, their part names), [(moving points, motion)], solid
    polygons). Fixed parts: bottom, beach, end_wall and, in 3D with walls, side_walls (module docstring)."""
    f, dp = cfg.flume, cfg.dp
    L = f.layers
    # Bottom: from behind the piston's furthest retreat to past the end wall.
    x_back = -1.5 * paddle_reach(cfg, layout.stroke) - L * dp
    x_far = layout.x_end + L * dp
    bottom = lattice_box([x_back, -L * dp], [x_far, 0.0], dp)
    beach = polygon_layers(layout.beach, dp, L)
    end_wall = lattice_box([layout.x_end, 0.0], [x_far, layout.top], dp)
    hinge = f.hinge_height if f.wavemaker == "flap" else 0.0
    base = lattice_box([-L * dp, 0.0], [0.0, hinge], dp)  # a flap's fixed wall below its hinge (none at the bed)
    piston = lattice_box([-L * dp, hinge], [0.0, layout.top], dp)
    parts = [("bottom", bottom), ("beach", beach), ("end_wall", end_wall), ("flap_base", base)]
    motion = piston_motion(cfg, layout)
    fluid = [([0.0, 0.0], [layout.x_end, f.depth])]
    if cfg.dim == 3:
        W = layout.width
        walls = f.side_boundaries == "walls"
        under = L * dp if walls else 0.0  # the bottom also under the side walls
        parts = [("bottom", extrude_y(bottom, -under, W + under, dp)), ("beach", extrude_y(beach, 0.0, W, dp)),
                 ("end_wall", extrude_y(end_wall, 0.0, W, dp)), ("flap_base", extrude_y(base, 0.0, W, dp))]
        if walls:
            side = lattice_box([x_back, 0.0], [x_far, layout.top], dp)
            parts.append(("side_walls", np.concatenate([extrude_y(side, -L * dp, 0.0, dp),
                                                        extrude_y(side, W, W + L * dp, dp)])))
        piston = extrude_y(piston, 0.0, W, dp)
        motion = _across_width(motion)
        fluid = [([0.0, 0.0, 0.0], [layout.x_end, W, f.depth])]
    fixed = np.concatenate([pts for _, pts in parts])
    labels = np.repeat(np.array([name for name, _ in parts], dtype=object), [len(pts) for _, pts in parts])
    return fluid, (fixed, labels), [(piston, motion)], [layout.beach]


def _across_width(motion):
    """The 3D motion of a flume's paddle from its x–z one: the piston's along x (MotionAcrossWidth); the flap's
    rotation about its hinge line, the y axis through (0, y, hinge_height): Rodrigues' R(theta) about +y maps
    (x, y, z) -> (x cos + z sin, y, -x sin + z cos), the 2D rotation of the x–z section (sphwarp.integrators.rotation),
    so a positive angle turns the top towards +x in both."""
    if isinstance(motion, RotatingMotion):
        return RotatingMotion(motion.law, (motion.pivot[0], 0.0, motion.pivot[1]), (0.0, 1.0, 0.0))
    return MotionAcrossWidth(motion)


class MotionAcrossWidth:
    """A flume's x–z piston motion (displacement and velocity (n, 2) [m, m/s]) as a 3D one, (n, 3) with y = 0: the
    piston of a 3D flume moves along x only."""

    def __init__(self, motion):
        self.motion = motion

    @property
    def sample_interval(self) -> float:
        return self.motion.sample_interval

    def displacement(self, t):
        return _lift(self.motion.displacement(t))

    def velocity(self, t):
        return _lift(self.motion.velocity(t))


def _lift(xz: np.ndarray) -> np.ndarray:
    out = np.zeros((len(xz), 3))
    out[:, [0, 2]] = xz
    return out


def scene_domain(cfg: Config, layout: FlumeLayout | None) -> tuple[list, list]:
    """(min, max) of the computational domain: the config's, or the flume's (`layout`, of `flume_layout`)."""
    if cfg.flume is not None:
        return list(layout.domain_min), list(layout.domain_max)
    return list(cfg.domain.min), list(cfg.domain.max)


def fluid_extent(cfg: Config, layout: FlumeLayout | None) -> tuple[float, float]:
    """(bottom, top) of the fluid at rest [m]: the top is the top face of the particle layers (`lattice_top`);
    a flume's is its `layout`'s."""
    if cfg.flume is not None:
        return 0.0, layout.fill_depth
    return min(b.min[-1] for b in cfg.fluid), max(_fill_top(b.min, b.max, cfg.dp) for b in cfg.fluid)


def _fill_top(lo, hi, dp: float) -> float:
    """`lattice_top`, or the block's own top where not one layer fits (the scene builder then refuses the
    block with its own message; derived quantities stay finite until then)."""
    top = lattice_top(lo, hi, dp)
    return top if top > lo[-1] else float(hi[-1])
