"""The next step after a run that did not complete: which keys or options to change (summary `next_step`)."""

from __future__ import annotations

from typing import Mapping


def next_step(status: str, reason: str, causes: Mapping[str, int] | None = None) -> str:
    """What to try after a run that did not complete (empty when it did): the keys or options to change."""
    causes = causes or {}
    if status == "completed":
        return ""
    if status == "failed":
        return ("an error inside the run, not in the config: rerun with SPHWARP_DEBUG=1 in the environment for "
                "the traceback, and report it with summary.json")
    if status == "interrupted":
        resume = ("go on from where it stopped with `python -m sphwarp run CONFIG --out RUN_FOLDER --resume` (the "
                  "folder's checkpoint.npz; run_case(..., resume=True) in Python)")
        if reason.startswith("wall-time limit"):
            return (resume + ", raising stability.wall_time_limit (or removing it); or make the run cheaper (a "
                    "coarser dp, a shorter tmax); `python -m sphwarp validate CONFIG` estimates the cost")
        return "the data so far are readable in the run folder; " + resume
    if "time step collapsed" in reason:
        return ("forces too large for the time step: lower physics.cfl, raise physics.alpha, or add density "
                "diffusion (--set physics.density_diffusion=fourtakas2019); stability.max_dt_min_steps sets how "
                "many raises to dt_min are allowed")
    tips = []
    if causes.get("left_domain"):
        tips.append("enlarge `domain` (or raise the walls) if the water leaves it on purpose")
    if causes.get("density_below_min") or causes.get("density_above_max") or causes.get("non_finite"):
        tips.append("add density diffusion (--set physics.density_diffusion=fourtakas2019), raise physics.alpha "
                    "or lower physics.cfl")
    if not tips:
        tips.append("lower physics.cfl or raise physics.alpha")
    return ("; ".join(tips) + "; particles.pvd (point data `excluded`) shows where it went wrong, and "
            "stability.max_excluded_fraction sets the limit")
