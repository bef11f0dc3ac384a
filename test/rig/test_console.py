"""The driller's console logic without a terminal."""

import math

import pytest

from drill_sim_ros.rig.console import RPM, Console, ConsoleSettings


def connected(**settings) -> Console:
    c = Console(ConsoleSettings(**settings))
    r = c.readings
    r.top_drive, r.block_velocity, r.applied_w0 = 6.0, 0.006, 45e3
    assert c.adopt()
    return c


def test_nothing_is_commanded_before_the_rig_is_heard():
    c = Console(ConsoleSettings())
    assert not c.adopt() and c.targets is None
    assert c.press("w") and c.targets is None


def test_keys_step_speed_and_wob_within_limits():
    c = connected(speed_step_rpm=10.0, wob_step_kn=5.0, max_speed_rpm=80.0, max_wob_kn=50.0)
    c.press("w")
    assert c.targets.theta == pytest.approx(6.0 + 10 * RPM)
    for _ in range(10):
        c.press("w")
    assert c.targets.theta == pytest.approx(80 * RPM)
    c.press("d")
    c.press("d")
    assert c.targets.w0 == 50e3
    for _ in range(20):
        c.press("a")
        c.press("s")
    assert c.targets.w0 == 0.0 and c.targets.theta == 0.0


def test_hoist_lower_hold_and_safe_stop():
    c = connected(drill_velocity=0.01, hoist_velocity=0.2)
    c.press("r")
    assert c.targets.v0 == -0.2
    c.press("f")
    assert c.targets.v0 == 0.01
    c.press("h")
    assert c.targets.v0 == 0.0
    c.press(" ")
    assert (c.targets.theta, c.targets.w0, c.targets.v0) == (0.0, 0.0, 0.0)
    assert "SAFE STOP" in c.last_action


def test_quit_sends_the_safe_stop_even_before_connecting():
    c = Console(ConsoleSettings())
    assert c.press("q") is False
    assert (c.targets.theta, c.targets.w0, c.targets.v0) == (0.0, 0.0, 0.0)


def test_ssi_and_rop_from_the_readings():
    c = connected()
    for i in range(200):
        t = i * 0.1
        c.readings.add_bit_speed(t, 6.0 + 3.0 * math.sin(t), window=20.0)
        c.readings.add_depth(t, 0.006 * t)
    assert c.readings.ssi() == pytest.approx(0.5, abs=0.02)
    assert c.readings.rop() == pytest.approx(0.006)
