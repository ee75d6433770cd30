"""Device reductions over the fluid for the run's diagnostics: a handful of numbers read back instead of
the whole particle state (DualSPHysics likewise reduces on the GPU and copies scalars).

One pass over the particles in whatever order the state is (cell order), fluid identified by its
scene index (pid < n_fluid; excluded fluid still counts as fluid, and is left out of the sums):
  out[0] = sum |v|^2, out[1] = max |v|^2 (float64 accumulation of the float32 velocity),
  out[2] = sum rho, out[3] = min rho, out[4] = max rho, out[5] = active fluid particles.
"""


import functools
import math

import numpy as np
import warp as wp

from .codes import CODE_EXCLUDED
from .params import vec_types

SLOTS = 6  # the reduced values above


@functools.lru_cache(maxsize=None)
def fluid_summary_kernel(dim: int):
    vec, _ = vec_types(dim)

    @wp.kernel
    def fluid_summary(v: wp.array(dtype=vec), rho: wp.array(dtype=wp.float64), code: wp.array(dtype=wp.int32),
                      pid: wp.array(dtype=wp.int32), n_fluid: int, out: wp.array(dtype=wp.float64)):
        i = wp.tid()
        if pid[i] >= n_fluid or code[i] == CODE_EXCLUDED:
            return
        s2 = wp.float64(wp.dot(v[i], v[i]))
        r = rho[i]
        wp.atomic_add(out, 0, s2)
        wp.atomic_max(out, 1, s2)
        wp.atomic_add(out, 2, r)
        wp.atomic_min(out, 3, r)
        wp.atomic_max(out, 4, r)
        wp.atomic_add(out, 5, wp.float64(1.0))

    return fluid_summary


def initial_summary() -> np.ndarray:
    """The identity of each slot's reduction (sums 0, min +inf, max -inf; max |v|^2 from 0)."""
    return np.array([0.0, 0.0, 0.0, math.inf, -math.inf, 0.0])


def summary_values(out: np.ndarray, n_fluid: int, mass_fluid: float) -> dict:
    """The diagnostics row from the reduced slots (NaN densities when no fluid particle is active)."""
    active = int(round(out[5]))
    has = active > 0
    return {
        "kinetic_energy": 0.5 * mass_fluid * float(out[0]),
        "velocity_max": math.sqrt(float(out[1])),
        "density_mean": float(out[2]) / active if has else math.nan,
        "density_min": float(out[3]) if has else math.nan,
        "density_max": float(out[4]) if has else math.nan,
        "excluded": n_fluid - active,
    }
