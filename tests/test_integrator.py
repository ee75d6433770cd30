"""The symplectic integrator's density update against its closed form, at the tiny per-step changes of a wave."""

import numpy as np
import warp as wp

from conftest import base_tank
from sphwarp.api import build_scene, derive, load_config
from sphwarp.integrators.symplectic import symplectic_kernels
from sphwarp.solver import Solver


def test_density_keeps_increments_below_float32_resolution(device):
    """A wave at H/dp 10 changes a particle's density by ~1e-4 kg/m^3 per step, below float32's spacing at
    1000 kg/m^3 (6.1e-5) and far below what (2 - eps)/(2 + eps) resolves in float32 (|eps| > 1.2e-7).
    With a constant rate drho/dt = -0.5 kg/m^3/s and dt = 1e-4 s, 2000 predictor-corrector steps must
    give rho^n = rho^0 prod (2 - eps_k)/(2 + eps_k), eps_k = -drho dt / rho_half_k (float64 on the host),
    i.e. a change of -0.1 kg/m^3, within 1e-6 kg/m^3 (float64 round-off over 2000 steps is ~1e-10)."""
    cfg = load_config(base_tank())
    d = derive(cfg)
    solver = Solver(cfg, d, build_scene(cfg, d.b), device=device)
    m, s = solver.model, solver.state
    n = m.particle_count
    predict, correct, _ = symplectic_kernels(cfg.dim, m.features.moving, m.features.damping)
    drho_rate, dt = -0.5, 1.0e-4
    solver.acc.zero_()
    solver.drho.fill_(drho_rate)
    solver.dt.fill_(dt)
    rho0 = s.rho.numpy().copy()
    motion = [m.x0, m.body, m.table_disp, m.table_vel]
    for _ in range(2000):
        wp.launch(predict, dim=n, device=solver.device,
                  inputs=[s.x, s.v, s.rho, s.code, solver.acc, solver.drho, solver.dt, solver.time, m.params, s.pid,
                          *motion, solver.xf_half, solver.v_half, solver.rho_half, solver.counters])
        wp.launch(correct, dim=n, device=solver.device,  # in place: the out arrays are the state itself
                  inputs=[*s.arrays(), solver.acc, solver.drho, solver.rho_half, solver.dt, solver.time,
                          m.params, *motion, *s.arrays(), solver.counters])
    fluid = s.code.numpy() == 0
    expect = rho0[fluid].astype(np.float64)
    for _ in range(2000):
        half = expect + 0.5 * dt * drho_rate
        eps = -drho_rate * dt / half
        expect = expect * (2.0 - eps) / (2.0 + eps)
    got = s.rho.numpy()[fluid]
    assert np.all(np.abs((got - rho0[fluid]) - (-0.1)) < 1e-3)  # the change happened at all
    np.testing.assert_allclose(got, expect, rtol=0, atol=1e-6)
