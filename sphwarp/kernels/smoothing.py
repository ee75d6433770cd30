"""Smoothing kernels W(r, h) and their gradients, as Warp functions and NumPy references.

Support radius 2h for both kernels (q = r / h in [0, 2)).

* Cubic spline, Monaghan & Lattanzio (1985):
  W = sigma * (1 - 3/2 q^2 + 3/4 q^3) for 0 <= q < 1, sigma * (2 - q)^3 / 4 for 1 <= q < 2,
  sigma = 10 / (7 pi h^2) in 2D, 1 / (pi h^3) in 3D.
* Wendland C2 (Wendland 1995), as in DualSPHysics:
  W = sigma * (1 - q/2)^4 (2 q + 1) for 0 <= q < 2,
  sigma = 7 / (4 pi h^2) in 2D, 21 / (16 pi h^3) in 3D.

The gradient is returned through the factor F(r) = (1/r) dW/dr, so that
grad_a W_ab = r_ab * F(|r_ab|) with r_ab = r_a - r_b; F is finite at r = 0 and negative inside the support.
"""


import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
import warp as wp


@wp.func
def cubic_w(q: float, sigma: float):
    """Cubic spline W / sigma as a function of q = r/h (Monaghan & Lattanzio 1985)."""
    if q < 1.0:
        return sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    if q < 2.0:
        t = 2.0 - q
        return sigma * 0.25 * t * t * t
    return 0.0


@wp.func
def cubic_grad_factor(r: float, inv_r: float, inv_h: float, sigma: float):
    """Cubic spline (1/r) dW/dr [1/m^(dim+2)]: sigma/h^2 (-3 + 9/4 q) for q < 1, -3/4 sigma (2-q)^2/(h r) for q < 2.

    Takes 1/r and 1/h so that the pair loop spends no division here."""
    q = r * inv_h
    if q < 1.0:
        return sigma * inv_h * inv_h * (-3.0 + 2.25 * q)
    if q < 2.0:
        t = 2.0 - q
        return -0.75 * sigma * t * t * inv_h * inv_r
    return 0.0


@wp.func
def wendland_w(q: float, sigma: float):
    """Wendland C2 W: sigma (1 - q/2)^4 (2q + 1) for q < 2."""
    if q < 2.0:
        t = 1.0 - 0.5 * q
        return sigma * t * t * t * t * (2.0 * q + 1.0)
    return 0.0


@wp.func
def wendland_grad_factor(r: float, inv_r: float, inv_h: float, sigma: float):
    """Wendland C2 (1/r) dW/dr = -5 sigma (1 - q/2)^3 / h^2 for q < 2 (`inv_r` unused: same signature as the cubic)."""
    q = r * inv_h
    if q < 2.0:
        t = 1.0 - 0.5 * q
        return -5.0 * sigma * t * t * t * inv_h * inv_h
    return 0.0


def cubic_sigma(dim: int, h: float) -> float:
    """Cubic spline normalisation [1/m^dim]: 10 / (7 pi h^2) in 2D, 1 / (pi h^3) in 3D."""
    return 10.0 / (7.0 * math.pi * h**2) if dim == 2 else 1.0 / (math.pi * h**3)


def wendland_sigma(dim: int, h: float) -> float:
    """Wendland C2 normalisation [1/m^dim]: 7 / (4 pi h^2) in 2D, 21 / (16 pi h^3) in 3D."""
    return 7.0 / (4.0 * math.pi * h**2) if dim == 2 else 21.0 / (16.0 * math.pi * h**3)


# ---------------------------------------------------------------------------------------------
# NumPy references (tests, gauges on the host, diagnostics): W / sigma and h dW/dr / sigma of q = r / h


def cubic_w_numpy(q: np.ndarray) -> np.ndarray:
    return np.where(q < 1.0, 1.0 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2.0, 0.25 * (2.0 - q) ** 3, 0.0))


def cubic_dwdq_numpy(q: np.ndarray) -> np.ndarray:
    return np.where(q < 1.0, -3.0 * q + 2.25 * q**2, np.where(q < 2.0, -0.75 * (2.0 - q) ** 2, 0.0))


def wendland_w_numpy(q: np.ndarray) -> np.ndarray:
    return np.where(q < 2.0, (1.0 - 0.5 * q) ** 4 * (2.0 * q + 1.0), 0.0)


def wendland_dwdq_numpy(q: np.ndarray) -> np.ndarray:
    return np.where(q < 2.0, -5.0 * q * (1.0 - 0.5 * q) ** 3, 0.0)


@dataclass(frozen=True)
class SmoothingKernel:
    """One kernel: Warp functions w(q, sigma) and grad_factor(r, 1/r, 1/h, sigma), sigma(dim, h) and the NumPy
    references w_numpy(q), dwdq_numpy(q) (W and h dW/dr over sigma)."""

    w: Any
    grad_factor: Any
    sigma: Callable[[int, float], float]
    w_numpy: Callable[[np.ndarray], np.ndarray]
    dwdq_numpy: Callable[[np.ndarray], np.ndarray]


SMOOTHING_KERNELS = {
    "cubic": SmoothingKernel(cubic_w, cubic_grad_factor, cubic_sigma, cubic_w_numpy, cubic_dwdq_numpy),
    "wendland": SmoothingKernel(wendland_w, wendland_grad_factor, wendland_sigma, wendland_w_numpy,
                                wendland_dwdq_numpy),
}
KERNELS = tuple(SMOOTHING_KERNELS)


def smoothing_kernel(kind: str) -> SmoothingKernel:
    """The registered kernel of that name; ValueError naming the choices otherwise."""
    try:
        return SMOOTHING_KERNELS[kind]
    except KeyError:
        raise ValueError(f"unknown kernel '{kind}' (choose one of {KERNELS})") from None


def kernel_sigma(kind: str, dim: int, h: float) -> float:
    """Normalisation constant sigma of a kernel [1/m^dim]."""
    return smoothing_kernel(kind).sigma(dim, h)


def kernel_funcs(kind: str):
    """(w(q, sigma), grad_factor(r, 1/r, 1/h, sigma)) Warp functions of a kernel."""
    k = smoothing_kernel(kind)
    return k.w, k.grad_factor


def kernel_w_numpy(kind: str, dim: int, r: np.ndarray, h: float) -> np.ndarray:
    """W(r, h) evaluated with NumPy."""
    q = np.asarray(r, dtype=np.float64) / h
    k = smoothing_kernel(kind)
    return k.sigma(dim, h) * k.w_numpy(q)


def kernel_dwdr_numpy(kind: str, dim: int, r: np.ndarray, h: float) -> np.ndarray:
    """dW/dr evaluated with NumPy."""
    q = np.asarray(r, dtype=np.float64) / h
    k = smoothing_kernel(kind)
    return k.sigma(dim, h) / h * k.dwdq_numpy(q)
