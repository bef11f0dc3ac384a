"""Coefficients of the N-element string (docs/model.md, "String"): masses, springs, bending
bands, damping, gravity per element, and the stable step.

N = 1 takes the Eq. 2 values of `coefficients` unchanged (Table 2 or Eq. 37, as selected), so
the string kernel at N = 1 is Eq. 2. N > 1 takes everything from Table 1: each element of length
l = L_p / N is a lump at its midpoint with J = rho I_0 l and m = rho A l; the springs between
lumps are GI_0 / l and EA / l, the two end springs (top drive to the first lump, last lump to
the BHA) are half as long, 2 GI_0 / l and 2 EA / l; the BHA is rho I_0c L_c, rho A_c L_c.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import layout as L
from . import string_layout as S
from .coefficients import (kernel_param_values, lumped_properties, pack_kernel_params,
                           tube_section)
from .params import SimParams
from .string_eigen import chain_matrix, gershgorin_upper, lowest_eigenvalues

SAFETY = 0.8            # the automatic string step stays this far inside the stable step
MAX_AUTO_STRING_DT = 1e-3   # s: the automatic string step never exceeds this
CONTACT_OMEGA_DT = 0.25     # the automatic string step's limit on omega_contact x Dt


@dataclass(frozen=True)
class StringCoefficients:
    """What the string kernel reads: layout's parameter vector, the string scalars and the
    per-element coefficient rows (string_layout.COEF_FIELDS, N + 1 columns)."""

    kparams: np.ndarray
    sparams: np.ndarray
    coef: np.ndarray
    stable_dt: float              # s: largest stable string step (semi-implicit Euler)
    stiffest: str                 # what sets stable_dt

    @property
    def elements(self) -> int:
        return self.coef.shape[1] - 1


def default_inclination(p: SimParams) -> np.ndarray:
    """The paper's orientation for every element: horizontal (90 degrees, in rad)."""
    return np.full(p.elements, math.pi / 2)


def default_clearance(p: SimParams) -> np.ndarray:
    """Radial clearance (D_b - D_p1) / 2 for every element (m)."""
    return np.full(p.elements, (p.D_b - p.D_p1) / 2)


def _snap(values: np.ndarray) -> np.ndarray:
    """sin and cos of whole right angles exactly (cos(pi / 2) is 6e-17 in floating point)."""
    out = values.copy()
    out[np.abs(out) < 1e-15] = 0.0
    out[np.abs(out - 1.0) < 1e-15] = 1.0
    out[np.abs(out + 1.0) < 1e-15] = -1.0
    return out


def bending_bands(ei: float, n: int, length: float) -> tuple[np.ndarray, ...]:
    """(diagonal, first, second off-diagonal) of the bending stiffness of n lumps at the
    midpoints of n segments of a beam of `length` pinned at both ends (the top drive and the
    BHA hold it at the hole axis): K = D^T W D, with D the second difference on the
    non-uniform grid (l / 2 to each support) and W = EI times each lump's share of length,
    so that x^T K x / 2 is the bending energy EI / 2 int w''^2 ds, second order in l."""
    seg = length / n
    hm = np.full(n, seg)
    hp = np.full(n, seg)
    hm[0] = hp[-1] = seg / 2
    lower = 2.0 / ((hm + hp) * hm)          # D[i, i-1]
    upper = 2.0 / ((hm + hp) * hp)          # D[i, i+1]
    mid = -(lower + upper)
    w = ei * (hm + hp) / 2
    k0 = w * mid ** 2
    k0[1:] += w[:-1] * upper[:-1] ** 2
    k0[:-1] += w[1:] * lower[1:] ** 2
    k1 = np.zeros(n)
    k1[:-1] = w[:-1] * mid[:-1] * upper[:-1] + w[1:] * lower[1:] * mid[1:]
    k2 = np.zeros(n)
    k2[:-2] = w[1:-1] * lower[1:-1] * upper[1:-1]
    return k0, k1, k2


def _first_omega(diag, off1, off2, mass) -> float:
    return math.sqrt(lowest_eigenvalues(diag, off1, off2, mass, 1, rtol=1e-9)[0])


def _element_rows(p: SimParams, kv: dict) -> dict[str, np.ndarray]:
    """Masses, springs, bending and damping per element for N > 1 (geometry, Table 1)."""
    n = p.elements
    seg = p.L_p / n
    pipe, collar = tube_section(p.D_p1, p.D_p2), tube_section(p.D_c1, p.D_c2)
    J = np.full(n, p.rho * pipe.polar_moment * seg)
    m = np.full(n, p.rho * pipe.area * seg)
    J_bha, m_bha = p.rho * collar.polar_moment * p.L_c, p.rho * collar.area * p.L_c
    k_t = np.full(n + 1, p.G * pipe.polar_moment / seg)
    k_a = np.full(n + 1, p.E * pipe.area / seg)
    k_t[0] = k_t[-1] = 2 * p.G * pipe.polar_moment / seg
    k_a[0] = k_a[-1] = 2 * p.E * pipe.area / seg
    kb0, kb1, kb2 = bending_bands(p.E * pipe.bending_moment, n, p.L_p)
    zeros = np.zeros(n + 1)
    # damping: mass-proportional, the paper's ratio on the first mode of each motion
    alpha_t = 2 * p.xi * _first_omega(*chain_matrix(k_t[:n + 1], np.append(J, J_bha)),
                                      zeros, np.append(J, J_bha))
    alpha_a = 2 * p.eta * _first_omega(*chain_matrix(k_a[:n + 1], np.append(m, m_bha)),
                                       zeros, np.append(m, m_bha))
    alpha_b = 2 * p.kappa * _first_omega(kb0, kb1, kb2, m)
    return dict(J=J, m=m, J_bha=J_bha, m_bha=m_bha, k_t=k_t, k_a=k_a, kb0=kb0, kb1=kb1,
                kb2=kb2, c_t=alpha_t * J, c_a=alpha_a * m, c_b=alpha_b * m,
                c_t_bha=alpha_t * J_bha, c_a_bha=alpha_a * m_bha,
                buoyancy=m * (p.F_u / lumped_properties(p).m1))


def _disk_rows(kv: dict) -> dict[str, np.ndarray]:
    """N = 1: Disk 1 and Disk 2 of Eq. 2 with the values the paper kernel uses."""
    one = np.ones(1)
    return dict(J=one / kv["inv_J1"], m=one / kv["inv_m1"], J_bha=1.0 / kv["inv_J2"],
                m_bha=1.0 / kv["inv_m2"], inv_J=one * kv["inv_J1"], inv_m=one * kv["inv_m1"],
                k_t=np.full(2, kv["k_t"]), k_a=np.full(2, kv["k_a"]),
                kb0=one * kv["k_b"], kb1=np.zeros(1), kb2=np.zeros(1),
                c_t=one * kv["c_t"], c_a=one * kv["c_a"], c_b=one * kv["c_b"],
                c_t_bha=kv["c_t"], c_a_bha=kv["c_a"], inv_J_bha=kv["inv_J2"],
                inv_m_bha=kv["inv_m2"])


def string_coefficients(p: SimParams, inclination: np.ndarray | None = None,
                        clearance: np.ndarray | None = None) -> StringCoefficients:
    """Everything the string kernel needs for `p`; `inclination` (rad from vertical) and
    `clearance` (m) per element, default the paper's horizontal hole of diameter D_b."""
    n = p.elements
    inc = default_inclination(p) if inclination is None else np.asarray(inclination, float)
    clr = default_clearance(p) if clearance is None else np.asarray(clearance, float)
    if inc.shape != (n,) or clr.shape != (n,):
        raise ValueError(f"inclination and clearance need one value per element ({n}), got "
                         f"{inc.shape[0]} and {clr.shape[0]}")
    kv = kernel_param_values(p)
    rows = _disk_rows(kv) if n == 1 else _element_rows(p, kv)
    coef = np.zeros((S.N_COEF, n + 1))
    coef[S.C_INV_J, :n] = rows.get("inv_J", 1.0 / rows["J"])
    coef[S.C_INV_M, :n] = rows.get("inv_m", 1.0 / rows["m"])
    for row, name in ((S.C_CT, "c_t"), (S.C_CA, "c_a"), (S.C_CB, "c_b"), (S.C_KB0, "kb0"),
                      (S.C_KB1, "kb1"), (S.C_KB2, "kb2")):
        coef[row, :n] = rows[name]
    coef[S.C_KT], coef[S.C_KA] = rows["k_t"], rows["k_a"]
    coef[S.C_CLEAR, :n] = clr
    _gravity_rows(p, kv, rows, inc, coef)
    kp = pack_kernel_params(p)
    kp[L.P_AXCOMP] = float(np.sum(1.0 / rows["k_a"]))
    kp[L.P_AXSAG] = axial_sag(coef[S.C_FAX, :n], rows["k_a"])
    stable, stiffest = stable_string_step(p, coef, rows["m"], rows["J"])
    sub = substeps(p, stable, stiffest)
    sp = np.zeros(S.N_STRING_PARAMS)
    sp[S.SP_SUB], sp[S.SP_DT] = sub, sub * p.dt
    sp[S.SP_INV_J_BHA] = rows.get("inv_J_bha", 1.0 / rows["J_bha"])
    sp[S.SP_INV_M_BHA] = rows.get("inv_m_bha", 1.0 / rows["m_bha"])
    sp[S.SP_CT_BHA], sp[S.SP_CA_BHA] = rows["c_t_bha"], rows["c_a_bha"]
    sp[S.SP_DRAG] = 1.0 if p.axial_drag else 0.0
    return StringCoefficients(kp, sp, coef, stable, stiffest)


def axial_sag(weights: np.ndarray, k_a: np.ndarray) -> float:
    """The string's stretch under its own weight along the well (m), block to bit, with no
    rock under the bit: spring i (of the N + 1, top down) carries the axial weight of the
    elements below it (`weights`, N, C_FAX). The bit hangs this much deeper than W_0 alone
    puts it (forces.off_bottom)."""
    below = np.append(np.cumsum(weights[::-1])[::-1], 0.0)
    return float(np.sum(below / k_a))


def _gravity_rows(p: SimParams, kv: dict, rows: dict, inc: np.ndarray,
                  coef: np.ndarray) -> None:
    """Weight minus buoyancy of each element, across the hole (-y) by sin(inclination) and
    along it (+z, towards the bit) by cos(inclination). N = 1 with the paper's orientation
    keeps Eq. 2's lateral force -m1 g + F_u exactly; N > 1 keeps the one-lump model's ratio
    of buoyancy to mass, F_u / m1 (N/kg; m1 of Table 2, or rho A L_p with stiffness_source
    'geometry'), for every element, whatever the string's length."""
    n = p.elements
    if n == 1 and np.all(inc == math.pi / 2):
        coef[S.C_FLAT, 0] = kv["lateral_force"]
        return
    if not p.gravity:
        return
    buoyancy = rows.get("buoyancy", np.full(n, p.F_u))
    net = rows["m"] * p.g - buoyancy
    if p.lateral:
        coef[S.C_FLAT, :n] = -net * _snap(np.sin(inc))
    if p.axial:
        coef[S.C_FAX, :n] = net * _snap(np.cos(inc))


def stable_string_step(p: SimParams, coef: np.ndarray, m: np.ndarray, J: np.ndarray
                       ) -> tuple[float, str]:
    """(s, what) the largest step of semi-implicit Euler for the elements: 2 / omega_max,
    omega_max bounded by Gershgorin's theorem for the torsional and axial chains, the bending
    bands plus the wall contact k_p, and shortened by each motion's damping ratio z by the
    factor sqrt(1 + z^2) - z. The BHA and bit are stepped at dt, checked by the paper's law."""
    n = p.elements
    kt, ka = coef[S.C_KT], coef[S.C_KA]
    candidates = [("torsion", 2 * (kt[:n] + kt[1:]), J, coef[S.C_CT, :n])]
    if p.axial:
        candidates.append(("axial springs", 2 * (ka[:n] + ka[1:]), m, coef[S.C_CA, :n]))
    if p.lateral:
        bend = gershgorin_upper(coef[S.C_KB0, :n], coef[S.C_KB1, :n], coef[S.C_KB2, :n], m)
        candidates.append(("bending", bend * m, m, coef[S.C_CB, :n]))
        candidates.append(("wall contact k_p", np.full(n, p.k_p), m, np.full(n, p.c_p)))
    best, what = math.inf, ""
    for name, k, mass, c in candidates:
        omega2 = k / mass
        zeta = np.where(omega2 > 0, c / (2 * np.sqrt(np.maximum(k * mass, 1e-300))), 0.0)
        step = 2 / np.sqrt(np.maximum(omega2, 1e-300)) * (np.sqrt(1 + zeta ** 2) - zeta)
        i = int(np.argmin(step))
        if step[i] < best:
            best, what = float(step[i]), f"{name} of element {i + 1}"
    return best, what


def accurate_contact_step(p: SimParams) -> float:
    """s: the automatic string step keeps omega_c Dt <= CONTACT_OMEGA_DT for the wall contact
    of one element, omega_c = sqrt(k_p / m): stable steps up to 2 / omega_c, but above about
    0.25 the impacts of a pipe falling onto the wall under gravity no longer keep the energy
    (docs/verification.md, "String": energy)."""
    if not p.lateral or p.k_p <= 0.0:
        return math.inf
    pipe = tube_section(p.D_p1, p.D_p2)
    m = p.rho * pipe.area * p.L_p / p.elements
    return CONTACT_OMEGA_DT / math.sqrt(p.k_p / m)


def substeps(p: SimParams, stable: float, stiffest: str = "") -> int:
    """BHA/bit steps per string step: string_dt / dt, or for string_dt = 0 the largest whole
    number keeping the string step within SAFETY x stable and MAX_AUTO_STRING_DT. N = 1 is
    the paper's model: one step of dt. Refuses (ValueError) a step beyond the stable one."""
    if p.elements == 1:
        return 1
    if p.string_dt > 0.0:
        if p.string_dt > stable:
            raise ValueError(f"string_dt = {p.string_dt:g} s exceeds the stable step "
                             f"{stable:.3g} s of this {p.elements}-element string (set by "
                             f"the {stiffest}); use at most {stable:.3g} s, or 0 for the "
                             "automatic step")
        return int(round(p.string_dt / p.dt))
    if p.dt > stable:
        raise ValueError(f"dt = {p.dt:g} s exceeds the stable step {stable:.3g} s of this "
                         f"{p.elements}-element string (set by the {stiffest}); use a smaller "
                         "dt or fewer elements")
    limit = min(SAFETY * stable, MAX_AUTO_STRING_DT, accurate_contact_step(p))
    return max(1, int(math.floor(limit / p.dt * (1 + 1e-12))))
