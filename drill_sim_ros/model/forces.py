"""Compiled force laws: pipe-wall contact (Eqs. 4-11), bit-rock cutting (Eqs. 12-16, the five
modes of Sec. 3.2, and off bottom), the switch-model dry friction of Cases I-II (Eq. 19) and
the PI top drive (docs/model.md, "Top drive").

Every function takes the kernel parameter vector `p` (layout.P_*) and scalars, returns scalars,
allocates nothing and does no I/O.
"""

import math

from ._jit import kernel_jit

from .layout import (P_AXCOMP, P_AXSAG, P_BIT_RADIUS, P_CLEAR, P_CP, P_DV, P_DZ, P_ELL,
                     P_EPS, P_FSCALE, P_GAMMA, P_GAMMAB, P_INV_JTD, P_KP, P_MUCD, P_MUR, P_MUSD,
                     P_PIPE_RADIUS, P_SIGMA, P_TD_MAX_TORQUE, P_TDKI, P_TDKP, P_VF, P_ZETA)


@kernel_jit
def regularized_friction(v_r, scale):
    """Friction coefficient shape of Eq. 9: tanh(u) + u / (1 + u^2), u = v_r * scale.

    `scale` is 1/chi for Eq. 9 as printed (friction_steepness = 'divide') or chi ('multiply').
    """
    u = v_r * scale
    return math.tanh(u) + u / (1.0 + u * u)


@kernel_jit
def wall_contact(x1, y1, vx1, vy1, w1, p):
    """Pipe-wall contact of Disk 1, Eqs. 1 and 4-11.

    x1, y1 (m), vx1, vy1 (m/s): lateral position and velocity of the pipe centre; w1 (rad/s):
    pipe speed phi1_dot. Returns (F1x, F1y, T1, F_n, F_t, delta): forces on the pipe (N, Eq. 10),
    friction torque T1 = F_t D_p1 / 2 (N m, Eq. 11; it enters Eq. 2 as -T1), normal force F_n
    (N, Eq. 6, clamped at zero: the wall pushes, never pulls), friction force F_t (N, Eq. 9) and
    penetration delta = beta - v (m, Eq. 4; negative means clearance).
    """
    return wall_contact_at(x1, y1, vx1, vy1, w1, p[P_CLEAR], p)


@kernel_jit(inline="always")
def normal_contact(x1, y1, vx1, vy1, clearance, p):
    """(delta, cos psi, sin psi, F_n) of Eqs. 4-7 for a pipe centre at (x1, y1) moving at
    (vx1, vy1) in a hole of radial clearance `clearance` (m); with delta <= 0 (no contact)
    the other three are not computed (0)."""
    beta = math.sqrt(x1 * x1 + y1 * y1)
    delta = beta - clearance
    if delta <= 0.0:
        return delta, 0.0, 0.0, 0.0
    inv_beta = 1.0 / beta
    cos_psi = x1 * inv_beta
    sin_psi = y1 * inv_beta
    v_n = vx1 * cos_psi + vy1 * sin_psi                                  # Eq. 7
    f_n = p[P_KP] * delta + p[P_CP] * v_n                                # Eq. 6
    if f_n < 0.0:
        f_n = 0.0
    return delta, cos_psi, sin_psi, f_n


@kernel_jit
def wall_contact_at(x1, y1, vx1, vy1, w1, clearance, p):
    """`wall_contact` with the radial clearance v (m) given: one element of an N-element
    string in its own section of hole (the same arithmetic as Disk 1's)."""
    delta, cos_psi, sin_psi, f_n = normal_contact(x1, y1, vx1, vy1, clearance, p)
    if delta <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, delta
    v_r = -vx1 * sin_psi + vy1 * cos_psi + p[P_PIPE_RADIUS] * w1                 # Eq. 8
    f_t = p[P_MUR] * regularized_friction(v_r, p[P_FSCALE]) * f_n       # Eq. 9
    f1x = -f_n * cos_psi + f_t * sin_psi                                 # Eq. 10
    f1y = -f_n * sin_psi - f_t * cos_psi
    return f1x, f1y, f_t * p[P_PIPE_RADIUS], f_n, f_t, delta


@kernel_jit
def wall_contact_dragged(x1, y1, vx1, vy1, w1, vz1, clearance, p):
    """`wall_contact_at` with the friction along the pipe as well (SimParams.axial_drag):
    Coulomb friction mu_r f(s) F_n opposes the contact point's whole slip velocity, its
    tangential v_r (Eq. 8) and axial vz1 together, s = sqrt(v_r^2 + vz1^2), with Eq. 9's
    shape f. Returns wall_contact_at's six values, F_t the tangential part, then the axial
    friction force on the pipe F_z (N, +z into the hole). With vz1 = 0 it is Eq. 9."""
    delta, cos_psi, sin_psi, f_n = normal_contact(x1, y1, vx1, vy1, clearance, p)
    if delta <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, delta, 0.0
    v_r = -vx1 * sin_psi + vy1 * cos_psi + p[P_PIPE_RADIUS] * w1                 # Eq. 8
    slip = math.sqrt(v_r * v_r + vz1 * vz1)
    per_slip = 0.0
    if slip > 0.0:
        per_slip = p[P_MUR] * regularized_friction(slip, p[P_FSCALE]) * f_n / slip
    f_t = per_slip * v_r
    f1x = -f_n * cos_psi + f_t * sin_psi                                 # Eq. 10
    f1y = -f_n * sin_psi - f_t * cos_psi
    return f1x, f1y, f_t * p[P_PIPE_RADIUS], f_n, f_t, delta, -per_slip * vz1


@kernel_jit
def cutting_bit(d, w2, vz2, f_app, t_app, p):
    """Bit-rock interaction of Sec. 3.2 (Eqs. 14-16) with the five modes of docs/model.md.

    d: combined depth of cut N d_N (m, Eq. 12); w2, vz2: bit speed (rad/s) and axial velocity
    (m/s); f_app (N), t_app (N m): force and torque the string and W_0 put on Disk 2, that is
    everything in its equations but W_b and T_b. Returns (W_b, T_b, mode, hold_rotation,
    hold_axial); a hold means the bit's speed in that direction stays exactly zero this step
    (stick, mode 5; or no progression, mode 3, while its wear-flat force is not saturated).
    Modes are checked in the order 4, 5, 2, 3, 1.
    """
    if d < 0.0:                                                          # mode 4: bit bounce
        return 0.0, 0.0, 4, False, False
    a = p[P_BIT_RADIUS]
    w_c = p[P_EPS] * a * p[P_ZETA] * d                                   # Eq. 15
    t_c = 0.5 * p[P_EPS] * a * a * d
    wf_max = a * p[P_ELL] * p[P_SIGMA]                                   # Eq. 16
    tf_max = 0.5 * p[P_MUCD] * a * p[P_GAMMA] * wf_max
    hold_axial = False
    if vz2 < -p[P_DZ]:                          # mode 2: retracting, wear flat off the rock
        axial_mode = 2
        w_f = 0.0
    elif vz2 <= p[P_DZ]:                        # mode 3: no progression
        axial_mode = 3
        w_f = f_app - w_c
        if w_f <= 0.0:
            w_f = 0.0
        elif w_f >= wf_max:
            w_f = wf_max
        else:
            hold_axial = True
    else:                                       # mode 1: normal cutting
        axial_mode = 1
        w_f = wf_max
    t_f = tf_max * w_f / wf_max if wf_max > 0.0 else 0.0
    w_b = w_c + w_f
    t_b = t_c + t_f
    if w2 <= p[P_DV] and t_app <= t_b:          # mode 5: stick, the bit never turns backward
        return w_b, t_app, 5, True, hold_axial
    return w_b, t_b, axial_mode, False, hold_axial


@kernel_jit
def switch_friction_bit(w2, t_app, w0, p):
    """Switch-model dry friction on the bit, Eq. 19 (Cases I and II).

    w2: bit speed (rad/s); t_app: the reaction torque of the string T_eb (N m); w0: applied
    WOB, the F_0 of Eq. 19 (N). Returns (T_b, mode, hold_rotation): mode 5 while stuck, else 3
    (the axial motion is frozen in these cases, so the bit makes no progression).
    """
    a = p[P_BIT_RADIUS]
    if abs(w2) <= p[P_DV]:
        t_sb = p[P_MUSD] * a * w0
        if abs(t_app) <= abs(t_sb):
            return t_app, 5, True
        return t_sb * math.copysign(1.0, t_app), 3, False
    weakening = math.exp(-p[P_GAMMAB] / p[P_VF] * abs(w2))
    return (a * w0 * (p[P_MUCD] + (p[P_MUSD] - p[P_MUCD]) * weakening)
            * math.copysign(1.0, w2), 3, False)


@kernel_jit
def off_bottom(z_t, w0, hole_depth, p):
    """True when the string holds the bit above the hole bottom: with no rock under it the bit
    would hang at z_t plus the string's stretch under its own weight along the well (0 in
    Eq. 2's horizontal hole) plus W_0 times the axial compliance (block to bit), short of the
    deepest point drilled (m). A bit above the rock (d < 0) is then off bottom (mode 6), else
    it bounces (mode 4): the string drives it back onto the rock (docs/model.md, "Off
    bottom")."""
    return z_t + p[P_AXSAG] + w0 * p[P_AXCOMP] < hole_depth


@kernel_jit
def pi_top_drive(theta, speed, integral, string_torque, p):
    """The PI top drive: J_td phi_t_ddot = T_m - T_s, T_m = clamp(Kp e + I, -T_max, T_max),
    e = theta - phi_t_dot, dI/dt = Ki e (docs/model.md, "Top drive").

    theta: speed set point (rad/s); speed: quill speed phi_t_dot (rad/s); integral: the
    integral torque I (N m); string_torque: T_s, the torque the string takes at the top (N m).
    Returns (quill acceleration (rad/s^2), motor torque T_m (N m), dI/dt (N m/s)). The integral
    stops while the torque limit holds and the error would drive it further (anti-windup).
    """
    error = theta - speed
    demand = p[P_TDKP] * error + integral
    t_max = p[P_TD_MAX_TORQUE]
    motor = min(max(demand, -t_max), t_max)
    winding = (demand > t_max and error > 0.0) or (demand < -t_max and error < 0.0)
    return ((motor - string_torque) * p[P_INV_JTD], motor,
            0.0 if winding else p[P_TDKI] * error)
