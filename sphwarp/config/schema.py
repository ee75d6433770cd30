"""Validated configuration of a sphwarp run.

Every default is declared once, here, with its meaning, unit and range (the ``description`` of each
field). Case files hold only what differs from these defaults; unknown keys are errors. Vectors are
given in the run's dimension: ``[x, z]`` in 2D (the x–z plane), ``[x, y, z]`` in 3D. Derived
quantities (h, c0, B, masses, time-step bounds, particle counts) are computed separately, in
:mod:`sphwarp.core.derived`; the validated config is never mutated.

Numbers must be finite (no ``.inf`` / ``.nan``) and a number is never a switch nor a switch a number
(``tmax: true`` and ``output.vtk: 1`` are refused); checks across keys (gravity, geometry, gauges,
sections the case does not read) live in :mod:`sphwarp.config.checks`.
"""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal, Optional, Union

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from .checks import check_config, check_kind, check_polygon

Vector = list[float]


class _Strict(BaseModel):
    """Base model: unknown keys are rejected, values are validated on assignment too, numbers must be finite,
    and YAML's true / false are accepted for switches only (pydantic would read them as 1 / 0)."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)

    @model_validator(mode="before")
    @classmethod
    def _no_bool_as_number(cls, data):
        if isinstance(data, dict):
            for name, value in data.items():
                if name in cls.model_fields:
                    check_kind(name, value, cls.model_fields[name].annotation)
        return data


# --------------------------------------------------------------------------------------------------
# physics


class Physics(_Strict):
    """Physical and numerical SPH parameters (docs/physics.md, paper §3)."""

    kernel: Literal["cubic", "wendland"] = Field(
        "wendland", description="smoothing kernel: Wendland C2 (Wendland 1995; DualSPHysics's default too) or the "
        "cubic spline (Monaghan & Lattanzio 1985), which pairs for h > 1.5 dp"
    )
    coefh: float = Field(
        1.2, gt=0.0, le=5.0,
        description="smoothing-length coefficient [-]: h = coefh * sqrt(dim) * dp (DualSPHysics convention)",
    )
    coefsound: float = Field(
        20.0, gt=0.0, le=200.0,
        description="speed-of-sound coefficient [-]: c0 = coefsound * sqrt(g * h_swl)",
    )
    h_swl: Optional[float] = Field(
        None, gt=0.0,
        description="still-water depth used for c0 [m]; default: height of the fluid (top minus bottom of the fluid "
                    "blocks)",
    )
    rho0: float = Field(1000.0, gt=0.0, description="reference density [kg/m^3]")
    gamma: float = Field(7.0, gt=1.0, le=15.0, description="polytropic exponent of the Tait equation of state [-]")
    gravity: Vector = Field(
        [0.0, 0.0, -9.81], min_length=3, max_length=3,
        description="gravitational acceleration [m/s^2], always [gx, gy, gz]; gy must be 0 in 2D",
    )
    alpha: float = Field(
        0.01, ge=0.0, le=10.0,
        description="Monaghan (1992) artificial-viscosity coefficient [-]",
    )
    eta2_coef: float = Field(
        0.01, gt=0.0, le=1.0,
        description="regularisation of the viscous term [-]: eta^2 = eta2_coef * h^2 (the paper prints 0.001)",
    )
    visco_bound_factor: float = Field(
        1.0, ge=0.0, le=10.0,
        description="multiplier of alpha for fluid–boundary pairs [-] (DualSPHysics ViscoBoundFactor)",
    )
    tensile_correction: Optional[bool] = Field(
        None,
        description="Monaghan (2000) artificial pressure as DualSPHysics applies it to the cubic spline "
                    "(0.01 P/rho^2 for P > 0, 0.2 |P|/rho^2 for P < 0, times (W(r)/W(h/1.5))^4); default: off in the "
                    "sphwarp formulation (it slows the cubic's pairing in a still tank but damages a progressive wave "
                    "at coefh 1.8, docs/results.md), on with the cubic spline alone in the dualsphysics one",
    )
    formulation: Literal["sphwarp", "dualsphysics"] = Field(
        "sphwarp",
        description="pair terms and step: sphwarp (docs/physics.md: P_a/rho_a^2 + P_b/rho_b^2, local sound speeds, "
                    "Eq. 17 as printed) or dualsphysics (DualSPHysics 5.4's choices, each listed in "
                    "docs/formulations.md)",
    )
    dualsphysics_terms: Optional[list[Literal[
        "continuity_density_ratio", "pressure_product", "viscosity_c0", "timestep", "tensile_cubic", "ddt_dbc",
        "exclusion"]]] = Field(
        None,
        description="apply only these of DualSPHysics's choices (to measure one difference at a time; "
                    "docs/formulations.md); default: none in the sphwarp formulation, all in the dualsphysics one",
    )
    density_diffusion: Literal["none", "molteni2009", "fourtakas2019"] = Field(
        "none", description="density-diffusion term: none, Molteni & Colagrossi 2009, or Fourtakas et al. 2019"
    )
    delta: float = Field(0.1, ge=0.0, le=1.0, description="density-diffusion coefficient delta [-]")
    boundary: Literal["dbc", "mdbc"] = Field(
        "dbc",
        description="boundary model: dbc (dynamic boundary particles, Crespo et al. 2007: density by continuity) or "
                    "mdbc (modified DBC, English et al. 2022, DualSPHysics's Boundary=2: each boundary particle's "
                    "density extrapolated from its ghost node mirrored into the fluid; docs/physics.md)",
    )
    mdbc_det_min: float = Field(
        1.0e-3, gt=0.0, le=1.0,
        description="mdbc: smallest |determinant| of the ghost node's first-order correction matrix [-] (it is "
                    "dimensionless, ~1 inside the fluid, ~0.1 at a wall); below it the ghost density is the Shepard "
                    "sum (DualSPHysics 5.4: 1e-3)",
    )
    shifting: Literal["none", "fluid", "no_fixed", "full"] = Field(
        "none",
        description="particle shifting (Lind et al. 2012, in DualSPHysics's form; docs/physics.md), applied in the "
                    "corrector: none; fluid (DualSPHysics Shifting=1, ignore bound: a fluid particle with a boundary "
                    "neighbour is not shifted); no_fixed (Shifting=2: moving boundary neighbours count, a fixed one "
                    "cancels the shift); full (Shifting=3: every neighbour counts)",
    )
    shifting_coef: float = Field(
        -2.0, ge=-20.0, lt=0.0,
        description="shifting coefficient [-] (DualSPHysics ShiftCoef): delta r_a = shifting_coef h |v_a| dt grad C_a, "
                    "grad C_a = sum_b V_b grad_a W_ab; -2 gives Lind's A = 2",
    )
    shifting_tfs: Optional[float] = Field(
        None, ge=0.0, lt=3.0,
        description="free-surface threshold on div r_a = -sum_b V_b r_ab . grad_a W_ab [-] (DualSPHysics ShiftTFS): "
                    "no shift below it, the shift times (div r - tfs) / (dim - tfs) above; 0: no free-surface "
                    "treatment; default 1.5 in 2D, 2.75 in 3D (must be below dim)",
    )
    cfl: float = Field(0.2, gt=0.0, le=1.0, description="CFL coefficient of the variable time step (Eq. 17) [-]")
    dt_min: float = Field(
        1e-7, gt=0.0,
        description="smallest time step [s]; a smaller computed dt is raised to it and counted (DualSPHysics DtMin)",
    )

    @model_validator(mode="after")
    def _tensile_as_dualsphysics(self):
        terms = self.dualsphysics_terms if self.dualsphysics_terms is not None else (
            ["tensile_cubic"] if self.formulation == "dualsphysics" else [])
        if "tensile_cubic" in terms and self.tensile_correction is not None:
            if self.tensile_correction != (self.kernel == "cubic"):
                raise ValueError(
                    f"physics.tensile_correction = {self.tensile_correction} contradicts DualSPHysics's rule (on with "
                    f"the cubic spline, off with Wendland; kernel here: {self.kernel}); leave tensile_correction out, "
                    "or choose physics.formulation: sphwarp (or drop tensile_cubic from physics.dualsphysics_terms)")
        return self


# --------------------------------------------------------------------------------------------------
# geometry


class _TableLaw(_Strict):
    """A motion law that may come as a table from a file: the file is read into the table when the config is
    loaded, then the law is checked (`motion_table.read_law_file`, `motion_table.check_law`). `table_column` names
    the table's values: `angle` (a rotation) or `displacement` (a translation)."""

    table_column: ClassVar[str]

    @model_validator(mode="before")
    @classmethod
    def _read_file(cls, data):
        from .motion_table import read_law_file

        return read_law_file(cls.table_column, data)

    @model_validator(mode="after")
    def _complete(self):
        from .motion_table import check_law

        check_law(self, self.table_column)
        return self


class Rotation(_TableLaw):
    """Prescribed rigid rotation of a boundary about an axis through `pivot`: x(t) = p + d(t) + R(theta(t)) (x0 - p),
    v = d'(t) + omega k x (x - p - d(t)), d the motion's translation (none with `motion.type: rotation`). `sine`:
    theta(t) = ramp(t) * amplitude * sin(2 pi t / period + phase); `table`: theta given at times, interpolated
    linearly (held after the last time), inline or from a file. Angles follow the right-hand rule about the axis; in
    2D the axis is y, so a positive angle turns +z towards +x (clockwise with x to the right and z up)."""

    table_column: ClassVar[str] = "angle"

    type: Literal["sine", "table"] = Field("sine", description="angle law: sine, or a table of angles")
    pivot: Vector = Field(..., description="point the axis passes through [m], at t = 0 ([x, z] in 2D, [x, y, z] in "
                                           "3D); it moves with the motion's translation")
    axis: Optional[Vector] = Field(None, description="3D only: direction of the axis [x, y, z] (normalised on use); "
                                                     "default [0, 1, 0] (pitch about y); 2D: always the y axis")
    unit: Literal["deg", "rad"] = Field("deg", description="unit of amplitude and angle: degrees or radians")
    amplitude: Optional[float] = Field(None, ge=0.0, description="sine: angle amplitude [unit]")
    period: Optional[float] = Field(None, gt=0.0, description="sine: period [s]")
    phase: float = Field(0.0, description="sine: phase [rad]")
    ramp_time: float = Field(0.0, ge=0.0, description="sine: duration of the half-cosine start-up ramp [s]")
    times: Optional[list[float]] = Field(None, description="table: times [s], increasing, the first 0")
    angle: Optional[list[float]] = Field(None, description="table: angle [unit] at each time, the first 0")
    file: Optional[str] = Field(None, description="table: a text file of rows `t angle` (angle in `unit`), spaces or "
                                                  "commas, # comments; read into times and angle when the config is "
                                                  "loaded (the resolved config holds the table)")



class Motion(_TableLaw):
    """Prescribed rigid motion of a boundary: a translation, `sine`, displacement(t) = ramp(t) * A * sin(2 pi t / T +
    phase) * direction, or `table`, the displacement given at times and interpolated linearly (held at its last value
    after the last time), inline or read from a file when the config is loaded; with `rotation`, the body also turns
    about an axis through a pivot that follows the translation; `type: rotation` turns it without translation."""

    table_column: ClassVar[str] = "displacement"

    type: Literal["sine", "table", "rotation"] = Field(
        "sine", description="motion law: sine, a table of displacements, or rotation (no translation, `rotation` "
                            "only); the wave-flume piston and flap add their own")
    amplitude: Optional[float] = Field(None, ge=0.0, description="sine: displacement amplitude [m]")
    period: Optional[float] = Field(None, gt=0.0, description="sine: period [s]")
    phase: float = Field(0.0, description="sine: phase [rad]")
    direction: Optional[Vector] = Field(None, description="sine: direction of motion (normalised on use)")
    ramp_time: float = Field(0.0, ge=0.0, description="sine: duration of the half-cosine start-up ramp [s]")
    times: Optional[list[float]] = Field(None, description="table: times [s], increasing, the first 0")
    displacement: Optional[list[list[float]]] = Field(
        None, description="table: displacement [m] at each time, [dx, dz] in 2D ([dx, dy, dz] in 3D), the first zero")
    file: Optional[str] = Field(None, description="table: a text file of rows `t dx dz` (2D) or `t dx dy dz` (3D), "
                                                  "spaces or commas, # comments; read into times and displacement "
                                                  "when the config is loaded (the resolved config holds the table)")
    rotation: Optional[Rotation] = Field(None, description="a rotation about a pivot, alone (type: rotation) or "
                                                           "with the translation; none: translation only")



class Box(_Strict):
    """An axis-aligned box filled with particles on the dp lattice (fluid block or solid boundary)."""

    type: Literal["box"] = "box"
    min: Vector = Field(..., description="lower corner [m]")
    max: Vector = Field(..., description="upper corner [m]")
    motion: Optional[Motion] = Field(None, description="prescribed motion (boundaries only)")

    @model_validator(mode="after")
    def _ordered(self):
        if len(self.min) != len(self.max):
            raise ValueError("min and max must have the same number of components: give both as [x, z] in 2D, "
                             "[x, y, z] in 3D")
        for a, b in zip(self.min, self.max):
            if not b > a:
                raise ValueError(f"max must exceed min in every component (min {self.min}, max {self.max}); "
                                 "swap or fix the corners")
        return self


class Tank(_Strict):
    """A rectangular tank: walls (and bottom) of `layers` boundary-particle layers around the inner box [min, max]."""

    type: Literal["tank"] = "tank"
    min: Vector = Field(..., description="inner lower corner [m] (the inside face of the walls)")
    max: Vector = Field(..., description="inner upper corner [m]")
    layers: int = Field(3, ge=1, le=20, description="number of boundary-particle layers of each wall")
    open_top: bool = Field(True, description="no lid")
    motion: Optional[Motion] = Field(None, description="prescribed motion of the whole tank (sloshing)")

    @model_validator(mode="after")
    def _ordered(self):
        return Box._ordered(self)


class Polygon(_Strict):
    """A solid region bounded by a closed polygon in the x–z plane (extruded along y in 3D), e.g. a sloped beach.

    Its edges are lined with `layers` layers of boundary particles spaced dp, inside the polygon."""

    type: Literal["polygon"] = "polygon"
    points: list[list[float]] = Field(..., min_length=3, description="vertices [[x, z], ...] [m]")
    layers: int = Field(3, ge=1, le=20, description="number of boundary-particle layers along each edge")
    motion: Optional[Motion] = Field(None, description="prescribed motion")

    @field_validator("points")
    @classmethod
    def _pairs(cls, v):
        for p in v:
            if len(p) != 2:
                raise ValueError(f"every vertex needs exactly two coordinates [x, z], got {p}")
        check_polygon(v)
        return v


Boundary = Annotated[Union[Tank, Box, Polygon], Field(discriminator="type")]


class Domain(_Strict):
    """The computational domain: particles leaving it are excluded and counted."""

    min: Vector = Field(..., description="lower corner [m]")
    max: Vector = Field(..., description="upper corner [m]")
    periodic_y: bool = Field(False, description="3D only: y periodic with period max_y - min_y (a whole number of dp, "
                                                "at least 3 cells of 2h): what leaves at one y face enters at the "
                                                "other; no tank walls then (boxes and polygons span y; "
                                                "docs/three_d.md)")

    @model_validator(mode="after")
    def _ordered(self):
        if len(self.min) != len(self.max):
            raise ValueError("min and max must have the same number of components: give both as [x, z] in 2D, "
                             "[x, y, z] in 3D")
        for a, b in zip(self.min, self.max):
            if not b > a:
                raise ValueError(f"the domain is empty: max must exceed min in every component (min {self.min}, "
                                 f"max {self.max}); fix domain.min / domain.max")
        return self



# --------------------------------------------------------------------------------------------------
# wave flume


class Wave(_Strict):
    """The wave generated by the piston and compared with theory (paper §2): a regular Stokes wave, a solitary wave
    (Goring 1978), an irregular JONSWAP / Pierson-Moskowitz sea or a focused (NewWave) group of its spectrum
    (docs/physics.md, "Solitary and irregular waves")."""

    H: float = Field(..., gt=0.0, description="wave height, crest to trough [m]; theory irregular: the significant "
                                              "wave height Hm0 = 4 sqrt(m0); solitary: the crest height above still "
                                              "water; focused: the linear crest amplitude A at the focus")
    T: Optional[float] = Field(None, gt=0.0, description="wave period [s] (give T or L); theory irregular, focused: "
                                                        "the peak period Tp; solitary: none")
    L: Optional[float] = Field(None, gt=0.0, description="wavelength [m] from linear dispersion (give T or L); theory "
                                                        "irregular, focused: the peak wavelength; solitary: none")
    theory: Literal["stokes2", "stokes3", "solitary", "irregular", "focused"] = Field(
        "stokes2",
        description="the wave and the theory the gauges are compared with: Stokes 2nd order (Eq. 1) or 3rd order "
                    "(Fenton 1985); solitary: a solitary wave H sech^2(k (x - c t)) made by Goring's (1978) piston; "
                    "irregular: a JONSWAP sea (Hasselmann et al. 1973) of N linear components (first- or "
                    "second-order piston: generation); focused: the components of that spectrum with amplitudes "
                    "A S(f_i) / sum S and the phases that bring their crests together at focus_x, focus_t (NewWave, "
                    "Tromans et al. 1991; sphwarp.waves.focused)",
    )
    generation: Literal["linear", "madsen2", "goring"] = Field(
        "madsen2", description="piston law: first order (Biesel) or second order after Madsen (1971) for Stokes "
        "waves; theory irregular / focused: linear (its default: Biesel per component) or madsen2 (second order: "
        "Madsen's depth-integrated paddle condition for every pair of components, sum and difference frequencies, "
        "sphwarp.waves.irregular_second_order; the target then holds the bound second-order waves; O(N^2) set-up, "
        "components <= 2048); solitary: goring only, its default"
    )
    ramp_periods: float = Field(2.0, ge=0.0, le=50.0,
                                description="half-cosine start-up ramp of the piston [wave periods; irregular, "
                                            "focused: peak periods Tp]; not read by theory solitary")
    phase: float = Field(0.0, description="piston phase delta in X = S/2 sin(omega t + delta) [rad]; Stokes waves "
                                          "only")
    spectrum: Literal["jonswap", "pierson_moskowitz"] = Field(
        "jonswap", description="theory irregular / focused: the spectrum; pierson_moskowitz is JONSWAP with "
        "gamma = 1")
    gamma: Optional[float] = Field(
        None, ge=1.0, le=20.0, description="theory irregular / focused: JONSWAP peak-enhancement factor [-]; default "
        "3.3 (Hasselmann et al. 1973), 1 for pierson_moskowitz")
    components: int = Field(64, ge=4, le=4096, description="theory irregular / focused: number N of linear "
                                                          "components, the midpoints of N equal frequency bands of "
                                                          "f_range")
    f_range: list[float] = Field(
        [0.5, 2.5], min_length=2, max_length=2, description="theory irregular / focused: [f_min, f_max] of the "
        "components as multiples of the peak frequency 1/Tp [-]; an irregular sea's spectrum is scaled so that the "
        "components carry Hm0, a focused group's so that they add up to A")
    seed: int = Field(0, ge=0, description="theory irregular: seed of the components' random phases (the same seed "
                                           "gives the same sea)")
    focus_x: Optional[float] = Field(None, description="theory focused (required): where the crests meet [m] (in the "
                                                       "water, 0 < x < the shore line)")
    focus_t: Optional[float] = Field(None, gt=0.0, description="theory focused (required): when they meet [s]; "
                                                               "after the ramp and the slowest component's travel "
                                                               "(validate warns)")
    group_periods: Optional[float] = Field(
        None, gt=0.0, description="Stokes waves, piston or flap: a wave group of this many periods, then the paddle "
        "rests (its half-cosine ramp-down of ramp_periods ends at group_periods T; at least 2 ramp_periods); none: the "
        "paddle never stops")

    @model_validator(mode="before")
    @classmethod
    def _generation_default(cls, data):
        if isinstance(data, dict) and "generation" not in data:
            default = {"solitary": "goring", "irregular": "linear", "focused": "linear"}.get(data.get("theory"))
            if default is not None:
                data = {**data, "generation": default}
        return data

    @model_validator(mode="after")
    def _t_or_l(self):
        if self.theory == "solitary":
            return self._solitary_keys()
        if (self.T is None) == (self.L is None):
            raise ValueError("give exactly one of T (period) and L (wavelength), not both; remove one of them"
                             if self.T is not None else
                             "give one of T (period) and L (wavelength), e.g. wave.T: 1.2")
        if self.theory in ("irregular", "focused"):
            return self._irregular_keys()
        if self.generation == "goring":
            raise ValueError("wave.generation: goring makes a solitary wave; set wave.theory: solitary, or "
                             "generation: madsen2 / linear for a Stokes wave")
        self._unread(("spectrum", "gamma", "components", "f_range", "seed"), "irregular")
        self._unread(("focus_x", "focus_t"), "focused")
        if self.group_periods is not None and self.group_periods < 2.0 * self.ramp_periods:
            raise ValueError(f"wave.group_periods: {self.group_periods:g} periods do not hold the ramp up and down "
                             f"({self.ramp_periods:g} periods each); give at least {2.0 * self.ramp_periods:g}")
        return self

    def _unread(self, keys, theory) -> None:
        for key in keys:
            if getattr(self, key) != type(self).model_fields[key].default:
                raise ValueError(f"wave.{key}: read by wave.theory {theory} only (theory here: {self.theory}); "
                                 "remove it")

    def _solitary_keys(self):
        if self.T is not None or self.L is not None:
            raise ValueError("wave.T / wave.L: a solitary wave has no period or wavelength (its length follows from "
                             "H and the depth); remove them")
        if self.generation != "goring":
            raise ValueError(f"wave.generation: {self.generation} is a law for periodic waves; a solitary wave "
                             "is made by goring (Goring 1978), the default: remove the key")
        self._unread(("ramp_periods", "phase"), "stokes2 / stokes3 / irregular / focused")
        self._unread(("group_periods",), "stokes2 / stokes3")
        self._unread(("spectrum", "gamma", "components", "f_range", "seed"), "irregular")
        self._unread(("focus_x", "focus_t"), "focused")
        return self

    def _irregular_keys(self):
        """theory irregular or focused (the same components, other amplitudes and phases)."""
        sea = "an irregular sea" if self.theory == "irregular" else "a focused group"
        if self.generation == "goring":
            raise ValueError(f"wave.generation: goring makes a solitary wave; {sea} takes linear (first order, the "
                             "default) or madsen2 (second order)")
        if self.theory == "focused":
            self._unread(("seed",), "irregular")
            missing = [k for k in ("focus_x", "focus_t") if getattr(self, k) is None]
            if missing:
                raise ValueError(f"wave.{missing[0]}: a focused group needs where and when its crests meet; add "
                                 "wave.focus_x [m] and wave.focus_t [s], e.g. focus_x: 2.0, focus_t: 8.0")
        else:
            self._unread(("focus_x", "focus_t"), "focused")
        if self.generation == "madsen2":
            from ..waves.irregular_second_order import MAX_COMPONENTS

            if self.components > MAX_COMPONENTS:
                raise ValueError(f"wave.components: {self.components} are too many for generation madsen2 (its pair "
                                 f"matrices grow as N^2); give at most {MAX_COMPONENTS} or generation: linear")
        self._unread(("phase", "group_periods"), "stokes2 / stokes3")
        if self.spectrum == "pierson_moskowitz" and self.gamma not in (None, 1.0):
            raise ValueError(f"wave.gamma: {self.gamma:g} contradicts spectrum pierson_moskowitz (gamma = 1); "
                             "remove gamma or set spectrum: jonswap")
        lo, hi = self.f_range
        if not 0.0 < lo < 1.0 < hi:
            raise ValueError(f"wave.f_range: [{lo:g}, {hi:g}] must hold the spectral peak: 0 < f_min < 1 < f_max "
                             "(multiples of 1/Tp), e.g. [0.5, 2.5]")
        return self


class Damping(_Strict):
    """A velocity-damping zone: v <- v exp(-beta(x) dt), beta = beta_max ((x - x_start)/(x_end - x_start))^2."""

    x_start: float = Field(..., description="start of the zone [m]")
    x_end: float = Field(..., description="end of the zone (full damping) [m]")
    beta_max: float = Field(10.0, gt=0.0, description="damping rate at x_end [1/s]")

    @model_validator(mode="after")
    def _ordered(self):
        if not self.x_end > self.x_start:
            raise ValueError(f"x_end ({self.x_end}) must exceed x_start ({self.x_start}); swap or fix them")
        return self


class Absorption(_Strict):
    """Active wave absorption at the wavemaker (sphwarp.cases.flume.absorption): the paddle's velocity at the
    still-water level is corrected from the elevation measured just in front of it, U = U_target - G (eta_measured -
    eta_target); a piston moves by U, a flap hinged l below still water turns by the angular velocity U / l. G from
    linear shallow water (Schaffer & Klopman 2000; DualSPHysics's AWAS, Altomare et al. 2017): sqrt(g/d) for a piston,
    2 sqrt(g d) / l for a flap; or from the paddle's Biesel transfer function at the wave period, omega / (H/S)."""

    gauge_offset: Optional[float] = Field(
        None, gt=0.0, description="distance of the absorption gauge in front of the moving paddle face (a flap's at "
        "the still-water level) [m]; default the kernel support 2h (the gauge's kernel does not reach behind the face)")
    interval: Optional[float] = Field(
        None, gt=0.0, description="update interval of the correction velocity [s] (sample and hold); default T/40")
    drift_periods: float = Field(
        5.0, ge=0.0, description="time constant of the relaxation of the correction displacement towards 0 [wave "
        "periods]; 0: no relaxation")
    max_displacement: Optional[float] = Field(
        None, gt=0.0, description="largest |correction displacement| of the paddle [m] (clamped there; a flap's at "
        "the still-water level, its angle correction limited to max_displacement / l); default one stroke S (the "
        "domain and bottom reach behind the paddle by S/2 + this, a flap's scaled to its top)")
    transfer: Literal["shallow_water", "biesel"] = Field(
        "shallow_water", description="gain G of the correction: shallow_water (linear long waves: sqrt(g/d) piston, "
        "2 sqrt(g d) / l flap; any wave) or biesel (omega / (H/S) of the paddle's Biesel transfer function at the "
        "wave period, Tp of an irregular sea; not for a solitary wave)")

class Flume(_Strict):
    """A numerical wave flume: piston (or flap) at x = 0, flat bottom at z = 0, sloped beach, right wall; in 3D a
    channel of `width` between two side walls (y from 0 to width), the piston (or flap) and the beach across it, or with
    `side_boundaries: periodic` a channel without side walls, periodic in y with period `width` (docs/three_d.md).

    The fluid, boundaries and domain are built from these values (leave `fluid`, `boundaries` and
    `domain` out of the config)."""

    length: float = Field(15.0, gt=0.0, description="flat bottom from the piston at rest to the beach toe [m]")
    depth: float = Field(1.2, gt=0.0, description="still-water depth d [m]")
    beach_slope: float = Field(1.0 / 3.0, gt=0.0, le=10.0, description="beach slope, rise over run [-]")
    freeboard: float = Field(0.5, gt=0.0, description="height of the walls, beach and piston above still water [m]")
    layers: int = Field(3, ge=1, le=20, description="boundary-particle layers of bottom, beach, wall and piston "
                                                    "(3D: and of the side walls)")
    width: Optional[float] = Field(None, gt=0.0, description="3D only (required there): width of the channel between "
                                                             "the side walls' inner faces, y from 0 to width [m] "
                                                             "(periodic: the period)")
    side_boundaries: Literal["walls", "periodic"] = Field(
        "walls", description="3D only: walls (two side walls of `layers` layers outside 0 <= y <= width) or periodic "
        "(no side walls, y periodic with period width, which must then be a whole number of dp and at least 3 cells "
        "of 2h wide; DualSPHysics's PeriodicY; docs/three_d.md)")
    damping: Optional[Damping] = Field(None, description="optional velocity-damping zone before the beach")
    wavemaker: Literal["piston", "flap"] = Field(
        "piston", description="piston (translates along x; wave.generation linear or madsen2) or flap (turns about a "
        "hinge on its face x = 0; in 3D about the hinge line across the channel; first order: Biesel's flap transfer "
        "function, Dean & Dalrymple 1991; docs/physics.md); a flap makes regular waves only (wave.theory stokes2 / "
        "stokes3, generation linear)")
    hinge_height: float = Field(
        0.0, ge=0.0, description="flap: height of its hinge above the bed [m], below depth (0: hinged at the bed; "
        "above it a fixed wall fills the face below the hinge); the hinge lies l = depth - hinge_height below still "
        "water")
    absorption: Optional[Absorption] = Field(
        None, description="active wave absorption at the piston or flap (`absorption: {}` switches it on with the "
        "defaults; docs/physics.md); none: the paddle follows its target motion only")

    @model_validator(mode="after")
    def _hinge(self):
        if self.wavemaker == "piston" and self.hinge_height != 0.0:
            raise ValueError("flume.hinge_height: read by flume.wavemaker: flap only; remove it or set wavemaker: flap")
        if not self.hinge_height < self.depth:
            raise ValueError(f"flume.hinge_height: {self.hinge_height:g} m must lie below the still-water level "
                             f"(depth {self.depth:g} m); give a hinge height in [0, depth), e.g. 0 (bottom-hinged)")
        return self


class PointGauge(_Strict):
    """A free-surface gauge: the elevation of the surface on a vertical line at x (DualSPHysics GaugeSwl), sampled
    every `gauges.interval`; any case."""

    name: str = Field(..., min_length=1, pattern=r"^[A-Za-z0-9_.-]+$", description="gauge name (HDF5 group)")
    x: float = Field(..., description="x of the vertical line [m] (in a flume: along it from the piston at rest)")
    y: Optional[float] = Field(None, description="3D only: y of the line [m]; default: the middle of the "
                                                  "domain (a flume: its centre line, width / 2)")


class Probe(_Strict):
    """A velocity and pressure probe (DualSPHysics GaugeVelocity): Shepard-interpolated at a fixed point; any case."""

    name: str = Field(..., min_length=1, pattern=r"^[A-Za-z0-9_.-]+$", description="probe name (HDF5 group)")
    x: float = Field(..., description="x of the point [m] (in a flume: along it from the piston at rest)")
    y: Optional[float] = Field(None, description="3D only: y of the point [m]; default: the middle of the "
                                                  "domain (a flume: its centre line, width / 2)")
    z: float = Field(..., description="height of the point [m] (in a flume: above its bottom, below the troughs "
                                      "for whole series)")


class WallProbe(_Strict):
    """A wall pressure probe: the fluid pressure Shepard-interpolated at a fixed point (fluid particles only,
    `sphwarp.gauges.probe`), sampled every `gauges.interval`; any case. Formulas: docs/gauges.md."""

    name: str = Field(..., min_length=1, pattern=r"^[A-Za-z0-9_.-]+$", description="probe name (HDF5 group)")
    point: Vector = Field(..., description="position [m], e.g. on the wall face (halfway between the last fluid "
                                           "and the first boundary layer: a tank's min/max)")
    min_coverage: float = Field(
        0.02, gt=0.0, lt=1.0, description="kernel coverage S = sum_b V_b W below which the point counts as dry and "
        "reads 0 Pa [-]: a point on a wall face has S ~ 0.5 beside water at rest, ~0.1 under a dam-break surge "
        "(the DBC gap widens to ~1.5 dp; docs/gauges.md)"
    )


class Profile(_Strict):
    """Line gauge: the spatial profile eta(x) at chosen times."""

    times: list[float] = Field(default_factory=list, description="sampling times [s] (a flume adds t_bar of F_S; "
                                                                 "other cases sample a profile only at these)")
    x_min: Optional[float] = Field(None, description="first x [m]; default: one wavelength from the piston (flume), "
                                                     "the domain's lower x (other cases)")
    x_max: Optional[float] = Field(None, description="last x [m]; default: the beach toe (flume), the domain's upper "
                                                     "x (other cases)")
    spacing: Optional[float] = Field(None, gt=0.0, description="x spacing [m]; default 2 dp")
    y: Optional[float] = Field(None, description="3D only: y of the profile [m]; default: the middle of the "
                                                  "domain (a flume: its centre line, width / 2)")


class Gauges(_Strict):
    """Free-surface gauges (DualSPHysics "swl" method: kernel-interpolated mass along vertical lines;
    formulas in `sphwarp.gauges.swl`), velocity probes and wall pressure probes, in every case. A flume's lines
    span its still water +- 2.5 H and measure the elevation from its still-water level; in the other cases they
    run from the domain's bottom to its top and the elevation is the z of the surface (docs/gauges.md)."""

    interval: float = Field(0.02, gt=0.0, description="sampling interval dt_gauge of point gauges, probes and wall "
                                                     "probes [s]")
    points: list[PointGauge] = Field(default_factory=list, description="point gauges, into run.h5 gauges/<name> (a "
                                     "flume adds the F_T gauge x_bar)")
    profile: Profile = Field(default_factory=Profile)
    height_spacing: Optional[float] = Field(
        0.5, gt=0.0, description="spacing of the wave-height gauges along a flume's flat bottom [m]; null: none "
        "(a flume only)"
    )
    method: Literal["sphwarp", "dualsphysics"] = Field(
        "sphwarp", description="swl method: 'sphwarp' = sum_b m_b W with the run's kernel against mass_threshold * "
        "rho0, dz_factor used as given; 'dualsphysics' = DualSPHysics's GaugeSwl: sum_b m_b (m_b / rho_b) W with "
        "the Wendland kernel whatever physics.kernel, against mass_threshold * m_fluid, dz_factor as its pointdp "
        "coefdp (adjusted to whole steps from the line's bottom to its top)"
    )
    mass_threshold: Optional[float] = Field(
        None, gt=0.0, lt=1.0, description="wet/dry threshold of a gauge level [-]: a fraction of rho0 (method "
        "sphwarp) or of the fluid particle mass (method dualsphysics, its masslimit coef); null: the method's "
        "default, 0.5 (sphwarp), 0.4 in 2D and 0.5 in 3D (dualsphysics)"
    )
    probes: list[Probe] = Field(
        default_factory=list, description="velocity and pressure probes, sampled every gauges.interval into run.h5 "
        "probes/<name>; in a flume compared with Stokes 2 orbital velocities in summary.json metrics.probes"
    )
    dz_factor: float = Field(
        0.25, gt=0.0, le=2.0, description="vertical sampling step of a gauge [dp] (method dualsphysics: pointdp / dp)"
    )
    wall_probes: list[WallProbe] = Field(
        default_factory=list, description="wall pressure probes, sampled every gauges.interval; into run.h5 "
        "wall_probes/<name>"
    )


class Objectives(_Strict):
    """The objectives F_S (space) and F_T (time), Eq. 23–24: their windows (defaults from the wave's group velocity),
    normaliser and phase convention (sphwarp/cases/flume/metrics.py, docs/objectives.md)."""

    x_bar: Optional[float] = Field(None, description="gauge position of F_T [m]; default: flume length / 3")
    t_window: Optional[list[float]] = Field(
        None, min_length=2, max_length=2,
        description="[t0, t1] of F_T [s]; default: developed waves at x_bar until reflections or tmax",
    )
    t_bar: Optional[float] = Field(None, gt=0.0,
                                   description="time of the F_S profile [s]; default: the widest clean window")
    x_window: Optional[list[float]] = Field(
        None, min_length=2, max_length=2, description="[x0, x1] of F_S [m]; default: developed, reflection-free range"
    )
    normaliser: Literal["rms", "height", "amplitude"] = Field(
        "rms", description="eta_bar of F = RMS(eta_SPH - eta) / eta_bar: the RMS of the theory over the window "
        "(F = 1 for still water), the wave height H, or the amplitude H/2; `height` with `phase: piston` is the "
        "paper's convention (summary.json metrics.F_S_paper / F_T_paper; docs/objectives.md), rms the default since "
        "the first runs"
    )
    phase: Literal["piston", "fitted"] = Field(
        "piston", description="phase of the theory: in phase with the piston (wave.phase), or shifted by the "
        "least-squares phase that fits the SPH series / profile best (a constant phase lag then does not count)"
    )

# --------------------------------------------------------------------------------------------------
# forces on boundary bodies


class Region(_Strict):
    """An axis-aligned box [min, max] selecting the boundary particles inside it (at their initial positions)."""

    min: Vector = Field(..., description="lower corner [m]")
    max: Vector = Field(..., description="upper corner [m]")

    @model_validator(mode="after")
    def _ordered(self):
        return Box._ordered(self)


class ForceBody(_Strict):
    """A body whose fluid force and moment are recorded: the boundary particles of a named part, of a region, or of
    both (those of the part inside the region)."""

    name: str = Field(..., min_length=1, pattern=r"^[A-Za-z0-9_.-]+$", description="body name (HDF5 group)")
    part: Optional[str] = Field(
        None, description="a boundary part: boundaries[i] (a whole boundary), boundaries[i].left / right / bottom / "
        "top (3D also front / back; the faces of a tank, its corners counted with the bottom and top); in a flume "
        "piston, bottom, beach, end_wall (3D also side_walls)"
    )
    region: Optional[Region] = Field(None, description="box selecting the body's boundary particles [m]")
    moment_about: Optional[Vector] = Field(
        None, description="point the moment is taken about [m]; default: the origin"
    )

    @model_validator(mode="after")
    def _selected(self):
        if self.part is None and self.region is None:
            raise ValueError(f"body {self.name!r}: give a part (e.g. part: boundaries[0].right) or a region "
                             "(region: {min: [...], max: [...]}), or both")
        return self


class Forces(_Strict):
    """Force and moment of the fluid on boundary bodies (DualSPHysics ComputeForces), every `interval` of simulated
    time, into run.h5 forces/<name>; formulas in sphwarp/physics/forces.py and docs/gauges.md."""

    interval: float = Field(0.01, gt=0.0, description="sampling interval [s]")
    bodies: list[ForceBody] = Field(..., min_length=1, description="the bodies (names unique)")


# --------------------------------------------------------------------------------------------------
# run control


class Stability(_Strict):
    """When a particle is excluded, and when the run is declared unstable."""

    rho_min: float = Field(700.0, gt=0.0, description="smallest valid density [kg/m^3]")
    rho_max: float = Field(1300.0, gt=0.0, description="largest valid density [kg/m^3]")
    max_excluded_fraction: float = Field(
        0.01, ge=0.0, le=1.0,
        description="the run stops as unstable once more than this fraction of fluid particles is excluded [-]",
    )
    max_dt_min_steps: int = Field(
        100, ge=0, description="the run stops as unstable once dt had to be raised to physics.dt_min this many times"
    )
    wall_time_limit: Optional[float] = Field(
        None, gt=0.0, description="stop as interrupted after this much wall time [s] (sweeps, calibration)"
    )

    @model_validator(mode="after")
    def _range(self):
        if not self.rho_max > self.rho_min:
            raise ValueError(f"rho_max ({self.rho_max}) must exceed rho_min ({self.rho_min}); fix stability.rho_min / "
                             "stability.rho_max (DualSPHysics: 700 and 1300 kg/m^3)")
        return self


class Output(_Strict):
    """What the run writes, and how often (simulated time)."""

    frame_interval: float = Field(0.1, ge=0.0, description="ParaView frame interval [s]; 0 writes none")
    diagnostics_interval: float = Field(0.01, gt=0.0, description="interval of the HDF5 diagnostics series [s]")
    vtk: bool = Field(True, description="write the ParaView series particles.pvd + .vtp frames")
    frame_particles: Literal["all", "fluid"] = Field(
        "all", description="the particles of a frame: all (fluid and boundary) or fluid only (smaller files; the "
        "boundary does not move unless a motion moves it); each keeps its scene index in the frame's id array"
    )
    hdf5: bool = Field(True, description="write run.h5")
    plot: bool = Field(True, description="write the case plot (PNG)")
    progress: bool = Field(True, description="a progress bar on a terminal, else a plain line every 30 s of wall time "
                                             "(never when quiet)")
    checkpoint: bool = Field(
        True, description="write the restart checkpoint checkpoint.npz when the run completes or is interrupted "
        "(and every checkpoint_interval): `run --resume` goes on from it, e.g. with a larger tmax"
    )
    checkpoint_interval: Optional[float] = Field(
        None, gt=0.0, description="also write the checkpoint every this much simulated time [s] (long runs: "
        "a kill or a lost machine then costs at most this much); none: only at the end"
    )
    checkpoint_wall_interval: Optional[float] = Field(
        600.0, gt=0.0, description="also write the checkpoint every this much wall time [s], between two chunks of "
        "steps, so that kill -9 or a lost machine costs at most this much computing with the defaults; null: off"
    )


class Neighbors(_Strict):
    """Neighbour search on the device."""

    method: Literal["cell_list"] = Field("cell_list", description="sorted cell list of cell size 2h")


class Config(_Strict):
    """A whole sphwarp run."""

    name: str = Field("run", min_length=1, description="case name (used in file attributes and plots)")
    case: Literal["generic", "hydrostatic", "dambreak", "flume"] = Field(
        "generic", description="case family: decides the metrics in summary.json and the plot"
    )
    dim: Literal[2, 3] = Field(2, description="2 (x–z plane) or 3")
    dp: float = Field(..., gt=0.0, description="initial inter-particle spacing [m]")
    tmax: float = Field(..., gt=0.0, description="simulated time [s]")
    domain: Optional[Domain] = Field(None, description="computational domain (required unless `flume` builds it)")
    fluid: list[Box] = Field(default_factory=list, description="fluid blocks (hydrostatic initial density)")
    boundaries: list[Boundary] = Field(default_factory=list, description="solid boundaries (DBC particles)")
    physics: Physics = Field(default_factory=Physics)
    stability: Stability = Field(default_factory=Stability)
    output: Output = Field(default_factory=Output)
    neighbors: Neighbors = Field(default_factory=Neighbors)
    flume: Optional[Flume] = Field(None, description="wave flume: builds fluid, boundaries and domain")
    wave: Optional[Wave] = Field(None, description="the generated wave (flume runs)")
    gauges: Gauges = Field(default_factory=Gauges)
    objectives: Objectives = Field(default_factory=Objectives)
    forces: Optional[Forces] = Field(None, description="forces and moments on boundary bodies; none: not computed")

    @model_validator(mode="before")
    @classmethod
    def _flap_generation(cls, data):
        """A flap is first order: wave.generation defaults to linear with `flume.wavemaker: flap`."""
        if isinstance(data, dict) and isinstance(data.get("flume"), dict) and isinstance(data.get("wave"), dict):
            wave = data["wave"]
            if (data["flume"].get("wavemaker") == "flap" and "generation" not in wave
                    and wave.get("theory", "stokes2") in ("stokes2", "stokes3")):
                data = {**data, "wave": {**data["wave"], "generation": "linear"}}
        return data

    @model_validator(mode="after")
    def _consistent(self):
        """Vectors in the run's dimension; fluid inside the domain; no motion on fluid blocks."""
        d = self.dim
        if d == 2 and self.physics.gravity[1] != 0.0:
            raise ValueError("physics.gravity: the y component must be 0 in 2D (the x–z plane); "
                             "give [gx, 0, gz], e.g. [0, 0, -9.81]")
        if self.flume is not None and self.case != "flume":
            raise ValueError(f"flume: is read by `case: flume` only (case here: {self.case}), a {self.case} case would "
                             "ignore it; set case: flume, or remove the flume section")
        if self.flume is not None:
            if d == 2 and self.flume.width is not None:
                raise ValueError(f"flume.width: a 2D flume has no width (it lives in the x–z plane; got "
                                 f"{self.flume.width:g} m); remove it, or set dim: 3 for a channel between side walls")
            if d == 3 and self.flume.width is None:
                raise ValueError("flume.width: a 3D flume needs the width of its channel [m] (y from 0 to width, side "
                                 "walls outside); add flume.width, e.g. 6 dp for a narrow channel")
            if self.wave is None:
                raise ValueError("wave: a flume needs a wave; add a wave section with wave.H and wave.T (or wave.L)")
            if self.fluid or self.boundaries or self.domain is not None:
                raise ValueError("flume: builds fluid, boundaries and domain itself; remove those keys from the config")
            _check_flap(self)
            _check_absorption(self)
            check_config(self)
            return self
        if self.case == "flume":
            raise ValueError("flume: `case: flume` needs a `flume` section; add one (see configs/flume/quick.yaml) "
                             "or set another case")
        if self.domain is None:
            raise ValueError("domain: required; add domain.min and domain.max (or a flume section, which builds it)")
        if not self.fluid:
            raise ValueError("fluid: give at least one fluid block, e.g. fluid: [{min: [0, 0], max: [1, 0.5]}] "
                             "(or a flume section)")
        _check_len("domain.min", self.domain.min, d)
        _check_len("domain.max", self.domain.max, d)
        for i, block in enumerate(self.fluid):
            _check_len(f"fluid[{i}].min", block.min, d)
            _check_len(f"fluid[{i}].max", block.max, d)
            if block.motion is not None:
                raise ValueError(f"fluid[{i}].motion: fluid blocks cannot have a prescribed motion; remove it "
                                 "(a moving body is a boundary with a motion)")
            for k in range(d):
                if block.min[k] < self.domain.min[k] or block.max[k] > self.domain.max[k]:
                    raise ValueError(
                        f"fluid[{i}]: the block {block.min}–{block.max} lies (partly) outside the domain "
                        f"{self.domain.min}–{self.domain.max}; enlarge the domain or move the block"
                    )
        for i, b in enumerate(self.boundaries):
            if isinstance(b, (Box, Tank)):
                _check_len(f"boundaries[{i}].min", b.min, d)
                _check_len(f"boundaries[{i}].max", b.max, d)
            motion = getattr(b, "motion", None)
            if motion is not None:
                _check_motion_dims(f"boundaries[{i}].motion", motion, d)
        check_config(self)
        return self


def _check_absorption(cfg) -> None:
    """The Biesel gain of `flume.absorption.transfer` needs a wave period (a regular wave's, an irregular sea's Tp)."""
    a = cfg.flume.absorption
    if a is not None and a.transfer == "biesel" and cfg.wave.theory == "solitary":
        raise ValueError("flume.absorption.transfer: biesel takes its gain at the wave period, and a solitary wave has "
                         "none; set transfer: shallow_water (a solitary wave is long) or remove the key")


def _check_flap(cfg) -> None:
    """A flap makes regular waves to first order: wave.theory stokes2 / stokes3, generation linear."""
    if cfg.flume.wavemaker != "flap":
        return
    w = cfg.wave
    if w.theory not in ("stokes2", "stokes3"):
        article = "an" if w.theory[0] in "aeiou" else "a"
        raise ValueError(f"flume.wavemaker: flap makes regular waves only (wave.theory stokes2 or stokes3, here "
                         f"{w.theory}); set flume.wavemaker: piston for {article} {w.theory} wave")
    if w.generation != "linear":
        raise ValueError(f"wave.generation: {w.generation} is a piston law; a flap is first order only (Biesel's flap "
                         "transfer function): set generation: linear or remove the key")


def _check_motion_dims(path: str, motion: Motion, d: int) -> None:
    """A motion's vectors in the run's dimension: a sine's direction (not zero), a table's rows, a rotation's pivot
    and (3D only) its axis (not zero)."""
    if motion.type == "sine":
        _check_len(f"{path}.direction", motion.direction, d)
        if not any(abs(c) > 0 for c in motion.direction):
            raise ValueError(f"{path}.direction: must not be the zero vector; give the axis of motion, e.g. [1, 0]")
    elif motion.type == "table":
        for k, row in enumerate(motion.displacement):
            _check_len(f"{path}.displacement[{k}]", row, d)
    r = motion.rotation
    if r is None:
        return
    _check_len(f"{path}.rotation.pivot", r.pivot, d)
    if r.axis is not None:
        if d == 2:
            raise ValueError(f"{path}.rotation.axis: a 2D body turns about the y axis (in the x–z plane); remove axis")
        _check_len(f"{path}.rotation.axis", r.axis, 3)
        if not any(abs(c) > 0 for c in r.axis):
            raise ValueError(f"{path}.rotation.axis: must not be the zero vector; give the axis direction, e.g. "
                             "[0, 1, 0]")


def _check_len(path: str, v: list, dim: int) -> None:
    if len(v) != dim:
        axes = "[x, z]" if dim == 2 else "[x, y, z]"
        raise ValueError(f"{path}: needs {dim} components for a {dim}D run, got {len(v)}; give {axes} (or change dim)")
