"""Free-surface gauges on the device: the DualSPHysics "swl" method.

Along a vertical line at x, the kernel-interpolated mass density of the fluid,
rho~(x, z) = sum_b m_b W(|(x, z) - r_b|, h) over active fluid particles b, is sampled at levels
z_k = z_lo + k dz. Inside the fluid rho~ ~ rho0; at a free surface the kernel is half covered and
rho~ ~ rho0 / 2. The surface is the first level, going up from z_lo, where rho~ falls below
`threshold` * rho0, linearly interpolated between the two levels around the crossing; the
elevation is eta = z_surface - d. A result is always finite: a line that never reaches the
threshold (dry within the scanned range) reports z_lo - d, one that never falls below it (the
surface above the range) z_hi - d; `clipped` counts such lines per sample.
"""

import functools

import numpy as np
import warp as wp

from ..core.params import params_struct, vec_types
from ..kernels.smoothing import kernel_funcs
from ..core.codes import CODE_FLUID
from ..neighbors.cell_list import cell_range_func

wp.set_module_options({"enable_backward": False})  # forward-only kernels: no adjoints generated


@functools.lru_cache(maxsize=None)
def gauge_kernels(dim: int, kernel: str):
    vec, _ = vec_types(dim)
    Params = params_struct(dim)
    w_func, _ = kernel_funcs(kernel)
    neighbor_cell_range = cell_range_func(dim)
    zc = dim - 1

    @wp.kernel
    def sample_mass_density(x: wp.array(dtype=vec), code: wp.array(dtype=wp.int32), sorted_index: wp.array(dtype=wp.int32),
                            cell_begin: wp.array(dtype=wp.int32), p: Params,
                            gauge_x: wp.array(dtype=float), y_mid: float, z_lo: float, dz: float, levels: int,
                            rho_line: wp.array(dtype=float)):
        tid = wp.tid()
        g = tid // levels
        k = tid - g * levels
        pt = vec()
        pt[0] = gauge_x[g]
        pt[zc] = z_lo + float(k) * dz
        if wp.static(dim == 3):
            pt[1] = y_mid
        xlo, xhi, ylo, yhi, zlo, zhi = neighbor_cell_range(pt, p)
        total = float(0.0)
        for cz in range(zlo, zhi + 1):
            for cy in range(ylo, yhi + 1):
                row = p.nx * (cy + p.ny * cz)
                for s in range(cell_begin[row + xlo], cell_begin[row + xhi + 1]):
                    b = sorted_index[s]
                    if code[b] == CODE_FLUID:
                        r = pt - x[b]
                        r2 = wp.dot(r, r)
                        if r2 < p.support2:
                            total += p.mass_fluid * w_func(wp.sqrt(r2) / p.h, p.sigma)
        rho_line[tid] = total

    @wp.kernel
    def find_surface(rho_line: wp.array(dtype=float), levels: int, z_lo: float, dz: float, threshold: float,
                     depth: float, eta: wp.array(dtype=float)):
        g = wp.tid()
        base = g * levels
        out = z_lo - depth
        seen_fluid = bool(False)
        for k in range(levels):
            r = rho_line[base + k]
            if r >= threshold:
                seen_fluid = True
            elif seen_fluid:
                r0 = rho_line[base + k - 1]
                z0 = z_lo + float(k - 1) * dz
                out = z0 + dz * (r0 - threshold) / (r0 - r) - depth
                break
        if seen_fluid and rho_line[base + levels - 1] >= threshold:
            out = z_lo + float(levels - 1) * dz - depth
        eta[g] = out

    return sample_mass_density, find_surface


class SurfaceGauges:
    """A set of vertical gauge lines at positions `x` [m]; `sample(solver)` returns eta [m] per line."""

    def __init__(self, solver, x, depth: float, z_lo: float, z_hi: float, dz: float, threshold: float, y_mid: float = 0.0):
        self.solver = solver
        dev = solver.device
        self.x = np.asarray(x, dtype=np.float64)
        self.depth, self.z_lo, self.dz = depth, z_lo, dz
        self.levels = int(np.ceil((z_hi - z_lo) / dz)) + 1
        self.y_mid = y_mid
        self.threshold = threshold * solver.model.params.rho0
        self._x = wp.array(self.x.astype(np.float32), dtype=float, device=dev)
        self._rho = wp.zeros(len(self.x) * self.levels, dtype=float, device=dev)
        self._eta = wp.zeros(len(self.x), dtype=float, device=dev)
        f = solver.model.features
        self._sample, self._find = gauge_kernels(f.dim, f.kernel)

    def sample(self, view=None) -> np.ndarray:
        """Elevation at every line for the solver's current state; the cell list is built on it here, or once
        per event by `view` (`sphwarp.observers.View.build_cells`) when the run loop passes one."""
        s, m, c = self.solver.state, self.solver.model, self.solver.cells
        dev = self.solver.device
        if view is None:
            c.build(s.xf, s.code, m.params)
        else:
            view.build_cells()
        wp.launch(self._sample, dim=len(self.x) * self.levels, device=dev,
                  inputs=[s.xf, s.code, c.sorted_index, c.cell_begin, m.params, self._x, self.y_mid,
                          self.z_lo, self.dz, self.levels, self._rho])
        wp.launch(self._find, dim=len(self.x), device=dev,
                  inputs=[self._rho, self.levels, self.z_lo, self.dz, self.threshold, self.depth, self._eta])
        eta = self._eta.numpy().astype(np.float64)
        top = self.z_lo + (self.levels - 1) * self.dz - self.depth
        self.clipped = int(np.count_nonzero(np.isclose(eta, self.z_lo - self.depth) | np.isclose(eta, top)))
        return eta

    def mass_density_lines(self) -> np.ndarray:
        """The last sampled rho~ as (lines, levels) (for tests and diagnostics)."""
        return self._rho.numpy().reshape(len(self.x), self.levels)
