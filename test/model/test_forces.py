"""The compiled force laws of forces.py against the paper's Eqs. 4-11, 14-16 and 19.

Every function is called directly with the kernel parameter vector of a SimParams; the
expected values are written out from the equations here.
"""

import math

import numpy as np
import pytest

from drill_sim_ros.model import coefficients
from drill_sim_ros.model import layout as L
from drill_sim_ros.model.forces import (cutting_bit, regularized_friction, switch_friction_bit,
                                        wall_contact, wall_contact_at, wall_contact_dragged)
from drill_sim_ros.model.params import SimParams

REL = 1e-9


def vec(**kw):
    return coefficients.pack_kernel_params(SimParams(**kw))


def g9(u):
    """The bracket of Eq. 9 as a function of its argument u."""
    return math.tanh(u) + u / (1.0 + u * u)


# --- pipe-wall contact, Eqs. 4-11 -------------------------------------------------------------

CLEAR = (0.216 - 0.127) / 2          # Eq. 1, Table 1
R_PIPE = 0.127 / 2


# --- friction along the pipe (SimParams.axial_drag) -------------------------------------------

def test_dragged_contact_without_axial_slip_is_eqs_4_to_11():
    p = vec(mu_r=0.4)
    x, y = 0.8 * (CLEAR + 2e-4), -0.6 * (CLEAR + 2e-4)
    for w1 in (10.0, -3.0, 0.0):
        plain = wall_contact_at(x, y, 0.3, -0.2, w1, CLEAR, p)
        dragged = wall_contact_dragged(x, y, 0.3, -0.2, w1, 0.0, CLEAR, p)
        assert dragged[:6] == pytest.approx(plain, rel=1e-12, abs=1e-9)
        assert dragged[6] == 0.0


@pytest.mark.parametrize("vz", [0.05, -0.3, 2.0])
def test_dragged_contact_splits_one_coulomb_force_along_the_slip(vz):
    """|(F_t, F_z)| = mu_r g9(s / chi) F_n with s the whole slip speed, F_z against vz,
    F_t along v_r; pure axial sliding puts it all into drag."""
    p = vec(mu_r=0.3)
    y = -(CLEAR + 1e-3)                                    # on the low side, psi = -pi / 2
    sliding = wall_contact_dragged(0.0, y, 0.0, 0.0, 0.0, vz, CLEAR, p)
    f_n = sliding[3]
    assert f_n == pytest.approx(1e8 * 1e-3, rel=REL)
    assert sliding[4] == 0.0 and sliding[2] == 0.0        # no torque without rotation
    assert sliding[6] == pytest.approx(-math.copysign(0.3 * g9(abs(vz) / 0.5) * f_n, vz),
                                       rel=REL)
    w1 = 4.0                                              # v_r = r w1 beside the axial slip
    v_r = R_PIPE * w1
    both = wall_contact_dragged(0.0, y, 0.0, 0.0, w1, vz, CLEAR, p)
    slip = math.hypot(v_r, vz)
    total = 0.3 * g9(slip / 0.5) * f_n
    assert math.hypot(both[4], both[6]) == pytest.approx(total, rel=REL)
    assert both[4] / total == pytest.approx(v_r / slip, rel=REL)
    assert both[6] / total == pytest.approx(-vz / slip, rel=REL)
    assert both[2] == pytest.approx(both[4] * R_PIPE, rel=REL)


@pytest.mark.parametrize("beta", [0.0, 0.3 * CLEAR, 0.999 * CLEAR])
@pytest.mark.parametrize("psi", [0.0, 1.0, -2.5])
def test_no_force_inside_clearance(beta, psi):
    p = vec(mu_r=0.6)
    x, y = beta * math.cos(psi), beta * math.sin(psi)
    out = wall_contact(x, y, 3.0, -2.0, 10.0, p)
    assert out[:5] == (0.0, 0.0, 0.0, 0.0, 0.0)
    assert out[5] == pytest.approx(beta - CLEAR, abs=1e-15)


@pytest.mark.parametrize("x, y", [(CLEAR, 0.0), (0.0, -CLEAR), (-CLEAR, 0.0)])
def test_no_force_touching_the_wall(x, y):
    out = wall_contact(x, y, 3.0, -2.0, 10.0, vec(mu_r=0.6))     # delta = 0: lambda = 0 (Eq. 5)
    assert out == (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


PSIS = [k * math.pi / 4 for k in range(-3, 5)]     # both axes and all four quadrants


@pytest.mark.parametrize("steepness", ["divide", "multiply"])
@pytest.mark.parametrize("psi", PSIS)
def test_contact_forces_eqs_6_to_11(psi, steepness):
    kp, cp, mu, chi = 1e8, 5e3, 0.3, 0.5
    p = vec(k_p=kp, c_p=cp, mu_r=mu, chi=chi, friction_steepness=steepness)
    delta, vx, vy, w1 = 1.2e-3, 0.05, -0.03, 4.0
    c, s = math.cos(psi), math.sin(psi)
    x, y = (CLEAR + delta) * c, (CLEAR + delta) * s
    f1x, f1y, t1, f_n, f_t, pen = wall_contact(x, y, vx, vy, w1, p)
    v_n = vx * c + vy * s                                   # Eq. 7
    v_r = -vx * s + vy * c + 0.127 / 2 * w1                 # Eq. 8
    fn_exp = kp * delta + cp * v_n                          # Eq. 6
    u = v_r / chi if steepness == "divide" else v_r * chi   # Eq. 9 and its other reading
    ft_exp = mu * g9(u) * fn_exp
    assert pen == pytest.approx(delta, rel=1e-9)
    assert f_n == pytest.approx(fn_exp, rel=REL)
    assert f_t == pytest.approx(ft_exp, rel=REL)
    assert f1x == pytest.approx(-fn_exp * c + ft_exp * s, rel=REL, abs=1e-9)       # Eq. 10
    assert f1y == pytest.approx(-fn_exp * s - ft_exp * c, rel=REL, abs=1e-9)
    assert t1 == pytest.approx(ft_exp * 0.127 / 2, rel=REL)                        # Eq. 11
    # Geometry of Fig. 4: the normal force points from the wall to the borehole centre (along
    # -e_r) and friction acts along -e_t, e_t = (-sin psi, cos psi) the direction of psi.
    assert f1x * c + f1y * s == pytest.approx(-fn_exp, rel=REL)
    assert -f1x * s + f1y * c == pytest.approx(-ft_exp, rel=REL, abs=1e-9)


def test_contact_on_axes_by_hand():
    p = vec(k_p=1e8, c_p=0.0, mu_r=0.5)
    delta = 1e-3
    # Pipe pressed into the wall on +x, turning forward: friction drags it toward -y.
    f1x, f1y, t1, f_n, f_t, _ = wall_contact(CLEAR + delta, 0.0, 0.0, 0.0, 10.0, p)
    fn = 1e8 * delta
    ft = 0.5 * g9(R_PIPE * 10.0 / 0.5) * fn
    assert (f1x, f1y) == (pytest.approx(-fn, rel=REL), pytest.approx(-ft, rel=REL))
    # On -y (the bottom of the hole) the wall pushes up; the tangent at psi = -pi/2 is
    # e_t = (1, 0), so friction of a forward-turning pipe pushes it toward -x.
    f1x, f1y, _, _, _, _ = wall_contact(0.0, -(CLEAR + delta), 0.0, 0.0, 10.0, p)
    assert (f1x, f1y) == (pytest.approx(-ft, rel=REL), pytest.approx(fn, rel=REL))


@pytest.mark.parametrize("psi", PSIS)
def test_normal_force_clamped_when_leaving_wall_fast(psi):
    p = vec(k_p=1e8, c_p=5e3, mu_r=0.6)
    delta = 1e-5                                   # k_p delta = 1000 N
    c, s = math.cos(psi), math.sin(psi)
    x, y = (CLEAR + delta) * c, (CLEAR + delta) * s
    out = wall_contact(x, y, -1.0 * c, -1.0 * s, 10.0, p)     # v_n = -1 m/s: c_p v_n = -5000 N
    assert out[:5] == (0.0, 0.0, 0.0, 0.0, 0.0)
    assert out[5] == pytest.approx(delta, rel=1e-6)
    slow = wall_contact(x, y, -0.1 * c, -0.1 * s, 10.0, p)    # v_n = -0.1 m/s: 1000 - 500 N
    assert slow[3] == pytest.approx(500.0, rel=1e-6)


@pytest.mark.parametrize("psi", [0.3, 2.0, -1.2, -2.9])
@pytest.mark.parametrize("vt, w1", [(0.0, 5.0), (0.0, -5.0), (0.4, 0.0), (-0.4, 0.0),
                                    (0.5, -3.0), (-0.1, 1.0)])
def test_friction_opposes_slip(psi, vt, w1):
    p = vec(mu_r=0.3, c_p=0.0)
    c, s = math.cos(psi), math.sin(psi)
    x, y = (CLEAR + 1e-3) * c, (CLEAR + 1e-3) * s
    vx, vy = -vt * s, vt * c                          # tangential velocity vt along e_t
    f1x, f1y, t1, f_n, f_t, _ = wall_contact(x, y, vx, vy, w1, p)
    v_r = vt + R_PIPE * w1                            # Eq. 8
    assert f_n > 0 and math.copysign(1.0, f_t) == math.copysign(1.0, v_r)
    force_along_slip = -f1x * s + f1y * c             # tangential component on the pipe
    assert force_along_slip * v_r < 0
    # Power of the contact loads on the pipe: F.v - T1 w1 = -F_t v_r < 0 (Eq. 2 has -T1).
    power = f1x * vx + f1y * vy - t1 * w1
    assert power == pytest.approx(-f_t * v_r, rel=1e-9)
    assert power < 0


def test_pure_rolling_has_no_friction():
    p = vec(mu_r=0.6)
    f1x, f1y, t1, f_n, f_t, _ = wall_contact(0.0, CLEAR + 1e-3, R_PIPE * 6.0, 0.0, 6.0, p)
    # psi = pi/2: e_t = (-1, 0), so vx = +r w1 is a tangential velocity of -r w1: v_r = 0.
    assert f_t == 0.0 and t1 == 0.0 and f_n > 0


@pytest.mark.parametrize("v_r", [-3.0, -0.5, -0.01, 0.0, 1e-4, 0.2, 0.5, 2.0, 40.0])
@pytest.mark.parametrize("chi", [0.5, 2.0])
def test_regularized_friction_both_readings(v_r, chi):
    p_div = vec(chi=chi, friction_steepness="divide")
    p_mul = vec(chi=chi, friction_steepness="multiply")
    assert p_div[L.P_FSCALE] == pytest.approx(1.0 / chi)
    assert p_mul[L.P_FSCALE] == pytest.approx(chi)
    assert regularized_friction(v_r, p_div[L.P_FSCALE]) == pytest.approx(g9(v_r / chi), abs=1e-15)
    assert regularized_friction(v_r, p_mul[L.P_FSCALE]) == pytest.approx(g9(v_r * chi), abs=1e-15)


def test_regularized_friction_shape():
    # Fig. 5: odd, zero at rest, tends to 1 for large slip, peaks above 1 near u = 1.
    us = np.linspace(0.01, 50.0, 2000)
    vals = np.array([regularized_friction(u, 1.0) for u in us])
    assert regularized_friction(0.0, 1.0) == 0.0
    assert regularized_friction(-1.3, 1.0) == pytest.approx(-regularized_friction(1.3, 1.0))
    assert vals[-1] == pytest.approx(1.0, abs=0.03) and vals.max() > 1.0


# --- bit-rock cutting, Eqs. 14-16 and the modes of Sec. 3.2 ---------------------------------

CUT = dict(epsilon=50e6, sigma=70e6, zeta=0.7, ell=4e-3, gamma=0.8, mu_cd=0.5, D_z=1e-6,
           D_v=1e-6)


def rock(d):
    """(Wc, Tc, Wf_max, Tf_max) from Eqs. 15-16 with a = D_b / 2."""
    a = 0.216 / 2
    wc = CUT["epsilon"] * a * CUT["zeta"] * d
    tc = 0.5 * CUT["epsilon"] * a ** 2 * d
    wf = a * CUT["ell"] * CUT["sigma"]
    tf = 0.5 * CUT["mu_cd"] * a ** 2 * CUT["gamma"] * CUT["ell"] * CUT["sigma"]
    return wc, tc, wf, tf


def check(out, w_b, t_b, mode, hold_rot, hold_ax):
    assert out[0] == pytest.approx(w_b, rel=REL, abs=1e-9)
    assert out[1] == pytest.approx(t_b, rel=REL, abs=1e-9)
    assert (out[2], bool(out[3]), bool(out[4])) == (mode, hold_rot, hold_ax)


D = 2e-3


@pytest.mark.parametrize("w2, vz2, f_app, t_app", [(0.0, 0.0, 1e5, 5e3), (5.0, 1e-3, 0.0, 0.0),
                                                   (0.0, -1e-3, -1e4, -3e3)])
def test_mode4_bounce_no_load(w2, vz2, f_app, t_app):
    check(cutting_bit(-1e-5, w2, vz2, f_app, t_app, vec(**CUT)), 0.0, 0.0, 4, False, False)


@pytest.mark.parametrize("d", [0.0, D])
def test_mode1_normal_cutting(d):
    wc, tc, wf, tf = rock(d)
    check(cutting_bit(d, 5.0, 4e-3, 123.0, 456.0, vec(**CUT)), wc + wf, tc + tf, 1, False, False)


def test_mode2_retracting_no_wear_flat():
    wc, tc, _, _ = rock(D)
    check(cutting_bit(D, 5.0, -4e-3, 1e5, 0.0, vec(**CUT)), wc, tc, 2, False, False)


@pytest.mark.parametrize("vz2", [0.0, 0.9e-6, -0.9e-6])
@pytest.mark.parametrize("share", [-0.5, 0.0, 0.4, 1.0, 3.0])
def test_mode3_no_progression(vz2, share):
    wc, tc, wf, tf = rock(D)
    f_app = wc + share * wf
    frac = min(max(share, 0.0), 1.0)              # Wf = clamp(F_app - Wc, 0, Wf_max)
    held = 0.0 < share < 1.0                      # held axially only while not saturated
    out = cutting_bit(D, 5.0, vz2, f_app, 0.0, vec(**CUT))
    check(out, wc + frac * wf, tc + frac * tf, 3, False, held)


@pytest.mark.parametrize("w2", [0.0, 0.5e-6, 1e-6, -1e-3])
@pytest.mark.parametrize("vz2, share, axial_tf", [(4e-3, 0.0, 1.0), (-4e-3, 0.0, 0.0),
                                                  (0.0, 0.4, 0.4)])
@pytest.mark.parametrize("torque_share", [-0.5, 0.0, 0.7, 1.0])
def test_mode5_stick(w2, vz2, share, axial_tf, torque_share):
    wc, tc, wf, tf = rock(D)
    limit = tc + axial_tf * tf                    # Tc + Tf of the axial mode
    t_app = torque_share * limit
    out = cutting_bit(D, w2, vz2, wc + share * wf, t_app, vec(**CUT))
    w_b = wc + wf * (1.0 if vz2 > 0 else share)
    check(out, w_b, t_app, 5, True, vz2 == 0.0)


@pytest.mark.parametrize("w2, t_scale", [(0.0, 1.001), (1e-3, 0.5), (2e-6, 0.0)])
def test_no_stick_above_threshold_or_moving(w2, t_scale):
    wc, tc, wf, tf = rock(D)
    out = cutting_bit(D, w2, 4e-3, 0.0, t_scale * (tc + tf), vec(**CUT))
    check(out, wc + wf, tc + tf, 1, False, False)


# --- Eq. 19 switch-model dry friction ---------------------------------------------------------

SW = dict(mu_sd=0.7, mu_cd=0.55, D_v=1e-6, gamma_b=1.3, v_f=2.0)
A = 0.216 / 2
W0 = 75e3
T_SB = SW["mu_sd"] * A * W0


@pytest.mark.parametrize("w2", [0.0, 0.9e-6, -0.9e-6])
@pytest.mark.parametrize("t_eb", [0.0, 0.3 * T_SB, -0.99 * T_SB, T_SB])
def test_eq19_stick_band(w2, t_eb):
    t_b, mode, hold = switch_friction_bit(w2, t_eb, W0, vec(**SW))
    assert t_b == pytest.approx(t_eb, rel=REL) and mode == 5 and hold


@pytest.mark.parametrize("w2", [0.0, 0.5e-6])
@pytest.mark.parametrize("t_eb", [1.01 * T_SB, -1.5 * T_SB, 10 * T_SB])
def test_eq19_breakaway(w2, t_eb):
    t_b, mode, hold = switch_friction_bit(w2, t_eb, W0, vec(**SW))
    assert t_b == pytest.approx(math.copysign(T_SB, t_eb), rel=REL) and not hold and mode != 5


@pytest.mark.parametrize("w2", [2e-6, -2e-6, 0.3, -0.3, 3.0, -7.0, 40.0])
@pytest.mark.parametrize("t_eb", [0.0, 2 * T_SB, -T_SB])
def test_eq19_dynamic(w2, t_eb):
    t_b, mode, hold = switch_friction_bit(w2, t_eb, W0, vec(**SW))
    mu = SW["mu_cd"] + (SW["mu_sd"] - SW["mu_cd"]) * math.exp(-SW["gamma_b"] / SW["v_f"] * abs(w2))
    assert t_b == pytest.approx(A * W0 * mu * math.copysign(1.0, w2), rel=REL)
    assert not hold and mode != 5


def test_eq19_dynamic_limits():
    p = vec(**SW)
    assert switch_friction_bit(1.0001e-6, 0.0, W0, p)[0] == pytest.approx(T_SB, rel=1e-6)
    assert switch_friction_bit(100.0, 0.0, W0, p)[0] == pytest.approx(SW["mu_cd"] * A * W0,
                                                                      rel=1e-12)
