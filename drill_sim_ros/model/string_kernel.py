"""The compiled loop of the N-element string: the elements (string_step) at the string step
Dt = substeps x dt, the BHA and bit at the paper's dt within it (docs/model.md, "String").

Per string step: every element force from the state at its start (the BHA's included), the
elements advanced by Dt; then the BHA and bit take `substeps` steps of dt against the bottom
element, whose angle and depth move linearly from their old to their new values within the
string step; the bit laws, the delay profile, the stop rules and the statistics are those of
the paper kernel (kernel.py, forces.py), reused. With substeps = 1 every force is that of the
old state, as in the paper kernel. Problems come back as layout.STATUS_* codes.
"""

import math
from collections import namedtuple

from ._jit import drop_stale_caches, kernel_jit
from .kernel import (Forces, accumulate, bit_loads, disk2_accelerations, health_status,
                     load_state, load_stats, profile_record, stop_bit, store,
                     top_drive_outputs, write_sample)
from .layout import (BIT_LAW_SWITCH, INTEGRATOR_EULER, M_KLAST, P_AXIAL, P_BITLAW, P_DT,
                     P_INTEG, P_KEEPSURF, P_LATERAL, P_TOPDRIVE, STATUS_NON_FINITE,
                     STATUS_OK, STATUS_OUTSIDE_HOLE, STATUS_SPEED_LIMIT, TOP_DRIVE_PI)
from .string_layout import (C_KA, C_KT, E_PHI, E_VX, E_VY, E_VZ, E_W, E_X, E_Y, E_Z,
                            SP_CA_BHA, SP_CT_BHA, SP_DRAG, SP_DT, SP_INV_J_BHA, SP_INV_M_BHA,
                            SP_SUB)
from .string_step import HEALTH_NON_FINITE, HEALTH_OK, HEALTH_OUTSIDE, elements_step

Holds = namedtuple("Holds", ("hold_rot", "hold_axial"))


@kernel_jit
def bha_forces(q, theta, w0, phi_anchor, z_anchor, k_t, k_a, ring_z, ring_t, k_last, sp,
               top, p):
    """Eq. 2's Disk 2 (the BHA and bit) against the bottom element at (phi_anchor, z_anchor),
    as kernel.forces_at; `top` is what string_step.elements_step returned (health, the bottom
    element's contact F_n, F_t, F1x, F1y, T1, penetration, psi_dot; top spring torque and
    force)."""
    z2, phi2, vz2, w2, z_t, t, w_t, td_i, hole = (q[4], q[5], q[10], q[11], q[13], q[14],
                                                  q[15], q[16], q[17])
    b = bit_loads(z2, phi2, vz2, w2, z_t, t, hole, phi_anchor, z_anchor, k_t,
                  sp[SP_CT_BHA], k_a, sp[SP_CA_BHA], w0, ring_z, ring_t, k_last, p)
    aphi2, az2 = disk2_accelerations(b, sp[SP_INV_J_BHA], sp[SP_INV_M_BHA], p)
    acc_t, integral_rate, drive_speed, motor, surface = top_drive_outputs(
        theta, w_t, td_i, top[8], p)
    return Forces(0.0, 0.0, 0.0, 0.0, az2, aphi2, b.hold_rot, b.hold_axial, b.W_b, b.T_b,
                  b.depth_of_cut, b.delay, b.mode, top[1], top[2], top[3], top[4], top[5],
                  top[6], top[7], surface, top[9], acc_t, integral_rate, drive_speed, motor)


@kernel_jit
def bha_step(q, f, p):
    """The BHA's speeds and position after one step of dt (kernel.integrate's Disk 2 part);
    returns (z2, phi2, z2_dot, phi2_dot)."""
    z2, phi2, vz2, w2 = q[4], q[5], q[10], q[11]
    dt = p[P_DT]
    nw2, nvz2 = stop_bit(w2, w2 + f.acc_phi2 * dt, vz2, vz2 + f.acc_z2 * dt,
                         Holds(f.hold_rot, f.hold_axial), p)
    if p[P_INTEG] == INTEGRATOR_EULER:
        return z2 + vz2 * dt, phi2 + w2 * dt, nvz2, nw2
    return z2 + nvz2 * dt, phi2 + nw2 * dt, nvz2, nw2


@kernel_jit
def mirror(q, el, n, z2, phi2, vz2, w2, t, hole):
    """The scalar state tuple with Disk 1's slots holding the bottom element."""
    b = n - 1
    return (el[E_X, b], el[E_Y, b], el[E_Z, b], el[E_PHI, b], z2, phi2, el[E_VX, b],
            el[E_VY, b], el[E_VZ, b], el[E_W, b], vz2, w2, q[12], q[13], t, q[15], q[16], hole)


@kernel_jit
def top_drive_step(q, f, theta, v0, dt_s, euler, p):
    """(phi_t, z_t, phi_t_dot, td_integral) after a string step (kernel.integrate's rule)."""
    phi_t, z_t, w_t, td_i = q[12], q[13], q[15], q[16]
    if p[P_TOPDRIVE] == TOP_DRIVE_PI:
        nw_t = w_t + f.acc_phi_t * dt_s
        uw_t = w_t if euler else nw_t
        td_i += f.integral_rate * dt_s
    else:
        nw_t = uw_t = theta
    return phi_t + uw_t * dt_s, z_t + v0 * dt_s, nw_t, td_i


@kernel_jit
def sync_trig(trig, el):
    """cos and sin of every element angle into trig (nothing when trig has no columns)."""
    if trig.shape[1] == el.shape[1]:
        for i in range(el.shape[1]):
            trig[0, i] = math.cos(el[E_PHI, i])
            trig[1, i] = math.sin(el[E_PHI, i])


@kernel_jit
def string_advance(s, el, coef, loads, trig, sp, p, theta_in, v0_in, w0_in, n_steps, ring_z,
                   ring_t, meta, stats, trace, decimation, step_index):
    """Advance by up to n_steps string steps (each sp[SP_SUB] BHA steps of dt).

    As kernel.advance, with el the element state, coef its coefficients, loads the element
    loads of the last step; theta_in, v0_in, w0_in per string step or of length 1; samples
    every `decimation` BHA steps; trig (2 x N, or no columns at N = 1) the work rows of the
    elements' cos and sin. Returns (string steps done, status, trace rows).
    """
    n = el.shape[1]
    sync_trig(trig, el)
    sub = int(sp[SP_SUB])
    dt_s = sp[SP_DT]
    euler = p[P_INTEG] == INTEGRATOR_EULER
    lateral, axial = p[P_LATERAL] != 0.0, p[P_AXIAL] != 0.0
    drag = sp[SP_DRAG] != 0.0
    cutting = p[P_BITLAW] != BIT_LAW_SWITCH
    keep = p[P_KEEPSURF] != 0.0
    dt = p[P_DT]
    k_t, k_a = coef[C_KT, n], coef[C_KA, n]
    q = load_state(s)
    st = load_stats(stats)
    k_last = meta[M_KLAST]
    rows = 0
    bha_index = step_index * sub
    countdown = (decimation - bha_index % decimation) % decimation if decimation > 0 else -1
    n_theta, n_v0, n_w0 = theta_in.shape[0], v0_in.shape[0], w0_in.shape[0]
    status = STATUS_OK
    done = 0
    while done < n_steps and status == STATUS_OK:
        theta = theta_in[done if n_theta > 1 else 0]
        v0 = v0_in[done if n_v0 > 1 else 0]
        w0 = w0_in[done if n_w0 > 1 else 0]
        b = n - 1
        phi_b, z_b = el[E_PHI, b], el[E_Z, b]
        top = elements_step(el, coef, loads, trig, n, q[5], q[4], q[12], q[13], dt_s, euler,
                            lateral, axial, drag, done == n_steps - 1, p)
        health = top[0]
        ub_phi = (el[E_PHI, b] - phi_b) / dt_s          # the bottom element's step rate
        ub_z = (el[E_Z, b] - z_b) / dt_s
        qb = q
        f0 = bha_forces(q, theta, w0, phi_b, z_b, k_t, k_a, ring_z, ring_t, k_last, sp,
                        top, p)
        for k in range(sub):
            f = f0 if k == 0 else bha_forces(qb, theta, w0, phi_b + k * dt * ub_phi,
                                             z_b + k * dt * ub_z, k_t, k_a, ring_z, ring_t,
                                             k_last, sp, top, p)
            if countdown == 0:
                if rows < trace.shape[0]:
                    write_sample(trace[rows], qb, f, theta, v0, w0)
                    rows += 1
                countdown = decimation
            countdown -= 1
            st = accumulate(st, qb, f, p)
            nz2, nphi2, nvz2, nw2 = bha_step(qb, f, p)
            if cutting:
                k_last = profile_record(ring_z, ring_t, k_last, qb[5], nphi2, qb[4], nz2,
                                        qb[14], keep or f.mode == 6, p)
            qb = (qb[0], qb[1], qb[2], qb[3], nz2, nphi2, qb[6], qb[7], qb[8], qb[9], nvz2,
                  nw2, qb[12], qb[13], qb[14] + dt, qb[15], qb[16], max(qb[17], nz2))
        phi_t, z_t, w_t, td_i = top_drive_step(q, f0, theta, v0, dt_s, euler, p)
        q = mirror((q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7], q[8], q[9], q[10], q[11],
                    phi_t, z_t, q[14], w_t, td_i, q[17]), el, n, qb[4], qb[5], qb[10],
                   qb[11], qb[14], qb[17])
        status = health_status(q, p)
        if health == HEALTH_NON_FINITE:
            status = STATUS_NON_FINITE
        elif status == STATUS_OK and health == HEALTH_OUTSIDE:
            status = STATUS_OUTSIDE_HOLE
        elif status == STATUS_OK and health != HEALTH_OK:
            status = STATUS_SPEED_LIMIT
        done += 1
    store(s, q)
    store(stats, st)
    meta[M_KLAST] = k_last
    return done, status, rows


@kernel_jit
def string_sample_now(s, el, coef, loads, trig, sp, p, theta, v0, w0, ring_z, ring_t, meta,
                      out, scratch):
    """The sample at the current state without advancing: the element pass runs on a copy
    (scratch, the shape of el) and also fills `loads`."""
    n = el.shape[1]
    for r in range(el.shape[0]):
        for i in range(n):
            scratch[r, i] = el[r, i]
    q = load_state(s)
    sync_trig(trig, el)
    top = elements_step(scratch, coef, loads, trig, n, q[5], q[4], q[12], q[13], sp[SP_DT],
                        p[P_INTEG] == INTEGRATOR_EULER, p[P_LATERAL] != 0.0,
                        p[P_AXIAL] != 0.0, sp[SP_DRAG] != 0.0, True, p)
    f = bha_forces(q, theta, w0, el[E_PHI, n - 1], el[E_Z, n - 1], coef[C_KT, n],
                   coef[C_KA, n], ring_z, ring_t, meta[M_KLAST], sp, top, p)
    write_sample(out, q, f, theta, v0, w0)


drop_stale_caches("drill_sim_ros_string_kernel.digest")   # its own stamp: see _jit
