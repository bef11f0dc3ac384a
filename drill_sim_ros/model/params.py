"""The single source of truth for every model parameter.

`SimParams` holds the paper's Tables 1-3, the Eq. 19 friction constants, the model switches that
select the reduced cases I-IV, the inputs and the numerics. Every field carries its unit, a
description and its valid range in `dataclasses.field(metadata=...)`; ROS parameters, YAML presets
and CLI `--set` options are all derived from these fields (see `field_specs`).

Symbols follow the paper (equation numbers in the docs); SI units throughout.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from .fields import (FieldSpec, coerce_value, field_errors, field_specs, param_field,
                     parse_assignment_for, parse_number)

_p = param_field


@dataclass(frozen=True)
class SimParams:
    """All parameters of the 6-DOF horizontal drill-string model (SI units)."""

    # --- Table 1: geometry and material -------------------------------------------------------
    L_p: float = _p(1000.0, "m", "drill-pipe length L_p (Table 1)", 0.0, 2e4, open_lo=True)
    D_p1: float = _p(0.127, "m", "drill-pipe outer diameter D_p1 (Table 1)", 0.0, 1.0,
                     open_lo=True)
    D_p2: float = _p(0.108, "m", "drill-pipe inner diameter D_p2 (Table 1)", 0.0, 1.0)
    D_b: float = _p(0.216, "m", "bit (and borehole) diameter D_b; bit radius a = D_b/2 (Table 1)",
                    0.0, 2.0, open_lo=True)
    L_c: float = _p(200.0, "m", "drill-collar length L_c (Table 1)", 0.0, 5e3, open_lo=True)
    D_c1: float = _p(0.152, "m", "drill-collar outer diameter D_c1 (Table 1)", 0.0, 1.0,
                     open_lo=True)
    D_c2: float = _p(0.057, "m", "drill-collar inner diameter D_c2 (Table 1)", 0.0, 1.0)
    E: float = _p(200e9, "Pa", "Young's modulus E (Table 1)", 0.0, 1e13, open_lo=True)
    G: float = _p(77e9, "Pa", "shear modulus G (Table 1)", 0.0, 1e13, open_lo=True)
    rho: float = _p(8e3, "kg/m^3", "steel density rho (Table 1)", 0.0, 1e5, open_lo=True)

    # --- Table 2: lumped parameters of Eq. 2 --------------------------------------------------
    m1: float = _p(2.8e4, "kg", "Disk 1 (drill-pipe) mass m1 (Table 2)", 0.0, 1e8, open_lo=True)
    m2: float = _p(2.5e4, "kg", "Disk 2 (BHA) mass m2 (Table 2)", 0.0, 1e8, open_lo=True)
    J1: float = _p(97.5, "kg m^2", "Disk 1 moment of inertia J1 (Table 2)", 0.0, 1e6,
                   open_lo=True)
    J2: float = _p(83.0, "kg m^2", "Disk 2 moment of inertia J2 (Table 2)", 0.0, 1e6,
                   open_lo=True)
    e: float = _p(8e-3, "m", "mass eccentricity e of Disk 1 (Table 2, Eq. 2)", 0.0, 0.5)
    k_a: float = _p(7e5, "N/m", "axial stiffness k_a (Table 2; Eq. 37 gives 2EA/L_p)", 0.0, 1e12,
                    open_lo=True)
    k_b: float = _p(2.6e5, "N/m", "bending stiffness k_b (Table 2, from ref. [8]; Eq. 37 gives "
                    "48EI_x/L_p^3)", 0.0, 1e12, open_lo=True)
    k_t: float = _p(938.0, "N m/rad", "torsional stiffness k_t (Table 2; Eq. 37 gives 2GI_0/L_p)",
                    0.0, 1e12, open_lo=True)
    eta: float = _p(0.02, "1", "axial damping ratio eta = c_a/(2 sqrt(k_a m1)) (Eq. 3, 22)",
                    0.0, 10.0)
    kappa: float = _p(0.02, "1", "lateral damping ratio kappa = c_b/(2 sqrt(k_b m1)) (Eq. 3)",
                      0.0, 10.0)
    xi: float = _p(0.02, "1", "torsional damping ratio xi = c_t/(2 sqrt(k_t J1)) (Eq. 3, 18)",
                   0.0, 10.0)
    F_u: float = _p(1.2e5, "N", "buoyancy force F_u on Disk 1, +y (Table 2)", 0.0, 1e9)
    g: float = _p(9.81, "m/s^2", "gravitational acceleration g, -y (Eq. 2)", 0.0, 100.0)

    # --- Reduced cases I and III: Disk 1 and Disk 2 as one (figure captions 7 and 10) --------
    m_lumped: float = _p(5.3e4, "kg", "total mass m of the lumped string (Fig. 10, Eq. 20)",
                         0.0, 1e8, open_lo=True)
    J_lumped: float = _p(180.5, "kg m^2", "total inertia J of the lumped string (Figs. 7, 10)",
                         0.0, 1e6, open_lo=True)
    kt_lumped: float = _p(469.0, "N m/rad", "torsional stiffness k~_t of the lumped string "
                          "(Figs. 7, 10; Eq. 18 would give GI_0/L_p)", 0.0, 1e12, open_lo=True)
    ka_lumped: float = _p(3.5e5, "N/m", "axial stiffness k~_a of the lumped string (Fig. 10; "
                          "Eq. 21 would give EA/L_p)", 0.0, 1e12, open_lo=True)

    # --- Table 3: pipe-wall contact (Eqs. 4-11) -------------------------------------------------
    k_p: float = _p(1e8, "N/m", "pipe-wall contact stiffness k_p (Eq. 6)", 0.0, 1e13)
    c_p: float = _p(5e3, "N s/m", "pipe-wall contact damping c_p (Eq. 6)", 0.0, 1e10)
    chi: float = _p(0.5, "m/s", "friction steepness chi of Eq. 9 (see friction_steepness)",
                    0.0, 1e3, open_lo=True)
    mu_r: float = _p(0.3, "1", "pipe-wall dynamic friction coefficient mu_r (Eq. 9; paper "
                     "range 0.01-0.6)", 0.0, 2.0, runtime=True)

    # --- Table 3: bit-rock interaction (Eqs. 12-16) ---------------------------------------------
    mu_cd: float = _p(0.6, "1", "bit-rock dynamic friction coefficient mu_cd (Eqs. 16, 19)",
                      0.0, 5.0, runtime=True)
    ell: float = _p(3.8e-3, "m", "total wear-flat length l = N l_N (Eq. 16)", 0.0, 1.0)
    gamma: float = _p(1.0, "1", "bit wear-flat geometry parameter gamma (Eq. 16)", 0.0, 10.0)
    zeta: float = _p(0.6, "1", "cutter-face inclination zeta (Eq. 15)", 0.0, 10.0)
    epsilon: float = _p(60e6, "Pa", "intrinsic specific energy of rock epsilon (Eq. 15)",
                        0.0, 1e11, runtime=True)
    sigma: float = _p(60e6, "Pa", "bit-rock contact strength sigma (Eq. 16)", 0.0, 1e11,
                      runtime=True)
    n_blades: int = _p(4, "1", "number of blades N (not given by the paper; docs/model.md)", 1, 64)

    # --- Eq. 19: switch-model dry friction of Cases I and II ------------------------------------
    mu_sd: float = _p(0.7, "1", "bit static friction coefficient mu_sd (Eq. 19)", 0.0, 5.0,
                      runtime=True)
    D_v: float = _p(1e-6, "rad/s", "bit speed counted as zero (stick band D_v of Eq. 19; also "
                    "the stick tolerance of mode 5)", 0.0, 1.0, runtime=True)
    gamma_b: float = _p(0.9, "s/rad", "decay rate gamma_b of friction with bit speed (Eq. 19)",
                        0.0, 1e3)
    v_f: float = _p(1.0, "1", "unit-keeping constant v_f of Eq. 19", 0.0, 1e3, open_lo=True)
    D_z: float = _p(1e-6, "m/s", "bit axial speed counted as zero (modes 2/3/1 boundary)",
                    0.0, 1.0, runtime=True)

    # --- Model switches: reduced cases I-IV and Section 5 ---------------------------------------
    lumped: bool = _p(False, "", "Disk 1 and Disk 2 as one body (Cases I, III: Eqs. 17, 20)")
    lateral: bool = _p(True, "", "lateral DOFs x1, y1 of Disk 1 and wall contact (Eq. 2)")
    axial: bool = _p(True, "", "axial DOFs z1, z2 (off in Cases I and II)")
    axial_drag: bool = _p(False, "", "elements > 1: wall friction along the pipe as well as "
                          "around it, Coulomb friction against the contact point's whole slip "
                          "(rotation and axial sliding), as soft-string torque and drag has "
                          "it; false: around the pipe only, as Eqs. 8-11 (docs/model.md)")
    gravity: bool = _p(True, "", "gravity m1 g and buoyancy F_u on Disk 1 (off in Sec. 4, "
                       "on in Sec. 5)")
    bit_law: str = _p("cutting", "", "bit-rock law: 'cutting' (Eqs. 12-16, five modes) or "
                      "'switch_friction' (Eq. 19, Cases I-II)",
                      choices=("cutting", "switch_friction"))
    stiffness_source: str = _p("table2", "", "'table2': masses and stiffnesses as printed "
                               "(the figures); 'geometry': from Table 1 by Eqs. 26, 37",
                               choices=("table2", "geometry"))
    friction_steepness: str = _p("divide", "", "Eq. 9 argument: 'divide' v_r/chi as printed, "
                                 "or 'multiply' v_r*chi (the reading the text suggests)",
                                 choices=("divide", "multiply"))
    bounce_keeps_rock_surface: bool = _p(True, "", "True: during bit bounce the rock "
                                         "surface stays where the previous blade cut it (the "
                                         "rock does not refill); False: Eq. 12 literally, the "
                                         "profile is the bit's past z2 (the paper's cases). "
                                         "Off bottom (mode 6) keeps the rock either way")

    # --- Top drive (not in the paper: Eq. 2 drives the string with a speed source) ----------
    top_drive: str = _p("ideal", "", "'ideal': the paper's kinematic speed source, "
                        "phi_t_dot = theta; 'pi': motor and gearbox inertia J_td under a PI "
                        "speed loop with a torque limit, theta its set point (docs/model.md)",
                        choices=("ideal", "pi"))
    J_td: float = _p(2900.0, "kg m^2", "motor + gearbox inertia referred to the quill "
                     "(NORCE Simulator4nDOF's TopDriveInertia)", 0.0, 1e5, open_lo=True)
    td_kp: float = _p(1.51e4, "N m s/rad", "PI drive proportional gain on the speed error; "
                      "stiff tuning 50 Z, Z = I_0 sqrt(G rho) = 302 N m s/rad for Table 1's pipe "
                      "(Simulator4nDOF's stiff PI)", 0.0, 1e9, runtime=True)
    td_ki: float = _p(1.45e4, "N m/rad", "PI drive integral gain (torque per rad of integrated "
                      "speed error); stiff tuning 5 s^-2 x J_td (Simulator4nDOF)", 0.0, 1e12,
                      runtime=True)
    td_max_torque: float = _p(60e3, "N m", "PI drive torque limit, both directions (motor and "
                              "brake; Simulator4nDOF's MaximumTopDriveTorque)", 0.0, 1e7,
                              open_lo=True, runtime=True)

    # --- Inputs (the node drives theta, v0, w0 at run time) -------------------------------------
    theta: float = _p(5 * math.pi / 3, "rad/s", "top-drive speed (the PI drive's set point), "
                      "mean of the profile theta(t) = theta + theta_amp sin(theta_freq t)",
                      -100.0, 100.0, runtime=True)
    theta_amp: float = _p(0.0, "rad/s", "amplitude A_0 of the sinusoidal theta profile "
                          "(Cases I-II)", 0.0, 100.0, runtime=True)
    theta_freq: float = _p(0.0, "rad/s", "angular frequency w_0 of the theta profile",
                           0.0, 1e3, runtime=True)
    v0: float = _p(6e-3, "m/s", "top-drive (block) velocity V_0, positive into the hole",
                   -1.0, 1.0, runtime=True)
    w0: float = _p(45e3, "N", "effective weight on bit W_0 applied on Disk 2", 0.0, 1e7,
                   runtime=True)

    # --- Numerics ---------------------------------------------------------------------------
    dt: float = _p(1e-5, "s", "integration step (paper: 1e-5 to 1e-4)", 0.0, 1e-2, open_lo=True)
    integrator: str = _p("semi_implicit", "", "'semi_implicit' (symplectic) Euler or 'euler' "
                         "(Euler forward, Appendix B)", choices=("semi_implicit", "euler"))
    initial_state: str = _p("steady", "", "'steady' drilling at the t=0 inputs, or 'rest'",
                            choices=("steady", "rest"))
    elements: int = _p(1, "1", "pipe elements N of the string: 1 is the paper's Disk 1 (Eq. 2, "
                       "Table 2 as printed); N > 1 a chain top drive - element 1 - ... - "
                       "element N - BHA, each L_p/N long with lateral, axial and torsional "
                       "DOFs, everything from Table 1 geometry (docs/model.md, 'String')",
                       1, 5000)
    string_dt: float = _p(0.0, "s", "step of the pipe elements when elements > 1, a whole "
                          "multiple of dt (the BHA and bit step); 0: the largest multiple of dt "
                          "within the string's stable step (docs/model.md, 'String')",
                          0.0, 1e-2)
    profile_nodes: int = _p(4096, "1", "angle-grid nodes per blade sector 2pi/N for the "
                            "bottom-hole profile (delay, Eq. 13)", 16, 1 << 20)
    max_penetration: float = _p(0.25, "m", "health limit: wall penetration beyond which the "
                                "pipe is far outside the hole and stepping stops (Case IV "
                                "reaches 0.1 m transiently with Table 3)", 0.0, 10.0,
                                open_lo=True)
    max_angular_speed: float = _p(2e3, "rad/s", "health limit on any angular speed",
                                  0.0, 1e6, open_lo=True)
    max_linear_speed: float = _p(50.0, "m/s", "health limit on any linear speed",
                                 0.0, 1e4, open_lo=True)
    whirl_speed_min: float = _p(0.1, "rad/s", "|psi_dot| below this is not counted as whirl",
                                0.0, 1e3, runtime=True)

    def __post_init__(self) -> None:
        errors = list(validation_errors(self))
        if errors:
            raise ValueError("invalid drill-string parameters:\n  " + "\n  ".join(errors))

    def replace(self, **changes: Any) -> SimParams:
        """A copy with `changes` applied (validated)."""
        return dataclasses.replace(self, **changes)


FIELD_SPECS: dict[str, FieldSpec] = {s.name: s for s in field_specs(SimParams)}


def validation_errors(p: SimParams) -> Iterator[str]:
    """Every reason why `p` is not a usable parameter set, one message each."""
    bad_fields = list(field_errors(p, FIELD_SPECS))
    yield from bad_fields
    if bad_fields:
        return
    if p.D_p2 >= p.D_p1:
        yield f"pipe inner diameter D_p2 = {p.D_p2} m must be below outer D_p1 = {p.D_p1} m"
    if p.D_c2 >= p.D_c1:
        yield f"collar inner diameter D_c2 = {p.D_c2} m must be below outer D_c1 = {p.D_c1} m"
    if p.D_b <= p.D_p1:
        yield (f"bit diameter D_b = {p.D_b} m must exceed the pipe outer diameter D_p1 = "
               f"{p.D_p1} m (no radial clearance, Eq. 1)")
    if p.bit_law == "switch_friction" and p.axial:
        yield ("bit_law 'switch_friction' (Eq. 19) has no axial bit-rock force: set axial = "
               "false, as in Cases I and II")
    if p.lumped and p.lateral:
        yield "lumped = true (Cases I, III) has no Disk 1, so lateral must be false"
    if p.top_drive == "pi":
        yield from _drive_loop_errors(p)
    if p.elements > 1 and p.lumped:
        yield (f"elements = {p.elements} needs pipe elements, but lumped = true (Cases I, III) "
               "has none: set lumped = false or elements = 1")
    if p.axial_drag and p.elements == 1:
        yield ("axial_drag needs elements > 1: the paper's Disk 1 (Eq. 2) has wall friction "
               "around the pipe only")
    ratio = p.string_dt / p.dt
    if p.string_dt > 0.0 and abs(ratio - round(ratio)) > 1e-9 * ratio:
        yield (f"string_dt = {p.string_dt} s must be a whole multiple of dt = {p.dt} s "
               "(the bit is sub-stepped at dt)")


def _drive_loop_errors(p: SimParams) -> Iterator[str]:
    """The explicit step of the PI drive's speed loop is stable and does not ring when
    Kp dt / J_td < 1 and the integral corner Ki / Kp stays below 1 / dt (docs/model.md)."""
    if p.td_kp * p.dt / p.J_td >= 1.0:
        yield (f"td_kp = {p.td_kp} N m s/rad is too stiff for dt = {p.dt} s and J_td = "
               f"{p.J_td} kg m^2: the speed loop needs td_kp dt / J_td < 1")
    if p.td_ki > 0.0 and p.td_ki * p.dt >= p.td_kp:
        yield (f"td_ki = {p.td_ki} N m/rad needs td_kp above td_ki dt = {p.td_ki * p.dt} "
               "N m s/rad (integral corner below 1/dt)")


def params_from_mapping(values: Mapping[str, Any], base: SimParams | None = None) -> SimParams:
    """A `SimParams` from `base` (defaults if None) with the keys of `values` applied.

    Unknown keys and bad values raise ValueError naming every offending key.
    """
    unknown = sorted(set(values) - set(FIELD_SPECS))
    if unknown:
        raise ValueError(f"unknown parameter(s): {', '.join(unknown)}; known: "
                         f"{', '.join(FIELD_SPECS)}")
    coerced = {k: coerce_value(FIELD_SPECS[k], v) for k, v in values.items()}
    return dataclasses.replace(base or SimParams(), **coerced)


def parse_assignment(text: str) -> tuple[str, Any]:
    """Parse a CLI `key=value` for a SimParams field into its name and a typed value."""
    return parse_assignment_for(text, FIELD_SPECS, "see 'drill-sim params'")


__all__ = ["FIELD_SPECS", "FieldSpec", "SimParams", "field_specs", "params_from_mapping",
           "parse_assignment", "parse_number", "validation_errors"]
