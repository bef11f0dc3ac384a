"""One step of the N pipe elements of the string (compiled; docs/model.md, "String").

Each element i carries Eq. 2's Disk 1 equations with its own neighbours in place of the top
drive and Disk 2: torsion and axial motion through the springs above and below
(string_layout.C_KT, C_KA), lateral motion with the bending bands (C_KB0..2), the wall contact
and friction of Eqs. 4-11 in its own section of hole, its mass eccentricity, damping, and its
weight and buoyancy along its inclination. One pass over the elements, updated in place: the
old values of the two elements above are kept in locals, so every force is that of the state
at the start of the step, as in Appendix B. Nothing allocates or raises.
"""

import math

from ._jit import kernel_jit
from .forces import wall_contact_at, wall_contact_dragged
from .layout import P_E, P_MAX_ANGULAR, P_MAX_LINEAR, P_MAXPEN
from .string_layout import (C_CA, C_CB, C_CLEAR, C_CT, C_FAX, C_FLAT, C_INV_J, C_INV_M, C_KA,
                            C_KB0, C_KB1, C_KB2, C_KT, E_PHI, E_VX, E_VY, E_VZ, E_W, E_X, E_Y,
                            E_Z, L_FN, L_FT, L_PEN, L_TENSION, L_TORQUE)

HEALTH_OK = 0
HEALTH_NON_FINITE = 1
HEALTH_OUTSIDE = 2
HEALTH_SPEED = 3


@kernel_jit(inline="always")
def bending_force(coef, x, i, n, x_m2, x_m1, x_0):
    """Lateral bending force (N) on element i from the pentadiagonal bands, with the old
    values x_m2, x_m1 of the two elements above and x_0 of element i."""
    f = coef[C_KB0, i] * x_0
    if i + 1 < n:
        f += coef[C_KB1, i] * x[i + 1]
    if i >= 1:
        f += coef[C_KB1, i - 1] * x_m1
    if i + 2 < n:
        f += coef[C_KB2, i] * x[i + 2]
    if i >= 2:
        f += coef[C_KB2, i - 2] * x_m2
    return f


@kernel_jit
def store_loads(loads, i, torque, tension, f_n, f_t, delta):
    """Element i's loads into their rows (string_layout.L_*)."""
    loads[L_TORQUE, i] = torque
    loads[L_TENSION, i] = tension
    loads[L_FN, i] = f_n
    loads[L_FT, i] = f_t
    loads[L_PEN, i] = delta


@kernel_jit
def health_code(total, outside, fast):
    """HEALTH_* from the sum of the new state (non-finite if any value is), a pipe beyond
    its penetration limit, a speed beyond its limit, in that order."""
    if not math.isfinite(total):
        return HEALTH_NON_FINITE
    if outside:
        return HEALTH_OUTSIDE
    if fast:
        return HEALTH_SPEED
    return HEALTH_OK


@kernel_jit(inline="always")
def rotate(c, s, d):
    """(cos, sin) of an angle turned by d (rad, |d| << 1): the rotation by d with its Taylor
    series to d^5 (error d^6 / 720, below 1e-15 for |d| < 0.01), then one Newton step back to
    the unit circle. Tracks the element angle without a sine and cosine per step; the kernel
    starts each call from math.cos and math.sin (string_kernel.sync_trig)."""
    d2 = d * d
    cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0))
    sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0)))
    nc = c * cd - s * sd
    ns = s * cd + c * sd
    r = 1.5 - 0.5 * (nc * nc + ns * ns)
    return nc * r, ns * r


@kernel_jit
def elements_step(el, coef, loads, trig, n, phi_bha, z_bha, phi_t, z_t, dt, euler, lateral,
                  axial, drag, write_loads, p):
    """Advance the n elements (rows string_layout.E_*) by dt against the old BHA angle and
    depth (phi_bha, z_bha) and the top drive (phi_t, z_t).

    Returns (health code, then for the bottom element at the old state: F_n, F_t, F1x, F1y,
    T1, penetration, psi_dot; then the torque k_t0 (phi_t - phi_0) the top spring puts on
    the string and its tension k_a0 (z_0 - z_t), the hook load). With write_loads,
    per-element loads go to `loads`. With drag (and lateral), the wall friction acts along
    the pipe too (forces.wall_contact_dragged, SimParams.axial_drag).
    trig holds cos and sin of every element's angle (rows 0, 1; see rotate), or has no
    columns: then math.cos and math.sin of the angle (N = 1, Eq. 2's arithmetic).
    """
    tracked = trig.shape[1] == n
    x, y, z, phi = el[E_X], el[E_Y], el[E_Z], el[E_PHI]
    vx, vy, vz, w = el[E_VX], el[E_VY], el[E_VZ], el[E_W]
    e = p[P_E]
    pen_limit = p[P_MAXPEN]
    w_max, v_max = p[P_MAX_ANGULAR], p[P_MAX_LINEAR]
    phi_up, z_up = phi_t, z_t                    # old values of the node above
    x_m1 = x_m2 = y_m1 = y_m2 = 0.0
    total = 0.0
    outside = False
    fast = False
    bottom = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    top_torque = coef[C_KT, 0] * (phi_t - phi[0])
    top_force = coef[C_KA, 0] * (z[0] - z_t)      # the hook load: the top spring's tension
    for i in range(n):
        xi, yi, zi, phii = x[i], y[i], z[i], phi[i]
        vxi, vyi, vzi, wi = vx[i], vy[i], vz[i], w[i]
        last = i == n - 1
        phi_dn = phi_bha if last else phi[i + 1]
        z_dn = z_bha if last else z[i + 1]
        kt_up, kt_dn = coef[C_KT, i], coef[C_KT, i + 1]
        f1x = f1y = t1 = f_n = f_t = f_z = 0.0
        delta = -coef[C_CLEAR, i]
        if lateral and drag:
            f1x, f1y, t1, f_n, f_t, delta, f_z = wall_contact_dragged(
                xi, yi, vxi, vyi, wi, vzi, coef[C_CLEAR, i], p)
        elif lateral:
            f1x, f1y, t1, f_n, f_t, delta = wall_contact_at(xi, yi, vxi, vyi, wi,
                                                            coef[C_CLEAR, i], p)
        aphi = (-coef[C_CT, i] * wi - (kt_up * (phii - phi_up) + kt_dn * (phii - phi_dn))
                - t1) * coef[C_INV_J, i]
        az = 0.0
        if axial:
            ka_up, ka_dn = coef[C_KA, i], coef[C_KA, i + 1]
            az = (-coef[C_CA, i] * vzi - (ka_up * (zi - z_up) + ka_dn * (zi - z_dn))
                  + coef[C_FAX, i] + f_z) * coef[C_INV_M, i]
        ax = ay = 0.0
        if lateral:
            spin = e * wi * wi
            cb, inv_m = coef[C_CB, i], coef[C_INV_M, i]
            bx = bending_force(coef, x, i, n, x_m2, x_m1, xi)
            by = bending_force(coef, y, i, n, y_m2, y_m1, yi)
            if tracked:
                cos_phi, sin_phi = trig[0, i], trig[1, i]
            else:
                cos_phi, sin_phi = math.cos(phii), math.sin(phii)
            ax = (-cb * vxi - bx + f1x) * inv_m + spin * cos_phi
            ay = (-cb * vyi - by + f1y + coef[C_FLAT, i]) * inv_m + spin * sin_phi
        if write_loads:
            store_loads(loads, i, kt_up * (phi_up - phii), coef[C_KA, i] * (zi - z_up), f_n,
                        f_t, delta)
        if last:
            beta2 = xi * xi + yi * yi
            psi_dot = (xi * vyi - yi * vxi) / beta2 if beta2 > 0.0 else 0.0
            bottom = (f_n, f_t, f1x, f1y, t1, delta, psi_dot)
        nvx, nvy, nvz, nw = vxi + ax * dt, vyi + ay * dt, vzi + az * dt, wi + aphi * dt
        if euler:
            ux, uy, uz, uw = vxi, vyi, vzi, wi
        else:
            ux, uy, uz, uw = nvx, nvy, nvz, nw
        nx, ny = xi + ux * dt, yi + uy * dt
        x[i], y[i], z[i], phi[i] = nx, ny, zi + uz * dt, phii + uw * dt
        if tracked and lateral:
            trig[0, i], trig[1, i] = rotate(trig[0, i], trig[1, i], uw * dt)
        vx[i], vy[i], vz[i], w[i] = nvx, nvy, nvz, nw
        total += (nx + ny) + (nvx + nvy + nvz + nw) + (z[i] + phi[i])
        limit = coef[C_CLEAR, i] + pen_limit
        outside = outside or nx * nx + ny * ny > limit * limit
        fast = fast or abs(nw) > w_max or max(abs(nvx), abs(nvy), abs(nvz)) > v_max
        x_m2, x_m1, y_m2, y_m1 = x_m1, xi, y_m1, yi
        phi_up, z_up = phii, zi
    return (health_code(total, outside, fast), bottom[0], bottom[1], bottom[2], bottom[3],
            bottom[4], bottom[5], bottom[6], top_torque, top_force)
