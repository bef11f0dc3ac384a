"""Command gate: limits, staleness, ramps and the watchdog, without ROS."""

import math

import pytest

from drill_sim_ros.rig.commands import CommandGate, Setpoint
from drill_sim_ros.rig.settings import RigSettings

START = Setpoint(5.0, 0.006, 45e3)


def gate(**settings) -> CommandGate:
    return CommandGate(RigSettings(**settings), START)


@pytest.mark.parametrize("theta, v0, field", [
    (math.nan, 0.0, "top-drive speed"), (math.inf, 0.0, "top-drive speed"),
    (31.0, 0.0, "top-drive speed"), (-1.0, 0.0, "top-drive speed"),
    (5.0, 0.2, "block velocity"), (5.0, math.nan, "block velocity")])
def test_out_of_range_or_non_finite_speed_commands_are_refused(theta, v0, field):
    g = gate()
    rejection = g.offer_top_drive(theta, v0, stamp_age=0.01)
    assert rejection is not None and field in rejection.field
    assert g.target == START and sum(g.rejected.values()) == 1


@pytest.mark.parametrize("w0", [-1.0, 250e3, math.nan])
def test_bad_wob_is_refused(w0):
    g = gate()
    assert "weight on bit" in str(g.offer_wob(w0, None))
    assert g.target.w0 == START.w0


def test_stale_stamps_are_refused_and_unstamped_accepted():
    g = gate(command_timeout=0.5)
    assert "older than command_timeout" in str(g.offer_top_drive(6.0, 0.0, stamp_age=0.8))
    assert g.offer_top_drive(6.0, 0.0, stamp_age=None) is None
    assert gate(command_timeout=0.0).offer_top_drive(6.0, 0.0, stamp_age=99.0) is None


def test_a_speed_step_becomes_a_ramp_at_the_rate_limits():
    g = gate(limits_max_speed_rate=2.0, limits_max_wob_rate=10e3)
    g.offer_top_drive(10.0, 0.01, None)
    g.offer_wob(55e3, None)
    p = g.ramp(1.0)
    assert p == Setpoint(7.0, 0.01, 55e3)          # +2 rad/s, block at once, +10 kN
    assert g.ramping
    g.offer_top_drive(10.0, 0.01, None)
    assert g.ramp(1.0).theta == 9.0 and g.ramp(0.25).theta == 9.5
    assert g.ramp(10.0).theta == 10.0 and not g.ramping


def test_watchdog_arms_on_the_first_command_and_trips_to_the_safe_state():
    g = gate(command_timeout=1.0)
    assert not g.check_watchdog(100.0)             # nothing commanded yet: not armed
    g.offer_top_drive(8.0, 0.01, None)
    g.mark_valid(100.0)
    assert not g.check_watchdog(100.9)
    assert g.check_watchdog(101.1)
    assert g.target == Setpoint(0.0, 0.0, 0.0) and g.watchdog_trips == 1
    assert not g.check_watchdog(105.0)             # trips once
    g.offer_top_drive(8.0, 0.01, None)
    g.mark_valid(105.0)
    assert not g.watchdog_tripped


def test_min_above_max_limits_are_refused():
    with pytest.raises(ValueError, match="min_top_drive_speed"):
        RigSettings(limits_min_top_drive_speed=10.0, limits_max_top_drive_speed=5.0)
