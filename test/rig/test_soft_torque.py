"""SoftTorque in closed loop with the model (no ROS): stick-slip of Fig. 10a damped out."""

import math

import numpy as np
import pytest

from drill_sim_ros.analysis.metrics import stick_slip_severity
from drill_sim_ros.model import Simulator
from drill_sim_ros.rig.commands import CommandGate, Setpoint
from drill_sim_ros.rig.settings import RigSettings
from drill_sim_ros.rig.soft_torque import SoftTorqueController, characteristic_impedance
from drill_sim_ros.scenarios import load_scenario

PERIOD = 0.01            # s: the node publishes surface/torque at 100 Hz


def closed_loop(controller, duration=120.0, name="fig10a"):
    """Bit speed and stick time over the second half, the rig's rate limits in the loop."""
    p = load_scenario(name).params
    sim = Simulator(p)
    gate = CommandGate(RigSettings(), Setpoint(p.theta, p.v0, p.w0))
    steps = round(PERIOD / p.dt)
    speeds, stick = [], 0.0
    while sim.time < duration:
        s = sim.latest()
        if controller is not None:
            cmd = controller.command(p.theta, s["surface_torque"], s["t"])
            gate.offer_top_drive(cmd, p.v0, None)
        point = gate.ramp(PERIOD)
        sim.set_inputs(theta=point.theta)
        assert sim.advance(steps).ok
        stats = sim.read_stats()
        if sim.time > duration / 2:
            speeds.append(sim.latest()["phi2_dot"])
            stick += stats.stick_time
    return np.array(speeds), stick / (duration / 2)


def test_the_tuning_rule_gives_the_pipe_impedance():
    assert characteristic_impedance(77e9, 8e3, 0.127, 0.108) == pytest.approx(302.4, abs=0.5)
    assert math.sqrt(469 * 180.5) == pytest.approx(291, abs=1)


@pytest.mark.slow
def test_soft_torque_removes_the_stick_slip_of_fig10a():
    off_speed, off_stick = closed_loop(None)
    on_speed, on_stick = closed_loop(SoftTorqueController(impedance=302.0, cutoff_hz=0.05))
    ssi_off, ssi_on = stick_slip_severity(off_speed), stick_slip_severity(on_speed)
    assert ssi_off > 0.9 and off_stick > 0.05             # strong stick-slip without it
    assert ssi_on < 0.5 * ssi_off                          # the target: -50 %
    assert on_stick < 0.01
    assert np.mean(on_speed) == pytest.approx(5.92, rel=0.05)   # at the same set point


def test_filter_passes_oscillation_and_blocks_the_mean():
    c = SoftTorqueController(impedance=100.0, cutoff_hz=0.05)
    t = np.arange(0, 200, 0.01)
    torque = 3000 + 500 * np.sin(2 * np.pi * 0.25 * t)          # mean + stick-slip band
    cmds = np.array([c.command(6.0, q, ti) for q, ti in zip(torque, t)])
    late = cmds[len(t) // 2:]
    assert np.mean(late) == pytest.approx(6.0, abs=0.05)          # the mean torque is gone
    assert np.ptp(late) == pytest.approx(2 * 500 / 100.0, rel=0.05)  # 0.25 Hz passes


@pytest.mark.parametrize("kwargs", [{"impedance": 0.0}, {"impedance": math.nan},
                                    {"cutoff_hz": -1.0}])
def test_bad_tuning_is_refused(kwargs):
    with pytest.raises(ValueError):
        SoftTorqueController(**kwargs)
