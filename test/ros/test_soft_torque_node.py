"""The SoftTorque node against sim_node: recordings with it off and on, measured by
drill-sim analyze (the issue's demonstration, on Fig. 10a: Case III at 5.92 rad/s)."""

from __future__ import annotations

import pytest
from rclpy.parameter import Parameter
from std_srvs.srv import SetBool

from drill_sim_ros.analysis.report import analyze
from drill_sim_ros.ros.soft_torque_node import SoftTorqueNode

DURATION = 80.0           # s of simulated time per recording
RTF = 4.0


def record_with_controller(make_rig, tmp_path, enabled: bool):
    path = tmp_path / f"fig10a_soft_torque_{'on' if enabled else 'off'}.mcap"
    rig = make_rig(scenario="fig10a", real_time_factor=RTF,
                   **{"record.enabled": True, "record.path": str(path)})
    controller = SoftTorqueNode(context=rig.node.context, parameter_overrides=[
        Parameter("enabled", value=enabled), Parameter("target_speed", value=5.92)])
    rig.executor.add_node(controller)
    assert rig.spin_until(lambda: rig.node.sim_time >= DURATION, timeout=DURATION / RTF * 3)
    rig.node.close()
    rig.executor.remove_node(controller)
    controller.destroy_node()
    return analyze(path, tmp_path / f"{path.stem}_analysis", window=20.0, progress=False)


@pytest.mark.slow
def test_soft_torque_halves_the_ssi_of_fig10a_measured_by_analyze(make_rig, tmp_path):
    off = record_with_controller(make_rig, tmp_path, enabled=False)
    on = record_with_controller(make_rig, tmp_path, enabled=True)
    print("off:", off.text(), "\non:", on.text())
    late_off, late_on = off.ssi_windows[-2:, 1], on.ssi_windows[-2:, 1]
    assert late_off.min() > 0.9                       # strong stick-slip without it
    assert late_on.max() < 0.5 * late_off.min()       # SSI down by more than 50 %
    assert on.metrics["stick_fraction"] < 0.02        # and (almost) never stuck
    assert off.metrics["stick_fraction"] > 0.05
    assert on.metrics["mean_rop"] == pytest.approx(off.metrics["mean_rop"], rel=0.05)


def test_enable_service_switches_the_damping(make_rig):
    rig = make_rig(scenario="fig10a", real_time_factor=2.0)
    controller = SoftTorqueNode(context=rig.node.context)
    rig.executor.add_node(controller)
    client = rig.probe.create_client(SetBool, "/soft_torque/enable")
    assert client.wait_for_service(timeout_sec=5.0)
    future = client.call_async(SetBool.Request(data=False))
    assert rig.spin_until(future.done)
    assert future.result().success and controller.settings.enabled is False
    assert rig.spin_until(lambda: controller.target_speed is not None, timeout=10)
    assert controller.target_speed == pytest.approx(5.92)   # adopted from the rig
    bad = controller.set_parameters([Parameter("impedance", value=-1.0)])
    assert not bad[0].successful and "impedance" in bad[0].reason
    rig.executor.remove_node(controller)
    controller.destroy_node()
