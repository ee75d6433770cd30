"""Pairwise SPH terms as Warp functions: artificial viscosity and density diffusion.

Sign convention: r_ab = r_a - r_b, v_ab = v_a - v_b, grad_a W_ab = r_ab F(r) with F = (1/r) dW/dr < 0.
"""


import warp as wp


@wp.func
def viscosity_monaghan1992(mu: float, cbar: float, rhobar: float, alpha: float):
    """Monaghan (1992) artificial viscosity Pi_ab [m^5/(kg s^2)] (paper Eq. 8–10).

    Pi_ab = -alpha cbar_ab mu_ab / rhobar_ab for v_ab . r_ab < 0 (approaching), else 0;
    mu_ab = h v_ab . r_ab / (r_ab^2 + eta^2), computed by the caller (the pair loop also needs it
    for the time step). Enters the momentum equation as -sum_b m_b Pi_ab grad_a W_ab."""
    if mu < 0.0:
        return -alpha * cbar * mu / rhobar
    return 0.0


@wp.func
def tensile_coefficient(prs: float):
    """One particle's share R_a of Monaghan's (2000) artificial pressure, with DualSPHysics's constants:
    R_a = 0.01 P_a / rho_a^2 where P_a > 0, -0.2 P_a / rho_a^2 (= 0.2 |P_a| / rho_a^2) where P_a < 0.
    `prs` is P_a / rho_a^2 [m^5/(kg s^2)], as stored by the EOS kernel; R_a has the same unit."""
    if prs > 0.0:
        return 0.01 * prs
    return -0.2 * prs


@wp.func
def tensile_monaghan2000(prs_a: float, prs_b: float, w: float, inv_w_deltap: float):
    """Artificial pressure of Monaghan (2000), "SPH without a tensile instability", J. Comput. Phys. 159,
    290-311, in the form DualSPHysics applies with the cubic spline: the pressure term P_a/rho_a^2 + P_b/rho_b^2
    of the momentum equation gains

        (R_a + R_b) f_ab^4,   f_ab = W(r_ab) / W(Delta p),   Delta p = h / 1.5

    (`tensile_coefficient` gives R; Delta p is Monaghan's recommended spacing for h = 1.5 Delta p, which
    DualSPHysics uses whatever dp is), a short-range repulsion that grows as two particles approach and
    counters the cubic spline's pairing."""
    f = w * inv_w_deltap
    f2 = f * f
    return (tensile_coefficient(prs_a) + tensile_coefficient(prs_b)) * f2 * f2


@wp.func
def ddt_molteni2009(rho_a: float, rho_b: float, dot_r_gradw: float, r2: float, eta2: float, vol_b: float,
                    delta_h_c0: float):
    """Density diffusion of Molteni & Colagrossi (2009) [kg/(m^3 s)]:

    D_a = delta h c0 sum_b 2 (rho_b - rho_a) (r_ba . grad_a W_ab) / (r_ab^2 + eta^2) V_b, with r_ba = -r_ab
    and V_b = m_b / rho_b. A Laplacian of density: it smooths density noise and conserves mass."""
    return delta_h_c0 * 2.0 * (rho_b - rho_a) * (-dot_r_gradw) / (r2 + eta2) * vol_b


@wp.func
def ddt_fourtakas2019(rho_a: float, rho_b: float, z_a: float, z_b: float, dot_r_gradw: float, r2: float,
                      eta2: float, vol_b: float, delta_h_c0: float, rho0: float, rho0_g_over_b: float,
                      inv_gamma: float):
    """Density diffusion of Fourtakas et al. (2019): Molteni's term applied to the dynamic density only.

    (rho_b - rho_a) is replaced by (rho_b - rho_a) + rho^H_ab, with the hydrostatic difference
    rho^H_ab = rho0 ((1 + rho0 g (z_b - z_a) / B)^(1/gamma) - 1) = rho^H_a - rho^H_b,
    so a fluid at hydrostatic rest feels no diffusion. g > 0 is the magnitude of gravity along -z."""
    rho_h = rho0 * (wp.pow(1.0 + rho0_g_over_b * (z_b - z_a), inv_gamma) - 1.0)
    return delta_h_c0 * 2.0 * (rho_b - rho_a + rho_h) * (-dot_r_gradw) / (r2 + eta2) * vol_b


@wp.func
def ddt_fourtakas2019_dsph(rho_a: float, rho_b: float, z_a: float, z_b: float, dot_r_gradw: float, r2: float,
                           eta2: float, vol_b: float, delta_h_c0: float, rho0: float, rho0_g_over_b: float,
                           inv_gamma: float):
    """Fourtakas et al. (2019) density diffusion in DualSPHysics's form (its DDT2): the hydrostatic difference is
    rho0 ((1 + rho0 g (z_a - z_b) / B)^(1/gamma) - 1), subtracted from (rho_b - rho_a); `ddt_fourtakas2019` adds
    rho0 ((1 + rho0 g (z_b - z_a) / B)^(1/gamma) - 1) instead. The two agree to first order in
    rho0 g (z_a - z_b) / B (~1e-3 over a kernel support) and differ in the second."""
    drho_h = rho0 * (wp.pow(1.0 + rho0_g_over_b * (z_a - z_b), inv_gamma) - 1.0)
    return delta_h_c0 * 2.0 * (rho_b - rho_a - drho_h) * (-dot_r_gradw) / (r2 + eta2) * vol_b
