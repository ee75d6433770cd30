"""Reordering the particle arrays into cell order after each cell-list build.

new[s] = old[sorted_index[s]] for every per-particle array (once per step), so that the particles of one cell, and
of one row of cells, are contiguous in memory: the interaction kernel then reads its neighbours as
ranges of slots without an index indirection, and threads of one warp (neighbouring slots) read
neighbouring memory. DualSPHysics reorders the same way at every cell division
(Dominguez et al. 2011, "Neighbour lists in smoothed particle hydrodynamics"). `pid` follows the
particles, so the original index of the particle in any slot stays known (outputs, motion tables).
"""


import functools

import warp as wp

from ..core.params import vec_types

wp.set_module_options({"enable_backward": False})  # forward-only kernels: no adjoints generated


@functools.lru_cache(maxsize=None)
def reorder_kernels(dim: int):
    """The gather_state kernel for `dim` (the whole state into cell order)."""
    vec, vecd = vec_types(dim)

    @wp.kernel
    def gather_state(order: wp.array(dtype=wp.int32),
                     x: wp.array(dtype=vecd), xf: wp.array(dtype=vec), v: wp.array(dtype=vec),
                     rho: wp.array(dtype=wp.float64), code: wp.array(dtype=wp.int32), pid: wp.array(dtype=wp.int32),
                     x_out: wp.array(dtype=vecd), xf_out: wp.array(dtype=vec), v_out: wp.array(dtype=vec),
                     rho_out: wp.array(dtype=wp.float64), code_out: wp.array(dtype=wp.int32),
                     pid_out: wp.array(dtype=wp.int32)):
        s = wp.tid()
        i = order[s]
        x_out[s] = x[i]
        xf_out[s] = xf[i]
        v_out[s] = v[i]
        rho_out[s] = rho[i]
        code_out[s] = code[i]
        pid_out[s] = pid[i]

    return gather_state
