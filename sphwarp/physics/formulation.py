"""The two formulations of the pair terms and the step: sphwarp's and DualSPHysics 5.4's.

`physics.formulation: sphwarp` is the textbook form of docs/physics.md (paper Eq. 7-17); `dualsphysics` takes
every choice below the way DualSPHysics 5.4 makes it (read from its public source: JSphGpu_ker.cu
KerInteractionForcesFluid/Bound, JSphGpuSimple_ker.cu KerComputeStepSymplecticPre/Cor, JSphGpu.cpp DtVariable,
JSphGpuSingle.cpp ComputeStep_Sym, FunSphKernel.h GetKernelCubic_Tensil, JSph.cpp constants).
`physics.dualsphysics_terms` applies a subset of them to the sphwarp formulation, to measure one difference at
a time (docs/formulations.md). Each term is a compile-time switch: a term not used is not generated.

Notation: r_ab = r_a - r_b, v_ab = v_a - v_b, grad_a W_ab = r_ab F(r), eta^2 = 0.01 h^2 in both.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

#: DualSPHysics's choices, each with what it changes (sphwarp's choice -> DualSPHysics's).
DUALSPHYSICS_TERMS = {
    "continuity_density_ratio": "continuity drho_a/dt = sum_b m_b v_ab . grad_a W_ab  ->  "
                                "sum_b m_b v_ab . grad_a W_ab rho_a / rho_b",
    "pressure_product": "momentum P_a/rho_a^2 + P_b/rho_b^2  ->  (P_a + P_b) / (rho_a rho_b)",
    "viscosity_c0": "sound speed in Pi_ab: cbar_ab = (c_a + c_b) / 2  ->  c0",
    "timestep": "dt_cv = h / (max_a c_a + max_ab |h v_ab.r_ab/(r^2+eta^2)|) over fluid pairs, both stages' maxima "
                "together  ->  h / (max(c0, 10 max_a |v_a|) + h max_ab(v_ab.r_ab/(r^2+eta^2), 0)) over all pairs, "
                "dt_f from |dv/dt - g|, each stage its own dt and the step the smaller; first dt h/c0 (not CFL h/c0)",
    "tensile_cubic": "tensile correction (Monaghan 2000) as configured  ->  always with the cubic spline, never "
                     "with Wendland",
    "ddt_dbc": "density diffusion at walls: applied to every fluid particle  ->  not applied to a fluid particle "
               "with a (DBC) boundary neighbour; Fourtakas's hydrostatic term as rho0 ((1 + rho0 g (z_a - z_b)/B)^(1/"
               "gamma) - 1) subtracted (sphwarp: rho0 ((1 + rho0 g (z_b - z_a)/B)^(1/gamma) - 1) added)",
    "exclusion": "excluded particles: density, domain and finiteness checked in the corrector  ->  also in the "
                 "predictor, and a particle displaced by more than 0.9 of a cell (2h) in one stage is excluded too",
}


@dataclass(frozen=True)
class Formulation:
    """Which of DualSPHysics's choices a run makes (all False: sphwarp's formulation)."""

    continuity_density_ratio: bool = False
    pressure_product: bool = False
    viscosity_c0: bool = False
    timestep: bool = False
    tensile_cubic: bool = False
    ddt_dbc: bool = False
    exclusion: bool = False

    @classmethod
    def of(cls, physics) -> "Formulation":
        """The formulation of a validated `physics` config section."""
        if physics.dualsphysics_terms is not None:
            terms = set(physics.dualsphysics_terms)
        else:
            terms = set(DUALSPHYSICS_TERMS) if physics.formulation == "dualsphysics" else set()
        return cls(**{f.name: f.name in terms for f in fields(cls)})

    def tensile(self, kernel: str, configured) -> bool:
        """Whether Monaghan's (2000) tensile correction is on: DualSPHysics applies it to the cubic spline alone;
        otherwise `physics.tensile_correction` (default off)."""
        if self.tensile_cubic:
            return kernel == "cubic"
        return bool(configured)

    def names(self) -> list[str]:
        return [f.name for f in fields(self) if getattr(self, f.name)]
