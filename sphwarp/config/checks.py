"""Checks of a config across its keys: input that validates key by key but makes no physical sense.

Called by the schema's validators (:mod:`sphwarp.config.schema`), so every way in (a YAML file, a dict, the
API, calibration) meets them. Each raises ``ValueError("key.path: what is wrong (got value); what to
change")``; the loader turns it into one line naming the file or the ``--set`` that gave the value.

* kinds: a YAML ``true`` / ``false`` given for a number, or a number for a switch;
* gravity: non-zero (c0 = coefsound sqrt(|g| h_swl)), and along -z in the cases that measure against a
  vertical gravity (hydrostatic tank, dam break, flume);
* sections and keys the case does not read (``wave`` or ``objectives`` without a flume, a gauges key that no
  configured gauge reads, ...);
* geometry: dp against the fluid blocks, overlapping fluid blocks (doubled particles), boundaries (a tank's
  inner faces) outside the domain, self-intersecting polygons, h_swl deeper than the domain;
* flume: dp and the wave height against the depth, gauges, probes and objective windows inside the water;
* periodic y: 3D only, the period a whole number of dp and 3 cells of 2h wide (:mod:`sphwarp.config.periodic`);
* gauges and probes: unique names, y in 3D only, inside the domain (other cases);
* forces and wall probes: unique names, vectors in the run's dimension, parts the geometry has, probes inside the
  domain;
* parameters the kernels take in float32 (h, c0, B, particle mass) within its range.
"""

from __future__ import annotations

import math
import typing
from typing import Any

from .periodic import check_periodic

FLOAT32_MAX = 3.4e38
FLOAT32_TINY = 1.2e-38  # smallest normal float32
BREAKING_RATIO = 0.78  # depth-limited breaking H / d (McCowan 1894)


# --------------------------------------------------------------------------------------------------
# kinds of values


def _kinds(annotation) -> set:
    """The scalar types an annotation admits (through Optional, list, Union, Annotated, Literal)."""
    if annotation is bool:
        return {bool}
    if annotation in (int, float):
        return {float}
    origin = typing.get_origin(annotation)
    if origin is typing.Literal:
        return {type(a) if not isinstance(a, bool) else bool for a in typing.get_args(annotation)}
    out = set()
    for arg in typing.get_args(annotation):
        if arg is not type(None):
            out |= _kinds(arg)
    return out


def _flat(value):
    if isinstance(value, (list, tuple)):
        for v in value:
            yield from _flat(v)
    else:
        yield value


def check_kind(name: str, value: Any, annotation) -> None:
    """ValueError naming key `name` if `value` is a YAML true / false where a number is expected (pydantic would
    take it as 1 / 0), or a number where a switch (true / false) is expected."""
    kinds = _kinds(annotation)
    if float in kinds and bool not in kinds and any(isinstance(v, bool) for v in _flat(value)):
        shown = "[" + ", ".join(str(v).lower() for v in value) + "]" if isinstance(value, list) else str(value).lower()
        raise ValueError(f"{name}: expects a number, got {shown} (YAML reads true / false as a switch); give "
                         "the value as a number")
    if kinds == {bool} and value is not None and not isinstance(value, bool):
        raise ValueError(f"{name}: expects true or false, got {value!r}; write true or false")


# --------------------------------------------------------------------------------------------------
# the whole config


def check_config(cfg) -> None:
    """Every cross-key check of a validated `cfg` (a :class:`sphwarp.config.schema.Config`); ValueError on the first
    problem."""
    _check_gravity(cfg)
    _check_unread_sections(cfg)
    check_periodic(cfg)
    if cfg.flume is not None:
        _check_flume(cfg)
    else:
        _check_blocks(cfg)
    _check_gauges(cfg)
    _check_loads(cfg)
    _check_float32(cfg)
    _check_shifting(cfg)
    _check_densities(cfg)
    _check_time_step(cfg)
    _check_sampling_times(cfg)


def _vec(v) -> str:
    return "[" + ", ".join(f"{c:g}" for c in v) + "]"


def _check_gravity(cfg) -> None:
    g = cfg.physics.gravity
    if not any(c != 0.0 for c in g):
        raise ValueError(f"physics.gravity: is zero (got {_vec(g)}), so the speed of sound c0 = coefsound "
                         "sqrt(|g| h_swl) would be 0 and the fluid would have no stiffness; give gravity, "
                         "e.g. physics.gravity: [0, 0, -9.81]")
    if cfg.case in ("hydrostatic", "dambreak", "flume") and not (g[0] == 0.0 and g[1] == 0.0 and g[2] < 0.0):
        what = {"hydrostatic": "hydrostatic pressure rho0 |g| (z_s - z)", "dambreak": "the Koshizuka & Oka (1996) "
                "surge front", "flume": "the wave theory (dispersion, Stokes waves, the piston law)"}[cfg.case]
        raise ValueError(f"physics.gravity: the {cfg.case} case compares with {what}, which needs gravity along -z "
                         f"(got {_vec(g)}); give [0, 0, -g], e.g. [0, 0, -9.81], or use case: generic")


def _check_unread_sections(cfg) -> None:
    """Sections only a flume reads, given (with values other than their defaults) to another case."""
    if cfg.flume is not None:
        return
    if cfg.wave is not None:
        raise ValueError(f"wave: only a flume generates a wave (case: flume with a flume section); a {cfg.case} case "
                         "would ignore it; remove the wave section, or add a flume section and set case: flume")
    section, default = cfg.objectives, type(cfg.objectives)()
    changed = [k for k in type(section).model_fields if getattr(section, k) != getattr(default, k)]
    if changed:
        raise ValueError(f"objectives.{changed[0]}: objectives are read by a flume only (case: flume); a {cfg.case} "
                         f"case would ignore them (got {section.model_dump()[changed[0]]!r}); remove the objectives "
                         "section")
    _check_unread_gauge_keys(cfg)


def _check_unread_gauge_keys(cfg) -> None:
    """Without a flume, a gauges key that nothing configured reads (e.g. `method` without a point gauge or a
    profile, wave-height gauges, which stand along a flume's bottom) is refused, naming it."""
    g, default = cfg.gauges, type(cfg.gauges)()
    lines = bool(g.points or g.profile.times)
    reads = {"interval": (bool(g.points or g.probes or g.wall_probes), "gauges.points, probes or wall_probes"),
             **{k: (lines, "gauges.points or gauges.profile.times") for k in ("method", "mass_threshold", "dz_factor")},
             **{f"profile.{k}": (bool(g.profile.times), "gauges.profile.times") for k in ("x_min", "x_max", "spacing",
                                                                                          "y")}}
    for key, (read, needs) in reads.items():
        section, base, name = (g.profile, default.profile, key[8:]) if key.startswith("profile.") else (g, default, key)
        if not read and getattr(section, name) != getattr(base, name):
            raise ValueError(f"gauges.{key}: read only with {needs}, which this config has none of, so it would be "
                             f"ignored (got {getattr(section, name)!r}); add them or remove gauges.{key}")
    if g.height_spacing not in (default.height_spacing, None):
        raise ValueError(f"gauges.height_spacing: wave-height gauges stand along a flume's flat bottom (case: flume); "
                         f"a {cfg.case} case has none (got {g.height_spacing!r}); remove it (gauges.points, or "
                         "gauges.profile with times, sample the surface in any case)")


def _check_gauges(cfg) -> None:
    """Point gauges and probes: names unique, y given in 3D only; without a flume, inside the domain (a flume's are
    checked against its water by `_check_flume`)."""
    g, d = cfg.gauges, cfg.dim
    _check_unique("gauges.points", [p.name for p in g.points])
    _check_unique("gauges.probes", [p.name for p in g.probes])
    ys = [(f"gauges.points[{k}].y", p.y) for k, p in enumerate(g.points)]
    ys += [(f"gauges.probes[{k}].y", p.y) for k, p in enumerate(g.probes)] + [("gauges.profile.y", g.profile.y)]
    for key, y in ys:
        if y is not None and d == 2:
            raise ValueError(f"{key}: a 2D run has no y (it lives in the x–z plane; got {y:g}); remove it")
    if cfg.flume is not None:
        return
    lo, hi = cfg.domain.min, cfg.domain.max
    where = f"inside the domain {_extent_box(lo, hi)}"
    coords = [(f"gauges.points[{k}].x", p.x, 0) for k, p in enumerate(g.points)]
    coords += [(f"gauges.probes[{k}].{a}", getattr(p, a), j) for k, p in enumerate(g.probes) for a, j in
               (("x", 0), ("z", d - 1))]
    coords += [(key, y, 1) for key, y in ys if y is not None]
    coords += [(f"gauges.profile.{k}", getattr(g.profile, k), 0) for k in ("x_min", "x_max")]
    for key, v, j in coords:
        if v is not None and not lo[j] <= v <= hi[j]:
            raise ValueError(f"{key}: {v:g} m lies outside the domain ({'xyz'[j if d == 3 else 2 * j]} from "
                             f"{lo[j]:g} to {hi[j]:g} m); give a position {where}")
    pr = g.profile
    x_lo = pr.x_min if pr.x_min is not None else lo[0]
    x_hi = pr.x_max if pr.x_max is not None else hi[0]
    if pr.times and not x_hi > x_lo:
        raise ValueError(f"gauges.profile.x_max: {x_hi:g} m must exceed x_min ({x_lo:g} m); swap or fix them")


# --------------------------------------------------------------------------------------------------
# forces on bodies and wall probes


def _check_loads(cfg) -> None:
    """Bodies (`forces.bodies`) and wall probes (`gauges.wall_probes`): names unique, vectors in the run's dimension,
    parts that the geometry has, probes inside the domain."""
    from .part_names import config_part_names, part_matches

    d = cfg.dim
    probes = cfg.gauges.wall_probes
    _check_unique("gauges.wall_probes", [p.name for p in probes])
    for k, probe in enumerate(probes):
        _check_dim(f"gauges.wall_probes[{k}].point", probe.point, d)
    if cfg.flume is None:  # a flume's domain follows from its layout: checked when that is built (derive)
        check_wall_probes_inside(cfg, cfg.domain.min, cfg.domain.max)
    if cfg.forces is None:
        return
    bodies = cfg.forces.bodies
    _check_unique("forces.bodies", [b.name for b in bodies])
    parts = config_part_names(cfg)
    for k, body in enumerate(bodies):
        if body.region is not None:
            _check_dim(f"forces.bodies[{k}].region.min", body.region.min, d)
            _check_dim(f"forces.bodies[{k}].region.max", body.region.max, d)
        if body.moment_about is not None:
            _check_dim(f"forces.bodies[{k}].moment_about", body.moment_about, d)
        if body.part is not None and not any(part_matches(name, body.part) for name in parts):
            raise ValueError(f"forces.bodies[{k}].part: {body.part!r} is no part of this geometry; the parts are "
                             f"{', '.join(parts)}")


def check_wall_probes_inside(cfg, lo, hi) -> None:
    """Every wall probe's point inside the domain box [lo, hi] [m]."""
    for k, probe in enumerate(cfg.gauges.wall_probes):
        if any(not lo[j] <= probe.point[j] <= hi[j] for j in range(cfg.dim)):
            raise ValueError(f"gauges.wall_probes[{k}].point: {_vec(probe.point)} lies outside the domain "
                             f"{_extent_box(lo, hi)}; give a point on a wall the fluid can reach")


def _check_dim(path: str, v: list, dim: int) -> None:
    if len(v) != dim:
        axes = "[x, z]" if dim == 2 else "[x, y, z]"
        raise ValueError(f"{path}: needs {dim} components for a {dim}D run, got {len(v)}; give {axes} (or change dim)")


def _check_unique(path: str, names: list[str]) -> None:
    seen = set()
    for k, name in enumerate(names):
        if name in seen:
            raise ValueError(f"{path}[{k}].name: {name!r} is used twice (each names an HDF5 group); rename one")
        seen.add(name)


# --------------------------------------------------------------------------------------------------
# geometry of a config that gives its own blocks


def _extent_box(lo, hi) -> str:
    return f"{_vec(lo)}–{_vec(hi)}"


def boundary_extent(b, dim: int) -> tuple[list, list]:
    """(lower, upper) corner of the solid that boundary `b` declares, including the sweep of its motion [m]: a box
    or a polygon whole, a tank its inner box (the fluid-facing faces; the wall layers behind them may reach past
    the domain: those particles are clamped into the border cells, which keeps the neighbour search exact).
    A 3D polygon spans the domain along y (None)."""
    if b.type in ("tank", "box"):
        lo, hi = list(b.min), list(b.max)
    else:
        xs, zs = [p[0] for p in b.points], [p[1] for p in b.points]
        lo, hi = [min(xs), min(zs)], [max(xs), max(zs)]
        if dim == 3:
            lo, hi = [lo[0], None, lo[1]], [hi[0], None, hi[1]]
    motion = getattr(b, "motion", None)
    if motion is not None:
        from .motion_table import motion_sweep, rotation_extent

        if motion.rotation is not None:
            lo, hi = rotation_extent(motion.rotation, lo, hi, dim)
        for k, (down, up) in enumerate(motion_sweep(motion, dim)):
            if lo[k] is not None:
                lo[k] -= down
                hi[k] += up
    return lo, hi


def _check_blocks(cfg) -> None:
    d, dp, dom = cfg.dim, cfg.dp, cfg.domain
    tol = 1e-9 * max(1.0, *(abs(c) for c in dom.min + dom.max))
    for i, block in enumerate(cfg.fluid):
        size = [hi - lo for lo, hi in zip(block.min, block.max)]
        if min(size) < dp:
            raise ValueError(f"dp: {dp:g} m is larger than fluid[{i}] ({' x '.join(f'{s:g}' for s in size)} m), the "
                             "block is thinner than dp: no particle fits; make it thicker or use a smaller dp (--dp), "
                             f"e.g. {min(size) / 4:.4g} m (four particles across its thinnest side)")
    for i, a in enumerate(cfg.fluid):
        for j, b in enumerate(cfg.fluid[:i]):
            lo = [max(p, q) for p, q in zip(a.min, b.min)]
            hi = [min(p, q) for p, q in zip(a.max, b.max)]
            if all(h - lo_k > tol for lo_k, h in zip(lo, hi)):
                raise ValueError(f"fluid[{i}]: overlaps fluid[{j}] in {_extent_box(lo, hi)}, where both would place "
                                 "particles (doubled mass and pressure); shrink or move one block so that they only "
                                 "touch, or merge them into one")
    for i, b in enumerate(cfg.boundaries):
        lo, hi = boundary_extent(b, d)
        out = [k for k in range(d) if lo[k] is not None and (lo[k] < dom.min[k] - tol or hi[k] > dom.max[k] + tol)]
        if out:
            need_lo = [min(lo_k, m) if lo_k is not None else m for lo_k, m in zip(lo, dom.min)]
            need_hi = [max(h, m) if h is not None else m for h, m in zip(hi, dom.max)]
            sweep = "" if b.motion is None else ", with the motion's sweep,"
            what = f"the tank's inner faces{sweep} span" if b.type == "tank" else f"the {b.type}{sweep} spans"
            raise ValueError(f"boundaries[{i}]: {what} {_extent_box(lo, hi)}, outside the domain "
                             f"{_extent_box(dom.min, dom.max)} (fluid leaving the domain is excluded before it meets "
                             f"the wall); enlarge the domain to at least domain.min: {_vec(need_lo)}, domain.max: "
                             f"{_vec(need_hi)}, or move the boundary")
    h_swl = cfg.physics.h_swl
    height = dom.max[-1] - dom.min[-1]
    if h_swl is not None and h_swl > height:
        raise ValueError(f"physics.h_swl: {h_swl:g} m is deeper than the domain is high ({height:g} m); give the "
                         "still-water depth of the case (or leave h_swl out: the fluid's height)")


def check_polygon(points) -> None:
    """A simple polygon: distinct consecutive vertices, non-zero area, no two edges crossing."""
    n = len(points)
    area = 0.5 * sum(points[k][0] * points[(k + 1) % n][1] - points[(k + 1) % n][0] * points[k][1] for k in range(n))
    edges = [(points[k], points[(k + 1) % n]) for k in range(n)]
    for k, (a, b) in enumerate(edges):
        if a == b:
            raise ValueError(f"vertices {k} and {(k + 1) % n} are the same point {a}; remove one")
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                continue  # neighbours share a vertex
            if _segments_cross(*edges[i], *edges[j]):
                raise ValueError(f"the polygon crosses itself: edge {i} {edges[i][0]}–{edges[i][1]} meets edge {j} "
                                 f"{edges[j][0]}–{edges[j][1]}; order the vertices along its outline")
    if area == 0.0:
        raise ValueError("the polygon has zero area; give at least three points not on one line")


def _segments_cross(p1, p2, p3, p4) -> bool:
    def orient(a, b, c):
        v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        return (v > 0) - (v < 0)

    def on(a, b, c):  # c on segment ab, given collinear
        return min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(a[1], b[1])

    o1, o2, o3, o4 = orient(p1, p2, p3), orient(p1, p2, p4), orient(p3, p4, p1), orient(p3, p4, p2)
    if o1 != o2 and o3 != o4:
        return True
    return ((o1 == 0 and on(p1, p2, p3)) or (o2 == 0 and on(p1, p2, p4)) or (o3 == 0 and on(p3, p4, p1))
            or (o4 == 0 and on(p3, p4, p2)))


# --------------------------------------------------------------------------------------------------
# flume


def _check_flume(cfg) -> None:
    f, w, dp = cfg.flume, cfg.wave, cfg.dp
    if dp > f.depth / 4:
        raise ValueError(f"dp: {dp:g} m leaves fewer than 4 particle layers in the flume's depth {f.depth:g} m; use "
                         f"dp <= {f.depth / 4:.4g} m (the paper's flume: dp = H / 10.2)")
    if w.H < dp:
        raise ValueError(f"wave.H: {w.H:g} m is smaller than dp = {dp:g} m: the wave spans less than one particle; use "
                         f"dp <= H / 3 = {w.H / 3:.4g} m (the paper's H/dp range is 3.5–12.5) or a higher wave")
    if w.theory == "solitary" and w.H >= BREAKING_RATIO * f.depth:
        raise ValueError(f"wave.H: a solitary wave of {w.H:g} m in the depth d = {f.depth:g} m "
                         f"(H/d = {w.H / f.depth:.3g}) reaches the breaking limit H/d < {BREAKING_RATIO} (McCowan "
                         "1894): no solitary wave of that height exists; lower wave.H or deepen flume.depth")
    if w.H > BREAKING_RATIO * f.depth:
        raise ValueError(f"wave.H: {w.H:g} m exceeds the breaking limit {BREAKING_RATIO} d = "
                         f"{BREAKING_RATIO * f.depth:.4g} m in the depth d = {f.depth:g} m (McCowan 1894): no regular "
                         "wave of that height exists; lower wave.H or deepen flume.depth")
    x_shore = f.length + f.depth / f.beach_slope  # where still water meets the beach
    where = (f"inside the water: 0 < x < {x_shore:.4g} m (piston at rest at x = 0, still water meets the beach at "
             f"x = {x_shore:.4g} m)")
    g = cfg.gauges
    xs = [(f"gauges.points[{k}].x", p.x) for k, p in enumerate(g.points)]
    xs += [(f"gauges.probes[{k}].x", p.x) for k, p in enumerate(g.probes)]
    xs += [(f"gauges.profile.{k}", getattr(g.profile, k)) for k in ("x_min", "x_max")]
    xs += [("objectives.x_bar", cfg.objectives.x_bar), ("wave.focus_x", w.focus_x)]
    if cfg.objectives.x_window is not None:
        xs += [(f"objectives.x_window[{k}]", v) for k, v in enumerate(cfg.objectives.x_window)]
    for key, x in xs:
        if x is not None and not 0.0 < x < x_shore:
            raise ValueError(f"{key}: {x:g} m lies outside the flume's water; give a position {where}")
    if f.width is not None:  # 3D: y inside the channel
        ys = [(f"gauges.points[{k}].y", p.y) for k, p in enumerate(g.points)]
        ys += [(f"gauges.probes[{k}].y", p.y) for k, p in enumerate(g.probes)] + [("gauges.profile.y", g.profile.y)]
        for key, y in ys:
            if y is not None and not 0.0 <= y <= f.width:
                raise ValueError(f"{key}: {y:g} m lies outside the channel (y from 0 to flume.width = {f.width:g} m); "
                                 f"give a y in that range, or leave it out for the centre line y = {f.width / 2:g} m")
    for k, p in enumerate(g.probes):
        bottom = max(0.0, (p.x - f.length) * f.beach_slope)
        crest = f.depth + 0.5 * w.H
        if not bottom < p.z < crest:
            where = 'above the crests' if p.z >= crest else 'in the bottom'
            raise ValueError(f"gauges.probes[{k}].z: {p.z:g} m is {where}"
                             f" at x = {p.x:g} m, where the water spans z = {bottom:.4g} to {crest:.4g} m (crests "
                             f"d + H/2); give a height in that range (below d - H/2 = {f.depth - 0.5 * w.H:.4g} m for "
                             "whole series)")
    pr = g.profile
    if pr.x_min is not None and pr.x_max is not None and not pr.x_max > pr.x_min:
        raise ValueError(f"gauges.profile.x_max: {pr.x_max:g} m must exceed x_min ({pr.x_min:g} m); swap or fix them")
    o = cfg.objectives
    for key, win in (("x_window", o.x_window), ("t_window", o.t_window)):
        if win is not None and not win[1] > win[0]:
            raise ValueError(f"objectives.{key}: [{win[0]:g}, {win[1]:g}] is empty; give [start, end] with end > start")
    if o.t_window is not None and o.t_window[0] < 0.0:
        raise ValueError(f"objectives.t_window: starts before t = 0 (got {o.t_window[0]:g} s); give [t0, t1] with "
                         "0 <= t0 < t1")
    _check_regular_wave(cfg)
    if cfg.physics.h_swl is not None and cfg.physics.h_swl > f.depth + f.freeboard:
        raise ValueError(f"physics.h_swl: {cfg.physics.h_swl:g} m is deeper than the flume's walls are high "
                         f"({f.depth + f.freeboard:g} m); leave it out (the still-water depth) or give the depth")


# --------------------------------------------------------------------------------------------------
# parameters of the kernels


def _check_shifting(cfg) -> None:
    """The free-surface threshold of shifting must lie below div r of the bulk, dim."""
    tfs = cfg.physics.shifting_tfs
    if tfs is not None and tfs >= cfg.dim:
        raise ValueError(f"physics.shifting_tfs: {tfs:g} is not below div r = {cfg.dim} of a {cfg.dim}D fluid's bulk, "
                         f"so every particle would count as free surface; give e.g. {1.5 if cfg.dim == 2 else 2.75} "
                         "(DualSPHysics's recommendation) or 0 (no free-surface treatment)")


def _gravity_and_depth(cfg) -> tuple[float, float]:
    """|g| [m/s^2] and the depth of the water at rest [m]: the flume's, or the fluid blocks' total height."""
    g = math.sqrt(sum(c * c for c in cfg.physics.gravity))
    if cfg.flume is not None:
        return g, cfg.flume.depth
    return g, max(b.max[-1] for b in cfg.fluid) - min(b.min[-1] for b in cfg.fluid)


def _check_float32(cfg) -> None:
    """h, eta^2, c0, B and the particle mass reach the kernels as float32: each must be a normal float32."""
    ph, dim, dp = cfg.physics, cfg.dim, cfg.dp
    g, depth = _gravity_and_depth(cfg)
    h_swl = ph.h_swl if ph.h_swl is not None else depth
    h = ph.coefh * math.sqrt(dim) * dp
    c0 = ph.coefsound * math.sqrt(g * h_swl)  # products, not powers: an overflow gives inf, not OverflowError
    values = [("h", h, "dp"), ("eta^2", ph.eta2_coef * h * h, "dp"),
              ("c0", c0, "physics.gravity, physics.h_swl or physics.coefsound"),
              ("B", c0 * c0 * ph.rho0 / ph.gamma, "physics.rho0"),
              ("particle mass", ph.rho0 * dp * dp * (dp if dim == 3 else 1.0), "dp or physics.rho0")]
    for name, v, keys in values:
        if not FLOAT32_TINY < v < FLOAT32_MAX:
            key = keys.split(" ")[0].rstrip(",")
            raise ValueError(f"{key}: gives {name} = {v:.3g}, outside the float32 range the kernels compute in "
                             f"({FLOAT32_TINY:.2g} to {FLOAT32_MAX:.2g}); change {keys} to SI values of a realistic "
                             "case (m, kg/m^3, m/s^2)")


# --------------------------------------------------------------------------------------------------
# densities, time step and sampling times


def _check_densities(cfg) -> None:
    """rho0 must lie inside the valid density range of the stability monitor: the particles start near rho0, and
    one outside [rho_min, rho_max] is excluded at the first check (every particle, for a range that misses rho0)."""
    rho0, st = cfg.physics.rho0, cfg.stability
    if st.rho_min < rho0 < st.rho_max:
        return
    key = "physics.rho0" if rho0 != 1000.0 else ("stability.rho_min" if rho0 <= st.rho_min else "stability.rho_max")
    raise ValueError(f"{key}: the reference density rho0 = {rho0:g} kg/m^3 lies outside the valid density range "
                     f"[{st.rho_min:g}, {st.rho_max:g}] kg/m^3 (stability.rho_min, rho_max): every particle starts "
                     f"near rho0 and would be excluded at the first check; give a range around rho0, e.g. "
                     f"stability.rho_min: {0.7 * rho0:.4g}, stability.rho_max: {1.3 * rho0:.4g} (DualSPHysics: 0.7 "
                     "and 1.3 rho0)")


def rest_time_step(cfg) -> float:
    """The time step at rest [s], min(CFL h / c0, CFL sqrt(h / |g|)) (Eq. 17 without flow), from the config alone."""
    ph, dim, dp = cfg.physics, cfg.dim, cfg.dp
    g, depth = _gravity_and_depth(cfg)
    h = ph.coefh * math.sqrt(dim) * dp
    c0 = ph.coefsound * math.sqrt(g * (ph.h_swl if ph.h_swl is not None else depth))
    return min(ph.cfl * h / c0, ph.cfl * math.sqrt(h / g))


def _check_time_step(cfg) -> None:
    """physics.dt_min below the time step at rest (else every step is raised to it), and a sine motion's period
    longer than a few time steps (else the motion is not resolved and its sampled table grows without bound)."""
    dt = rest_time_step(cfg)
    if cfg.physics.dt_min >= dt:
        raise ValueError(f"physics.dt_min: {cfg.physics.dt_min:g} s is not below the time step at rest, {dt:.3g} s "
                         "(CFL min(h/c0, sqrt(h/g))): every step would be raised to dt_min, past what the CFL "
                         f"condition allows, and the run would blow up; give dt_min well below it, e.g. {dt / 1e3:.2g} "
                         "(the default 1e-7)")
    for j, b in enumerate(cfg.boundaries):
        m = getattr(b, "motion", None)
        if m is not None and m.type == "sine" and m.period is not None and m.period < 10.0 * dt:
            raise ValueError(f"boundaries[{j}].motion.period: {m.period:g} s is shorter than 10 time steps at rest "
                             f"(dt = {dt:.3g} s): the motion would not be resolved; give a longer period")


def sampling_times(cfg) -> list[tuple[str, float]]:
    """(key, time [s]) of the profile times and the F_S instant (a run samples them when it reaches them)."""
    times = [(f"gauges.profile.times[{k}]", t) for k, t in enumerate(cfg.gauges.profile.times)]
    return times + ([("objectives.t_bar", cfg.objectives.t_bar)] if cfg.objectives.t_bar is not None else [])


def _check_sampling_times(cfg) -> None:
    """Profile times and the F_S instant not before the start: a run never reaches them. (After tmax they are a
    warning, `sphwarp.core.run_warnings`: a run in segments reaches them in a later --resume.)"""
    for key, t in sampling_times(cfg):
        if t < 0.0:
            raise ValueError(f"{key}: {t:g} s is before the run starts (t = 0), so nothing would be sampled there; "
                             f"give a time from 0 to tmax = {cfg.tmax:g} s")


def _check_regular_wave(cfg) -> None:
    """A regular (Stokes) wave must exist and fit the flume: steepness below Miche's (1944) breaking limit, a
    wavelength of at least 4 dp, crests below the walls' top, and a piston excursion S/2 shorter than the flume."""
    f, w, dp = cfg.flume, cfg.wave, cfg.dp
    if w.theory not in ("stokes2", "stokes3"):
        return
    from ..waves.dispersion import period_from_wavelength, wavelength
    from ..waves.wavemaker import piston_stroke

    T = w.T if w.T is not None else float(period_from_wavelength(w.L, f.depth))
    L = w.L if w.L is not None else float(wavelength(T, f.depth))
    limit = 0.142 * math.tanh(2.0 * math.pi * f.depth / L)
    if w.H / L > limit:
        raise ValueError(f"wave.H: the steepness H/L = {w.H:g} / {L:.4g} m = {w.H / L:.3g} exceeds the breaking limit "
                         f"0.142 tanh(kd) = {limit:.3g} (Miche 1944): no regular wave of that height and length "
                         "exists; "
                         f"lower wave.H below {limit * L:.4g} m or give a longer wave")
    if L < 4.0 * dp:
        raise ValueError(f"wave.{'L' if w.L is not None else 'T'}: the wavelength {L:.3g} m is shorter than 4 dp "
                         f"({4 * dp:g} m): the wave is not resolved; give a longer wave or a smaller dp")
    if f.freeboard <= 0.5 * w.H:
        raise ValueError(f"flume.freeboard: {f.freeboard:g} m does not reach above the crests, H/2 = {0.5 * w.H:g} m "
                         f"above still water: the water would top the walls and piston; give flume.freeboard > "
                         f"{0.5 * w.H:g} m (e.g. {max(2 * w.H, 0.5 * w.H + 3 * dp):.3g})")
    stroke = float(piston_stroke(w.H, T, f.depth))
    if 0.5 * stroke >= f.length:
        raise ValueError(f"wave.{'L' if w.L is not None else 'T'}: the piston would move {0.5 * stroke:.3g} m either "
                         f"way (stroke S = {stroke:.3g} m for H = {w.H:g} m, T = {T:.4g} s, d = {f.depth:g} m), more "
                         f"than the flume's {f.length:g} m; give a shorter wave (or a lower one)")
