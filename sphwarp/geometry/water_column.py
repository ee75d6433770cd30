"""The water surface over each boundary particle at t = 0, from which its initial (hydrostatic) density follows.

A boundary particle b at (x_b, [y_b,] z_b) lies under the water column of every fluid particle f whose
horizontal distance to it is within the kernel support,

    |(x_f, y_f) - (x_b, y_b)| <= 2h,

and its surface z_s(b) is the highest free surface among those particles' blocks (each block's surface is the
top face of its particle layers, `lattice_top`). Its initial pressure is the hydrostatic one of that column,
extrapolated into the wall below the fluid,

    P_b = rho0 |g| max(z_s(b) - z_b, 0),   and   P_b = 0 where no fluid particle lies within 2h horizontally,

so a floor or beach under the water carries the weight of the water above it, a side wall or piston beside
water of surface z_s carries rho0 |g| (z_s - z_b) below z_s and nothing above, and a dry floor (ahead of a
dam-break column, past a shoreline, behind a piston further than 2h from the water) starts at
rho0 (P = 0). The 2h reach is what lets wall layers beside the fluid, and floor particles a few dp past a
block's edge, carry the pressure of the fluid their kernel touches at t = 0. Only the fluid particles that the
scene keeps count (not those inside a solid polygon such as a beach, nor those dropped next to a boundary).
"""

from __future__ import annotations

import numpy as np


def boundary_water_surface(boundary: np.ndarray, fluid: np.ndarray, fluid_surface: np.ndarray,
                           reach: float) -> np.ndarray:
    """z_s [m] over each boundary particle (rule in the module docstring); -inf where no fluid particle lies
    within `reach` [m] (2h) horizontally. `boundary` (n, dim) and `fluid` (m, dim) are positions [m], the last
    axis vertical; `fluid_surface` (m,) is the free surface of each fluid particle's block [m]."""
    from scipy.spatial import cKDTree

    surface = np.full(len(boundary), -np.inf)
    if len(boundary) == 0 or len(fluid) == 0:
        return surface
    horizontal = slice(0, boundary.shape[1] - 1)
    for top in np.unique(fluid_surface)[::-1]:  # highest block first: the first surface found is the maximum
        todo = np.flatnonzero(surface == -np.inf)
        if len(todo) == 0:
            break
        tree = cKDTree(fluid[fluid_surface == top, horizontal])
        dist, _ = tree.query(boundary[todo, horizontal], k=1, distance_upper_bound=reach * (1.0 + 1e-9))
        surface[todo[np.isfinite(dist)]] = top
    return surface
