"""sim_node: the virtual rig on ROS 2, stepped in real time from a steady-clock timer.

    ros2 run drill_sim_ros sim_node --ros-args --params-file config/sim_node.yaml

Every stamp is simulated time: t_sim = 0 is the node's start on its ROS clock, so at a
real-time factor of 1 stamps track the wall clock; resets do not rewind it. Topics, QoS and
services are documented in msg_docs/.
"""

from __future__ import annotations

import dataclasses
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistStamped, WrenchStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_srvs.srv import SetBool, Trigger

from ..model import SimParams, Simulator
from ..rig.commands import CommandGate, Rejection, Setpoint
from ..rig.flags import FlagTracker
from ..rig.pacing import Pacer
from ..scenarios import ScenarioError, load_scenario
from .diagnostics import RateWindow, diagnostics_message
from .env import run_node
from .messages import COMMAND_QOS, RigPublishers, ns_from_stamp, stamp_from_ns
from .parameters import declare_model_params, declare_rig_settings, split_changes
from .recording import NodeRecorder, expand_path
from .status_line import StatusLine

FREE_RUN_BUDGET = 0.8        # share of the timer period a free-running tick may compute
RAMP_SEGMENT = 1e-3          # s of simulated time between setpoint updates while ramping
INPUT_FIELDS = ("theta", "v0", "w0")


class SimNode(Node):
    """Owns the Simulator; a timer advances it, subscriptions feed the command gate."""

    def __init__(self, **kwargs) -> None:
        super().__init__("sim_node", **kwargs)
        self.rig = declare_rig_settings(self)
        base = load_scenario(self.rig.scenario).params if self.rig.scenario else SimParams()
        self.params = declare_model_params(self, base)
        self.sim = Simulator(self.params)
        self.sim.warm_up()
        self.gate = CommandGate(self.rig, self._initial_setpoint())
        self.pacer = Pacer(self.params.dt, self.rig.real_time_factor, self.rig.max_backlog,
                           self.rig.timer_period)
        self.flags = FlagTracker(self.rig.flag_window)
        self.pubs = RigPublishers(self, self.rig.publish_clock)
        self.paused = False
        self._epoch_ns = self.get_clock().now().nanoseconds
        self._sim_before_reset = 0.0
        self.recorder = self._start_recorder()
        self._publish_steps = max(1, round(1.0 / (self.rig.publish_rate * self.params.dt)))
        self._steps_to_publish = 0
        self._last_flags = None
        self._last_flags_wall = 0.0
        self._rate_mark = (time.monotonic(), 0.0)
        self._failure_logged = False
        self.status_line = StatusLine(enabled=self.rig.status_line)
        self._cmd_subs = [
            self.create_subscription(TwistStamped, "cmd/top_drive", self._on_top_drive,
                                     COMMAND_QOS),
            self.create_subscription(WrenchStamped, "cmd/wob", self._on_wob, COMMAND_QOS)]
        self.create_service(Trigger, "~/reset", self._on_reset)
        self.create_service(SetBool, "~/pause", self._on_pause)
        self._diagnostics = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.achieved_rtf = 0.0
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(self.rig.timer_period, self._on_tick, clock=steady)
        self.create_timer(1.0, self._on_diagnostics, clock=steady)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.get_logger().info(
            f"scenario {self.rig.scenario or '(model defaults)'}, dt {self.params.dt:g} s, "
            f"real-time factor {self.rig.real_time_factor:g}, publishing at "
            f"{self.rig.publish_rate:g} Hz")

    # --- time ---------------------------------------------------------------------------
    @property
    def sim_time(self) -> float:
        """Simulated seconds since the node started (monotonic across resets)."""
        return self._sim_before_reset + self.sim.time

    def stamp(self):
        return stamp_from_ns(self.stamp_ns())

    def stamp_ns(self) -> int:
        return self._epoch_ns + int(round(self.sim_time * 1e9))

    def _start_recorder(self) -> NodeRecorder | None:
        if not self.rig.record_enabled:
            return None
        path = expand_path(self.rig.record_path)
        try:
            recorder = NodeRecorder(path, self.rig.record_topics, {
                "scenario": self.rig.scenario, "model": dataclasses.asdict(self.params),
                "rig": dataclasses.asdict(self.rig), "epoch_ns": self._epoch_ns})
        except OSError as exc:
            self.get_logger().error(f"not recording: {exc}; the simulation runs on")
            return None
        self.pubs.tap = self._record
        self.get_logger().info(f"recording to {path}")
        return recorder

    def _record(self, topic: str, msg, qos) -> None:
        if self.recorder is not None:
            self.recorder.record(topic, msg, qos, self.stamp_ns())

    def _initial_setpoint(self) -> Setpoint:
        return Setpoint(self.params.theta, self.params.v0, self.params.w0)

    # --- commands -----------------------------------------------------------------------
    def _on_top_drive(self, msg: TwistStamped) -> None:
        self._record(self._cmd_subs[0].topic_name, msg, COMMAND_QOS)
        age = self._stamp_age(msg.header.stamp)
        self._accept(self.gate.offer_top_drive(msg.twist.angular.z, msg.twist.linear.z, age))

    def _on_wob(self, msg: WrenchStamped) -> None:
        self._record(self._cmd_subs[1].topic_name, msg, COMMAND_QOS)
        self._accept(self.gate.offer_wob(msg.wrench.force.z, self._stamp_age(msg.header.stamp)))

    def _stamp_age(self, stamp) -> float | None:
        """Age of a stamp against the ROS clock or the simulated clock, whichever fits; None
        for an unset (zero) stamp."""
        ns = ns_from_stamp(stamp)
        if ns == 0:
            return None
        wall_age = (self.get_clock().now().nanoseconds - ns) * 1e-9
        sim_age = (ns_from_stamp(self.stamp()) - ns) * 1e-9
        return min(abs(wall_age), abs(sim_age))

    def _accept(self, rejection: Rejection | None) -> None:
        if rejection is None:
            self.gate.mark_valid(time.monotonic())
        else:
            self.get_logger().warning(f"command refused: {rejection}", throttle_duration_sec=1.0)

    # --- stepping -----------------------------------------------------------------------
    def _on_tick(self) -> None:
        start = time.monotonic()
        if self.gate.check_watchdog(start):
            self.get_logger().warning("no valid command for command_timeout: safe state (top "
                                   "drive and WOB ramp to 0, block stopped)")
        if self.paused or self.sim.status != 0:
            self.pacer.pause()
            self.status_line.update(self)
            return
        drops = self.pacer.stats.backlog_drops
        steps = self.pacer.steps_for_tick(start)
        if self.pacer.stats.backlog_drops > drops:
            self.get_logger().warning(
                f"fell behind real time by more than max_backlog = {self.rig.max_backlog} s: "
                f"dropped the backlog ({self.pacer.stats.dropped_sim_time:.3f} s of simulated "
                "time skipped so far)", throttle_duration_sec=5.0)
        if self.rig.real_time_factor > 0:
            self._run_steps(steps)
        else:
            while time.monotonic() - start < FREE_RUN_BUDGET * self.rig.timer_period:
                if not self._run_steps(self._publish_steps):
                    break
        self.pacer.record_work(time.monotonic() - start)
        self.status_line.update(self)

    def _run_steps(self, steps: int) -> bool:
        """Advance `steps` steps, publishing at every publish instant; False on failure."""
        ramp_steps = max(1, round(RAMP_SEGMENT / self.params.dt))
        while steps > 0:
            if self._steps_to_publish <= 0:
                self._publish()
                self._steps_to_publish = self._publish_steps
            n = min(steps, self._steps_to_publish)
            if self.gate.ramping:
                n = min(n, ramp_steps)
            point = self.gate.ramp(n * self.params.dt)
            self.sim.set_inputs(theta=point.theta, v0=point.v0, w0=point.w0)
            result = self.sim.advance(n)
            steps -= result.steps
            self._steps_to_publish -= result.steps
            if not result.ok:
                self._report_failure(result.message)
                return False
        return True

    def _report_failure(self, message: str) -> None:
        if not self._failure_logged:
            self.get_logger().error(f"simulation stopped: {message}; call ~/reset")
            self._failure_logged = True

    def _publish(self) -> None:
        stamp = self.stamp()
        sample = self.sim.latest_array()
        values = sample.tolist()
        self.pubs.publish_sample(dict(zip(self.sim.sample_fields, values)), values, stamp)
        self.pubs.publish_clock(stamp)
        self.flags.add(self.sim.read_stats())
        flags = self.flags.flags()
        now = time.monotonic()
        if flags != self._last_flags or now - self._last_flags_wall >= 1.0 / self.rig.status_rate:
            self.pubs.publish_flags(flags)
            self._last_flags, self._last_flags_wall = flags, now

    def _on_diagnostics(self) -> None:
        now = time.monotonic()
        last_wall, last_sim = self._rate_mark
        window = RateWindow(self.sim_time - last_sim, now - last_wall)
        self._rate_mark = (now, self.sim_time)
        self.achieved_rtf = window.real_time_factor
        msg = diagnostics_message(
            self.stamp(), window, self.rig.real_time_factor, self.pacer.stats, self.gate,
            self.sim.status == 0, self.sim.status_message(), self.paused, self.sim_time,
            self.recorder.backend if self.recorder else None)
        self._diagnostics.publish(msg)
        self._record(self._diagnostics.topic_name, msg, self._diagnostics.qos_profile)
        self._report_recording_error()

    def _report_recording_error(self) -> None:
        if self.recorder is not None and self.recorder.backend.stats.error:
            self.get_logger().error(f"{self.recorder.backend.stats.error}; the simulation "
                                    "runs on without recording")
            self.pubs.tap = None
            self.recorder.close()
            self.recorder = None

    # --- services and parameters ----------------------------------------------------------
    def _on_reset(self, request, response):
        self._sim_before_reset += self.sim.time
        self.sim.reset()
        self.gate.reset(self._initial_setpoint())
        self.flags.reset()
        self.pacer.pause()
        self._steps_to_publish = 0
        self._failure_logged = False
        response.success, response.message = True, "reset to the initial state"
        return response

    def _on_pause(self, request, response):
        self.paused = bool(request.data)
        self.pacer.pause()
        response.success = True
        response.message = "paused" if self.paused else "running"
        return response

    def _on_set_parameters(self, changes) -> SetParametersResult:
        try:
            model, rig = split_changes(changes)
            new_rig = self.rig.replace(**rig) if rig else self.rig
            new_params = self.params.replace(**model) if model else self.params
            stepping = {k: v for k, v in model.items() if k not in INPUT_FIELDS}
            if stepping:
                self.sim.set_params(**stepping)
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.params, self.rig = new_params, new_rig
        self.gate.settings = new_rig
        self.pacer.real_time_factor = new_rig.real_time_factor
        self.pacer.max_backlog = new_rig.max_backlog
        self.flags.window = new_rig.flag_window
        if any(k in model for k in INPUT_FIELDS):
            t = self.gate.target
            self.gate.target = Setpoint(model.get("theta", t.theta), model.get("v0", t.v0),
                                        model.get("w0", t.w0))
        return SetParametersResult(successful=True)

    def close(self) -> None:
        """Finish the recording (statistics, indexes) and the status line."""
        self.status_line.close()
        if self.recorder is not None:
            self.recorder.close()         # after Ctrl-C the ROS logger is already gone
            print(f"sim_node: recording closed: {self.recorder.backend.path} "
                  f"({self.recorder.backend.stats.written} messages)", file=sys.stderr)
            self.recorder = None


def main(args: list[str] | None = None) -> int:
    return run_node(SimNode, "sim_node", (ScenarioError, ValueError), args)


if __name__ == "__main__":
    sys.exit(main())
