"""A brute-force NumPy implementation of the interaction stage (DESIGN.md §2), for tests.

Written from the formulas, independently of the Warp kernels: O(n^2) pairs, float64."""

import numpy as np

from sphwarp.kernels.smoothing import kernel_dwdr_numpy, kernel_w_numpy


def interactions_reference(x, v, rho, n_fluid, excluded, *, kind, dim, h, mass, rho0, b, gamma, c0, alpha,
                           alpha_bound, eta2, gravity, ddt="none", delta=0.0, g=9.81, tensile=False):
    """`tensile`: Monaghan's (2000) artificial pressure on, with DualSPHysics's constants: R = 0.01 P/rho^2 for
    P > 0, -0.2 P/rho^2 for P < 0, times (W(r)/W(h/1.5))^4."""
    n = len(x)
    x = x.astype(np.float64)
    v = v.astype(np.float64)
    rho = rho.astype(np.float64)
    press = b * ((rho / rho0) ** gamma - 1.0)
    c = c0 * (rho / rho0) ** (0.5 * (gamma - 1.0))
    tens = np.where(press > 0, 0.01, -0.2) * press / rho**2
    w_deltap = kernel_w_numpy(kind, dim, np.array(h / 1.5), h)
    acc = np.zeros((n, dim))
    drho = np.zeros(n)
    visc_max = 0.0
    active = ~excluded
    for a in range(n):
        if not active[a]:
            continue
        fa = a < n_fluid
        for bb in range(n):
            fb = bb < n_fluid
            if bb == a or not active[bb] or not (fa or fb):
                continue
            r = x[a] - x[bb]
            r2 = r @ r
            if r2 >= 4 * h * h:
                continue
            rr = np.sqrt(r2)
            gradw = r / rr * kernel_dwdr_numpy(kind, dim, np.array([rr]), h)[0]
            vab = v[a] - v[bb]
            drho[a] += mass * vab @ gradw
            if fa:
                dvr = vab @ r
                mu = h * dvr / (r2 + eta2)
                visc_max = max(visc_max, abs(mu))
                al = alpha if fb else alpha_bound
                pi = -al * 0.5 * (c[a] + c[bb]) * mu / (0.5 * (rho[a] + rho[bb])) if dvr < 0 else 0.0
                pterm = press[a] / rho[a] ** 2 + press[bb] / rho[bb] ** 2 + pi
                if tensile:
                    pterm += (tens[a] + tens[bb]) * (kernel_w_numpy(kind, dim, np.array(rr), h) / w_deltap) ** 4
                acc[a] -= mass * pterm * gradw
                if ddt != "none" and fb:
                    diff = rho[bb] - rho[a]
                    if ddt == "fourtakas2019":
                        diff += rho0 * ((1.0 + rho0 * g * (x[bb, -1] - x[a, -1]) / b) ** (1.0 / gamma) - 1.0)
                    drho[a] += delta * h * c0 * 2.0 * diff * (-(r @ gradw)) / (r2 + eta2) * mass / rho[bb]
        if fa:
            acc[a] += gravity
    acc[~active] = 0.0
    drho[~active] = 0.0
    fluid_active = active[:n_fluid]
    acemax = np.linalg.norm(acc[:n_fluid][fluid_active], axis=1).max()
    return acc, drho, acemax, visc_max, c[active].max()
