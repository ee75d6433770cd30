"""One real evaluation: a pure, picklable function of a parameter dict, so any runner can ship it.

An *evaluator* is any callable ``fn(params: dict[str, float], **options) -> Mapping`` that returns
the objective values by name; if it accepts a ``workdir`` keyword it gets its own folder, and if it
accepts ``cost_key`` it is told the config's ``cost_key``. A raised exception, a ``status`` other
than ``"completed"``, a missing or non-finite objective all mark the design *failed* (recorded,
never fatal; a result key ``<objective>_reason`` says why an objective is missing). A
``KeyboardInterrupt`` is let through: an interrupted run is not finished and is re-run on resume.

The objective ``cost`` is the result's ``cost`` if it has one, else its key ``cost_key`` (default
``wall_time_s``; when the evaluator does not return it, the measured wall time of the call), so
cost can sit on the Pareto front next to the errors.
"""

from __future__ import annotations

import functools
import importlib
import inspect
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml

if TYPE_CHECKING:
    from calib.config import CalibConfig, VerifyCase


@dataclass(frozen=True)
class EvaluatorSpec:
    """What a worker needs to evaluate a design: the evaluator's import path and its keywords."""

    target: str
    options: Mapping[str, Any]
    objectives: tuple[str, ...]
    cost_key: str = "wall_time_s"

    @classmethod
    def from_config(cls, config: CalibConfig, case: VerifyCase | None = None) -> EvaluatorSpec:
        """From a :class:`calib.config.CalibConfig`; a :class:`calib.config.VerifyCase` replaces
        ``base_config`` and updates the options (top-level keys replaced, not merged)."""
        options = dict(config.evaluator_options)
        base_config = case.base_config if case is not None and case.base_config else config.base_config
        if base_config is not None:
            options["base_config"] = base_config
        if case is not None:
            options.update(case.options)
        return cls(config.evaluator, options, tuple(config.objectives), config.cost_key)


@dataclass(frozen=True)
class Evaluation:
    """The outcome of one real evaluation. ``objectives`` are NaN where the design failed."""

    objectives: np.ndarray
    status: str  # "completed" | "failed"
    reason: str
    wall_time_s: float
    workdir: str
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "completed"

    @classmethod
    def failed(cls, n_objectives: int, reason: str, wall_time_s: float = 0.0, workdir: str = "", info=None):
        return cls(np.full(n_objectives, np.nan), "failed", reason, wall_time_s, workdir, dict(info or {}))


@functools.cache
def resolve_evaluator(target: str) -> Callable[..., Mapping[str, Any]]:
    """Import ``"package.module:function"``; raises ``ValueError`` with a one-line reason."""
    module_name, sep, attribute = target.partition(":")
    if not sep or not module_name or not attribute:
        raise ValueError(
            f"evaluator must look like 'package.module:function', got {target!r} (e.g. calib.analytic:pareto5, "
            "or calib.evaluate:sphwarp_flume)"
        )
    try:
        function = getattr(importlib.import_module(module_name), attribute)
    except (ImportError, AttributeError) as error:
        raise ValueError(
            f"cannot import evaluator {target!r}: {error}; check the spelling, and that the module is installed "
            "or importable from the working directory"
        ) from None
    if not callable(function):
        raise ValueError(f"evaluator {target!r} is not callable; point it at a function f(params, **options)")
    return function


def _accepts(function: Callable, keyword: str) -> bool:
    parameters = inspect.signature(function).parameters.values()
    return any(p.name == keyword or p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters)


def _number(value: Any) -> float | None:
    try:
        return float(value)
    except (TypeError, ValueError):
        return None


def evaluate_design(spec: EvaluatorSpec, params: dict[str, float], workdir: str) -> Evaluation:
    """Run the evaluator on one design and classify the outcome (see the module docstring)."""
    function = resolve_evaluator(spec.target)
    n = len(spec.objectives)
    options = dict(spec.options)
    if _accepts(function, "workdir"):
        Path(workdir).mkdir(parents=True, exist_ok=True)
        options["workdir"] = workdir
    else:
        workdir = ""
    if _accepts(function, "cost_key") and "cost_key" not in options:
        options["cost_key"] = spec.cost_key
    start = time.perf_counter()
    try:
        result = dict(function(dict(params), **options))
    except Exception as error:  # a failed design, never a crash
        message = "; ".join(line.strip() for line in str(error).splitlines() if line.strip())
        return Evaluation.failed(n, f"{type(error).__name__}: {message}", time.perf_counter() - start, workdir)
    elapsed = time.perf_counter() - start
    reported = _number(result.get("wall_time_s"))
    wall_time_s = reported if reported is not None and math.isfinite(reported) else elapsed
    info = {k: v for k, v in result.items() if isinstance(v, (bool, int, float, str)) and k not in spec.objectives}
    status = result.get("status", "completed")
    if status != "completed":
        detail = result.get("reason") or ""
        return Evaluation.failed(n, f"status {status}" + (f": {detail}" if detail else ""), wall_time_s, workdir, info)
    values = []
    for name in spec.objectives:
        if name == "cost" and "cost" not in result:
            value = _number(result.get(spec.cost_key, wall_time_s if spec.cost_key == "wall_time_s" else None))
        else:
            value = _number(result.get(name))
        why = result.get(f"{name}_reason")
        why = f": {why}" if why else ""
        if value is None:
            return Evaluation.failed(n, f"objective {name} missing or not a number{why}", wall_time_s, workdir, info)
        if not math.isfinite(value):
            return Evaluation.failed(n, f"objective {name} is {value}{why}", wall_time_s, workdir, info)
        values.append(value)
    return Evaluation(np.array(values), "completed", "", wall_time_s, workdir, info)


# --- the sphwarp wave-flume evaluator -------------------------------------------------------------

#: Calibration parameter -> sphwarp config key (dotted). ``H_dp`` is special: dp = wave.H / H_dp.
SPHWARP_KEYS = {
    "coefsound": "physics.coefsound",
    "alpha": "physics.alpha",
    "coefh": "physics.coefh",
    "cfl": "physics.cfl",
}

#: sphwarp ``output.*`` settings of a calibration run unless the evaluator's ``output`` option
#: changes them: no ParaView frames, no progress bar, no restart checkpoint (``run.h5``,
#: ``summary.json`` and the case plot follow the base config).
CALIBRATION_OUTPUT = {"vtk": False, "progress": False, "checkpoint": False}

#: Errors of each velocity probe (``gauges.probes``) that :func:`sphwarp_flume` returns as ``<probe>_<name>``.
PROBE_OBJECTIVES = ("u_rel_rms", "w_rel_rms", "p_dynamic_rel_rms")

#: Results of :func:`sphwarp_flume` that can serve as ``cost_key``.
SPHWARP_COST_KEYS = ("wall_time_s", "particle_steps", "steps", "particles")


def _lookup(mapping: Mapping[str, Any], dotted: str) -> Any:
    for part in dotted.split("."):
        mapping = mapping[part]
    return mapping


def sphwarp_overrides(params: Mapping[str, float], wave_height_m: float | None) -> dict[str, float]:
    """sphwarp config overrides (dotted keys) for a design.

    ``H_dp`` sets the particle spacing ``dp = H / H_dp`` (m) from the wave height ``H`` (m); the
    other Table-1 names map through :data:`SPHWARP_KEYS`; a name containing a dot is taken as a
    sphwarp config key itself, so any config value can be calibrated.
    """
    overrides = {}
    for name, value in params.items():
        if name == "H_dp":
            if wave_height_m is None:
                raise ValueError("the base config sets no wave.H, needed for H_dp -> dp; add wave.H to it or drop H_dp")
            overrides["dp"] = wave_height_m / value
        elif name in SPHWARP_KEYS or "." in name:
            overrides[SPHWARP_KEYS.get(name, name)] = float(value)
        else:
            raise ValueError(f"parameter {name!r} has no sphwarp config key (use a dotted key such as physics.{name})")
    return overrides


def _design_settings(params: Mapping[str, float], base: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict:
    """Fixed ``overrides`` plus the design's, the wave height taken from the overrides or the base."""
    try:
        wave_height_m = float(overrides["wave.H"] if "wave.H" in overrides else _lookup(base, "wave.H"))
    except (KeyError, TypeError):
        wave_height_m = None
    return {**overrides, **sphwarp_overrides(params, wave_height_m)}


def sphwarp_config(params: Mapping[str, float], base_config: str, overrides: Mapping[str, Any] | None = None) -> dict:
    """The base config (YAML mapping) with a design's overrides written in: a ready sphwarp config."""
    config = yaml.safe_load(Path(base_config).read_text())
    for dotted, value in _design_settings(params, config, overrides or {}).items():
        *parents, leaf = dotted.split(".")
        node = config
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    return config


def sphwarp_run_settings(
    params: Mapping[str, float],
    base: Mapping[str, Any],
    overrides: Mapping[str, Any] | None = None,
    output: Mapping[str, Any] | None = None,
    wall_time_limit: float | None = None,
) -> dict[str, Any]:
    """Every sphwarp override (dotted key) of a calibration run, later ones winning:
    :data:`CALIBRATION_OUTPUT` updated by ``output`` (as ``output.<key>``), the wall-time limit
    (``stability.wall_time_limit``, s), the fixed ``overrides``, and the design's own keys."""
    settings: dict[str, Any] = {f"output.{k}": v for k, v in {**CALIBRATION_OUTPUT, **(output or {})}.items()}
    if wall_time_limit is not None:
        settings["stability.wall_time_limit"] = float(wall_time_limit)
    settings.update(_design_settings(params, base, overrides or {}))
    return settings


# Design keys through which sphwarp's step estimate is the closed form of sphwarp.core.derived.derive
# (h = coefh sqrt(dim) dp, c0 = coefsound sqrt(g h_swl) with h_swl the fluid's whole layers of dp,
# dt = cfl min(h / c0, sqrt(h / g))), and keys
# that do not enter it; any other key is estimated exactly, one config per design.
_STEP_KEYS = frozenset({"dp", "physics.coefh", "physics.cfl", "physics.coefsound", "tmax"})
_NO_STEP_EFFECT = frozenset({"physics.alpha"})


def sphwarp_steps_estimate(
    X: np.ndarray, names, *, base_config: str, overrides: Mapping[str, Any] | None = None
) -> np.ndarray:
    """sphwarp's a-priori step count (``estimate_cost``: tmax over the time step at rest) of each design,
    rows of ``X`` with columns ``names``, without building a scene: exact, and vectorised where the
    design's keys are those of :data:`_STEP_KEYS` (the Table-1 parameters)."""
    from sphwarp import api  # lazily: calib imports without Warp
    from sphwarp.core.derived import derive
    from sphwarp.geometry.flume import fluid_extent

    X = np.atleast_2d(np.asarray(X, dtype=float))
    base = yaml.safe_load(Path(base_config).read_text())
    fixed = dict(overrides or {})
    settings = [_design_settings(dict(zip(names, row)), base, fixed) for row in X]

    def exact(setting):
        cfg = api.load_config(base_config, setting)
        d = derive(cfg)
        return math.ceil(cfg.tmax / min(d.dt_cv0, d.dt_f_gravity))

    varying = set().union(*(set(s) - set(fixed) for s in settings)) if settings else set()
    if not varying <= _STEP_KEYS | _NO_STEP_EFFECT:
        return np.array([exact(s) for s in settings], dtype=float)
    ref = api.load_config(base_config, settings[0])
    d = derive(ref)
    ph = ref.physics
    refs = {"dp": ref.dp, "physics.coefh": ph.coefh, "physics.cfl": ph.cfl, "physics.coefsound": ph.coefsound,
            "tmax": ref.tmax}
    col = {k: np.array([float(s.get(k, v)) for s in settings]) for k, v in refs.items()}
    h = col["physics.coefh"] * math.sqrt(ref.dim) * col["dp"]
    if ph.h_swl is not None:
        h_swl = np.full(len(h), ph.h_swl)
    else:  # the still-water depth is whole particle layers, so it moves with dp (sphwarp.core.derived.derive)
        h_swl = np.array([float(np.subtract(*fluid_extent(ref.model_copy(update={"dp": dp}))[::-1]))
                          for dp in col["dp"]])
    c0 = col["physics.coefsound"] * np.sqrt(max(d.g, 1e-12) * h_swl)
    dt_cv = col["physics.cfl"] * h / c0
    dt_f = col["physics.cfl"] * np.sqrt(h / d.g) if d.g > 0 else np.full(len(h), np.inf)
    return np.ceil(col["tmax"] / np.minimum(dt_cv, dt_f))


def sphwarp_flume_rejects(
    X: np.ndarray, names, *, base_config: str, overrides: Mapping[str, Any] | None = None,
    max_steps: float | None = None, **_other_options: Any
) -> np.ndarray:
    """Which designs :func:`sphwarp_flume` would reject before running (its ``max_steps`` test), for the
    surrogate search to treat as infeasible (:func:`known_rejections`); all False without ``max_steps``.
    ``max_particle_steps`` needs the particle count of a built scene and is left to the failure model."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    if max_steps is None:
        return np.zeros(len(X), dtype=bool)
    return sphwarp_steps_estimate(X, names, base_config=base_config, overrides=overrides) > max_steps


def known_rejections(spec: EvaluatorSpec, names) -> Callable[[np.ndarray], np.ndarray] | None:
    """The evaluator's a-priori rejection test as ``f(X) -> bool array``, or None if it has none.

    An evaluator may carry an attribute ``rejects(X, names, **options) -> bool array`` (the
    evaluator options are passed, ignore those you do not use): designs it flags are ones the
    evaluator would fail without running. The surrogate search (Phase 2) treats them as infeasible,
    so Phase 3 never proposes a design that cannot be verified. :func:`sphwarp_flume` has one."""
    function = resolve_evaluator(spec.target)
    rejects = getattr(function, "rejects", None)
    if rejects is None:
        return None
    names, options = tuple(names), dict(spec.options)
    return lambda X: np.asarray(rejects(X, names, **options), dtype=bool)


def sphwarp_flume(
    params: Mapping[str, float],
    *,
    workdir: str,
    base_config: str,
    overrides: Mapping[str, Any] | None = None,
    output: Mapping[str, Any] | None = None,
    wall_time_limit: float | None = None,
    max_steps: float | None = None,
    max_particle_steps: float | None = None,
    device: str | None = None,
    cost_key: str = "wall_time_s",
) -> dict[str, Any]:
    """One sphwarp wave-flume run of a design into ``workdir``; returns F_S, F_T (paper Eqs. 23-24), cost, status.

    The design maps onto the base config (``base_config``, a sphwarp YAML file with a ``wave.H``)
    through :func:`sphwarp_overrides`: ``dp = wave.H / H_dp`` and the four physics keys. Fixed
    ``overrides`` (dotted sphwarp keys, e.g. another wave for a verify case) apply before the
    design; ``output`` updates :data:`CALIBRATION_OUTPUT` (e.g. ``{plot: false}``, or
    ``{vtk: true}`` to keep frames); ``wall_time_limit`` (s) stops a run as too expensive, and
    ``max_steps`` / ``max_particle_steps`` reject a design before it runs when sphwarp's estimate
    (``tmax`` over the time step at rest, times the particle count) exceeds them: the expensive
    corners of the space (small CFL and coefh, large coefsound) cost nothing and become a failure
    region that the surrogate search learns to avoid. Evaluator options in the calibration config
    (``evaluator_options``) set all of these, and ``device`` (None: CUDA when present, else the
    CPU; a Dask worker pinned to a GPU sees only it).

    Returned keys: ``F_S``, ``F_T`` (in the base config's ``objectives`` convention, default RMS-normalised
    with the piston's phase; NaN when sphwarp computed none, with ``F_S_reason`` / ``F_T_reason`` saying
    why, e.g. an empty window), the same against each Stokes order (``F_S_stokes2``, ``F_T_stokes3``,
    ...), ``F_S_paper``, ``F_T_paper`` in the paper's convention (normalised by H, piston phase:
    ``sphwarp.cases.flume.PAPER_CONVENTION``) against the config's theory and ``F_S_paper_stokes3``, ... against
    each order, for every velocity probe ``<probe>_u_rel_rms``,
    ``<probe>_w_rel_rms`` and ``<probe>_p_dynamic_rel_rms`` (:data:`PROBE_OBJECTIVES`; any of these can be
    a calibration objective), ``status`` and ``reason`` of the run
    (``unstable``, ``failed``, ``interrupted`` by the wall-time limit, or ``rejected`` by the
    estimate, make a failed design), ``steps_estimate``, ``particle_steps_estimate``,
    ``wall_time_s`` (the run loop's, without the scene build and kernel loading), ``steps``,
    ``particles`` (fluid + boundary), ``particle_steps`` (particles x steps, a noise-free cost:
    ``cost_key: particle_steps``), ``throughput_particle_steps_per_s``, ``sim_time``, ``dp`` and
    ``cost`` (the result named by ``cost_key``, one of :data:`SPHWARP_COST_KEYS`). A run stopped by
    Ctrl-C raises ``KeyboardInterrupt``, so that the design counts as unfinished and is re-run on
    resume. An invalid resulting config raises ``sphwarp.api.ConfigError`` (a failed design).
    """
    from sphwarp import api  # lazily: calib imports without Warp

    if cost_key not in SPHWARP_COST_KEYS:
        raise ValueError(f"cost_key {cost_key!r}: sphwarp_flume returns {', '.join(SPHWARP_COST_KEYS)}")
    base = yaml.safe_load(Path(base_config).read_text())
    settings = sphwarp_run_settings(params, base, overrides, output, wall_time_limit)
    config = api.load_config(base_config, settings)
    simulation = api.Simulation(config, workdir, device=device, quiet=True)
    estimate = api.estimate_cost(config, simulation.derived, len(simulation.scene.types))
    estimates = {
        "steps_estimate": int(estimate["steps_estimate"]),
        "particle_steps_estimate": float(estimate["particle_steps_estimate"]),
    }
    for limit_name, limit_value, key in (
        ("max_steps", max_steps, "steps_estimate"),
        ("max_particle_steps", max_particle_steps, "particle_steps_estimate"),
    ):
        if limit_value is not None and estimates[key] > limit_value:
            return {
                "status": "rejected",
                "reason": f"estimated {estimates[key]:.3g} {key.removesuffix('_estimate').replace('_', '-')} "
                f"exceed {limit_name} = {limit_value:.3g}",
                "particles": len(simulation.scene.types),
                "dp": float(config.dp),
                "wall_time_s": 0.0,
                **estimates,
            }
    summary = simulation.run()
    status, reason = summary["status"], summary.get("reason") or ""
    limit = config.stability.wall_time_limit
    if status == "interrupted" and not (limit is not None and summary["wall_time_s"] >= limit):
        raise KeyboardInterrupt(f"sphwarp run in {workdir} was interrupted: {reason}")
    metrics = summary.get("metrics") or {}
    particles = int(summary.get("particles_fluid", 0)) + int(summary.get("particles_boundary", 0))
    steps = int(summary.get("steps", 0))
    result: dict[str, Any] = {
        "status": status,
        "reason": reason,
        "wall_time_s": float(summary["wall_time_s"]),
        "steps": steps,
        "particles": particles,
        "particle_steps": particles * steps,
        "throughput_particle_steps_per_s": float(summary.get("throughput_particle_steps_per_s") or math.nan),
        "sim_time": float(summary.get("sim_time") or 0.0),
        "dp": float(config.dp),
        **estimates,
    }
    # F_S, F_T (the config's convention and theory), the same against each Stokes order and in the paper's
    # convention, and every velocity probe's errors (objective names a calibration may list, e.g.
    # objectives: [F_S_paper, F_T_paper], [F_S_stokes3, F_T_stokes3] or [F_T, P_mid_u_rel_rms])
    by_theory = metrics.get("by_theory") or {}
    paper = (metrics.get("by_convention") or {}).get(metrics.get("paper_convention")) or {}
    for name in ("F_S", "F_T"):
        values = {name: metrics.get(name), f"{name}_paper": metrics.get(f"{name}_paper")}
        for order in (2, 3):
            values[f"{name}_stokes{order}"] = (by_theory.get(f"stokes{order}") or {}).get(name)
            values[f"{name}_paper_stokes{order}"] = (paper.get(f"stokes{order}") or {}).get(name)
        reason = (metrics.get(f"{name}_reason") or metrics.get("error")
                  or f"sphwarp's {config.case} case computes no {name}")
        for key, value in values.items():
            result[key] = math.nan if value is None else float(value)
            if value is None:
                result[f"{key}_reason"] = reason
    for probe, pm in (metrics.get("probes") or {}).items():
        for name in PROBE_OBJECTIVES:
            value, key = pm.get(name), f"{probe}_{name}"
            result[key] = math.nan if value is None else float(value)
            if value is None:
                result[f"{key}_reason"] = pm.get("reason") or f"probe {probe} computed no {name}"
    result["cost"] = float(result[cost_key])
    return result


sphwarp_flume.rejects = sphwarp_flume_rejects  # see known_rejections
