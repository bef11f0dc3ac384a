"""The controllers without ROS: each law against its formula, the safe-state rule, and the
closed loop with the model (single rig and ensemble)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drill_sim_ros.model import Simulator
from drill_sim_ros.rig.closed_loop import ControlLoop, run_closed_loop, run_ensemble_closed_loop
from drill_sim_ros.rig.controllers import (CONTROLLER_LAWS, HighPass, make_controller,
                                           pipe_impedance, retuned, stick_slip_frequency,
                                           torsional_frequency)
from drill_sim_ros.scenarios import load_scenario

FIG10A = load_scenario("fig10a").params
PI_DRIVE = FIG10A.replace(top_drive="pi")
Z = pipe_impedance(FIG10A)        # I_0 sqrt(G rho) of Table 1's pipe, N m s/rad


def sample(**values: float) -> dict[str, float]:
    base = {"surface_torque": 0.0, "motor_torque": 0.0, "top_drive_speed": 0.0}
    return {**base, **values}


def test_tuning_rules_read_the_rig():
    assert Z == pytest.approx(302.4, abs=0.1)
    assert torsional_frequency(FIG10A) == pytest.approx(math.sqrt(469 / 180.5) / (2 * math.pi))
    two_disk = load_scenario("fig12d").params        # k_t 938, J1 97.5, J2 83 (Table 2)
    k, j1, j2 = two_disk.k_t, two_disk.J1, two_disk.J2
    w2 = np.linalg.eigvals(np.array([[2 * k / j1, -k / j1], [-k / j2, k / j2]])).min()
    assert torsional_frequency(two_disk) == pytest.approx(math.sqrt(w2) / (2 * math.pi))


def test_stiff_pi_sets_simulator4ndof_gains_and_passes_the_target():
    c = make_controller("stiff_pi", PI_DRIVE)
    assert c.drive_params() == pytest.approx({"td_kp": 50 * Z, "td_ki": 5 * 2900.0}, rel=1e-3)
    assert c.command(6.0, sample(surface_torque=5e3), 1.0) == 6.0
    assert make_controller("stiff_pi", FIG10A).drive_params() == {}     # the ideal drive


def test_torque_feedback_is_the_backward_euler_high_pass_over_z():
    c = make_controller("soft_torque", FIG10A, cutoff_hz=0.1, impedance=200.0)
    assert c.form == "torque_feedback" and c.drive_params() == {}
    rng = np.random.default_rng(1)
    t = np.cumsum(rng.uniform(0.005, 0.02, 400))            # uneven sample times
    torque = 3000 + 200 * rng.standard_normal(t.size)
    filtered, expected = 0.0, []
    for i in range(t.size):
        if i:
            dt = t[i] - t[i - 1]
            a = 1 / (1 + 2 * math.pi * 0.1 * dt)
            filtered = a * (filtered + torque[i] - torque[i - 1])
        expected.append(6.0 - filtered / 200.0)
    got = [c.command(6.0, sample(surface_torque=q), ti) for q, ti in zip(torque, t)]
    assert got == pytest.approx(expected, abs=1e-12)


def test_torque_feedback_passes_the_oscillation_and_blocks_the_mean():
    c = make_controller("soft_torque", FIG10A, impedance=100.0)
    t = np.arange(0, 200, 0.01)
    torque = 3000 + 500 * np.sin(2 * np.pi * 0.25 * t)
    late = np.array([c.command(6.0, sample(surface_torque=q), ti)
                     for q, ti in zip(torque, t)])[t.size // 2:]
    assert np.mean(late) == pytest.approx(6.0, abs=0.05)
    assert np.ptp(late) == pytest.approx(2 * 500 / 100.0, rel=0.05)


def test_soft_speed_makes_the_drive_a_damper_at_the_tuning_frequency():
    c = make_controller("soft_torque", PI_DRIVE, tuning_hz=0.24)
    assert c.form == "soft_speed"
    kp, ki = c.drive_params()["td_kp"], c.drive_params()["td_ki"]
    w = 2 * math.pi * 0.24
    impedance = kp + 1j * (w * PI_DRIVE.J_td - ki / w)   # Kp + Ki / (j w) + j w J_td
    assert impedance.real == pytest.approx(4 * Z, rel=1e-3)
    assert abs(impedance.imag) < 1e-9 * abs(impedance.real)
    assert c.command(6.0, sample(motor_torque=9e3), 1.0) == 6.0
    default = make_controller("soft_torque", PI_DRIVE)
    assert default.tuning_hz == pytest.approx(torsional_frequency(PI_DRIVE))


def test_ztorque_estimates_the_pipe_torque_and_matches_z():
    c = make_controller("ztorque", PI_DRIVE, lowpass_hz=0.0)
    assert c.drive_params() == pytest.approx({"td_kp": 50 * Z, "td_ki": 5 * 2900.0}, rel=1e-3)
    dt, f = 0.001, 0.25
    t = np.arange(0, 100, dt)
    speed = 6 + 0.5 * np.sin(2 * np.pi * f * t)
    pipe = 3000 + 400 * np.sin(2 * np.pi * f * t + 1.0)
    accel = np.gradient(speed, dt)
    motor = pipe + PI_DRIVE.J_td * accel                  # J_td omega_dot = T_m - T_pipe
    high = HighPass(0.05)
    for i in range(t.size):
        got = c.command(6.0, sample(motor_torque=motor[i], top_drive_speed=speed[i]), t[i])
        if i > 10:
            assert c.pipe_torque == pytest.approx(pipe[i], abs=25.0)   # 0.2 % of J omega_dot
        expected = 6.0 - high.update(c.pipe_torque, dt if i else 0.0) / Z
        assert got == pytest.approx(expected, abs=1e-9)
    assert make_controller("ztorque", FIG10A).inertia == 0.0    # the ideal drive's torque


def test_ztorque_tuning_factor_scales_the_correction():
    full, half = (make_controller("ztorque", PI_DRIVE, tuning_factor=a) for a in (1.0, 0.5))
    for i in range(200):
        s = sample(motor_torque=3000 + 500 * math.sin(0.3 * i), top_drive_speed=6 + 0.01 * i)
        a, b = full.command(6.0, s, 0.01 * i), half.command(6.0, s, 0.01 * i)
        assert 6.0 - b == pytest.approx(0.5 * (6.0 - a), rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("law", CONTROLLER_LAWS)
def test_a_target_of_zero_is_exactly_zero_and_commands_are_clamped(law):
    c = make_controller(law, PI_DRIVE, min_speed=1.0, max_speed=8.0)
    for i in range(50):                 # a torque history that would push the speed up
        c.command(6.0, sample(surface_torque=-1e4 * i, motor_torque=-1e4 * i,
                              top_drive_speed=6.0), 0.01 * i)
    assert c.command(0.0, sample(surface_torque=-5e5, motor_torque=-5e5), 0.5) == 0.0
    assert c.command(0.0, sample(surface_torque=-6e5, motor_torque=-6e5), 0.51) == 0.0
    assert c.command(20.0, sample(), 0.52) == 8.0
    assert c.command(0.5, sample(), 0.53) == 1.0


@pytest.mark.parametrize(("law", "settings", "words"), [
    ("bogus", {}, "unknown controller law"),
    ("ztorque", {"impedance": math.nan}, "impedance"),
    ("soft_torque", {"cutoff_hz": 0.0}, "cutoff_hz"),
    ("stiff_pi", {"cutoff_hz": 0.1}, "no setting"),
    ("none", {"min_speed": 5.0, "max_speed": 1.0}, "min_speed is above max_speed"),
    ("soft_torque", {"form": "soft_speed"}, "ideal drive"),
])
def test_bad_settings_are_refused_with_a_reason(law, settings, words):
    with pytest.raises(ValueError, match=words):
        make_controller(law, FIG10A, **settings)


def test_retuned_keeps_law_and_rig():
    c = retuned(make_controller("ztorque", PI_DRIVE), tuning_factor=0.25)
    assert c.law == "ztorque" and c.settings.tuning_factor == 0.25 and c.pi_drive


def test_stick_slip_frequency_from_crossings():
    t = np.arange(0, 60, 0.01)
    assert stick_slip_frequency(t, 3000 + 900 * np.sin(2 * np.pi * 0.24 * t) + 50 * np.sin(
        2 * np.pi * 7 * t)) == pytest.approx(0.24, rel=0.01)
    assert math.isnan(stick_slip_frequency(t[:100], np.sin(t[:100])))


def test_the_loop_applies_the_drive_tuning_and_the_gate():
    sim = Simulator(PI_DRIVE)
    loop = ControlLoop(sim, make_controller("soft_torque", PI_DRIVE, tuning_hz=0.24), 20.0)
    assert sim.params.td_kp == pytest.approx(4 * Z, rel=1e-3)
    assert loop.update() == pytest.approx(5.92 + 5.0 * 0.01)   # 5 rad/s^2 ramp of the rig
    assert loop.last_command == 20.0


def test_ensemble_loop_equals_the_single_loop():
    params = [FIG10A, PI_DRIVE]
    laws = ["soft_torque", "ztorque"]
    together = run_ensemble_closed_loop(
        params, [make_controller(law, p) for law, p in zip(laws, params)], 4.0, settle=1.0)
    for p, law, metrics in zip(params, laws, together):
        assert run_closed_loop(p, law, 4.0, settle=1.0).metrics == metrics


def test_fig10a_stick_slip_damped_by_soft_torque_and_ztorque_not_by_stiff_pi():
    """30 s from the steady start, the last 15 s measured (docs/driller_console.md has the
    longer runs)."""
    cases = [(FIG10A, "none"), (FIG10A, "soft_torque"), (PI_DRIVE, "stiff_pi"),
             (PI_DRIVE, "soft_torque"), (PI_DRIVE, "ztorque")]
    ideal, soft, stiff, soft_pi, ztorque = run_ensemble_closed_loop(
        [p for p, _ in cases], [make_controller(law, p) for p, law in cases], 30.0)
    for m in (ideal, stiff):
        assert m.ssi > 1.0 and m.stick_fraction > 0.1        # strong stick-slip
    for m in (soft, ztorque):
        assert m.ssi < 0.2 and m.stick_fraction == 0.0
        assert m.mean_rop > ideal.mean_rop                   # no time lost sticking
    assert ztorque.peak_motor_torque < 0.7 * stiff.peak_motor_torque
    assert soft_pi.stick_fraction == 0.0 and soft_pi.ssi < 0.8 * stiff.ssi
