"""A brute-force NumPy implementation of the interaction stage (docs/physics.md), for tests.

Written from the formulas, independently of sphwarp (nothing of it is imported, the smoothing kernels
included): O(n^2) pairs, float64."""

import math

import numpy as np


def _sigma(kind, dim, h):
    """Kernel normalisation: cubic spline 10/(7 pi h^2) in 2D, 1/(pi h^3) in 3D (Monaghan & Lattanzio 1985);
    Wendland C2 7/(4 pi h^2) in 2D, 21/(16 pi h^3) in 3D (docs/physics.md)."""
    if kind == "cubic":
        return 10.0 / (7.0 * math.pi * h * h) if dim == 2 else 1.0 / (math.pi * h**3)
    if kind == "wendland":
        return 7.0 / (4.0 * math.pi * h * h) if dim == 2 else 21.0 / (16.0 * math.pi * h**3)
    raise ValueError(kind)


def kernel_w(kind, dim, r, h):
    """W(r, h) of one pair distance r >= 0; support 2h."""
    q = r / h
    if q >= 2.0:
        return 0.0
    if kind == "cubic":
        shape = 1.0 - 1.5 * q**2 + 0.75 * q**3 if q < 1.0 else 0.25 * (2.0 - q) ** 3
    else:
        shape = (1.0 - 0.5 * q) ** 4 * (2.0 * q + 1.0)
    return _sigma(kind, dim, h) * shape


def kernel_dwdr(kind, dim, r, h):
    """dW/dr of one pair distance r >= 0, differentiated by hand: cubic sigma/h (-3 q + 9/4 q^2) for q < 1,
    -3/4 sigma/h (2 - q)^2 for 1 <= q < 2; Wendland C2 -5 q sigma/h (1 - q/2)^3 for q < 2."""
    q = r / h
    if q >= 2.0:
        return 0.0
    if kind == "cubic":
        shape = -3.0 * q + 2.25 * q**2 if q < 1.0 else -0.75 * (2.0 - q) ** 2
    else:
        shape = -5.0 * q * (1.0 - 0.5 * q) ** 3
    return _sigma(kind, dim, h) / h * shape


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
    w_deltap = kernel_w(kind, dim, h / 1.5, h)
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
            gradw = r / rr * kernel_dwdr(kind, dim, rr, h)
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
                    pterm += (tens[a] + tens[bb]) * (kernel_w(kind, dim, rr, h) / w_deltap) ** 4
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
