"""Test harness: the sim_node and a probe node that records what it hears and publishes
commands, spun in one DirectExecutor as sim_node spins (DDS confined to localhost by
test/conftest.py)."""

from __future__ import annotations

import time
from collections import defaultdict

import rclpy
from geometry_msgs.msg import TwistStamped, WrenchStamped
from rclpy.node import Node
from rclpy.parameter import Parameter

from drill_sim_ros.ros.executor import DirectExecutor
from drill_sim_ros.ros.messages import (COMMAND_QOS, SENSOR_QOS, SENSOR_TOPICS, STATUS_QOS,
                                        STATUS_TOPICS)
from drill_sim_ros.ros.sim_node import SimNode

SIM_WAIT = 120.0   # wall s a test waits for simulated time: generous, a loaded machine is slow


class Probe(Node):
    """Subscribes to every topic of the rig and records (receive time, message)."""

    def __init__(self, context) -> None:
        super().__init__("probe", context=context)
        self.heard = defaultdict(list)
        for name, kind in SENSOR_TOPICS.items():
            self.listen(name, kind, SENSOR_QOS)
        for name, kind in STATUS_TOPICS.items():
            self.listen(name, kind, STATUS_QOS)
        self.top_drive = self.create_publisher(TwistStamped, "cmd/top_drive", COMMAND_QOS)
        self.wob = self.create_publisher(WrenchStamped, "cmd/wob", COMMAND_QOS)

    def listen(self, name, kind, qos):
        return self.create_subscription(
            kind, name, lambda msg, n=name: self.heard[n].append((time.monotonic(), msg)), qos)

    def command_speed(self, theta: float, v0: float = 0.0, age: float = 0.0) -> None:
        msg = TwistStamped()
        msg.header.stamp = self.stamp(age)
        msg.twist.angular.z, msg.twist.linear.z = theta, v0
        self.top_drive.publish(msg)

    def command_wob(self, w0: float, age: float = 0.0) -> None:
        msg = WrenchStamped()
        msg.header.stamp = self.stamp(age)
        msg.wrench.force.z = w0
        self.wob.publish(msg)

    def stamp(self, age: float):
        now = self.get_clock().now().nanoseconds - int(age * 1e9)
        return rclpy.time.Time(nanoseconds=now).to_msg()

    def last(self, name):
        return self.heard[name][-1][1] if self.heard[name] else None


class Rig:
    """A running sim_node + probe in one executor."""

    def __init__(self, context, **params) -> None:
        overrides = [Parameter(k, value=v) for k, v in params.items()]
        self.node = SimNode(context=context, parameter_overrides=overrides)
        self.probe = Probe(context)
        self.executor = DirectExecutor(context=context)
        self.executor.add_node(self.node)
        self.executor.add_node(self.probe)

    def spin_for(self, seconds: float, repeat=None, every: float = 0.1) -> None:
        """Spin for `seconds` of wall time, calling `repeat` every `every` s (a console
        repeating its command, as the watchdog expects)."""
        end = time.monotonic() + seconds
        next_repeat = time.monotonic()
        while time.monotonic() < end:
            if repeat is not None and time.monotonic() >= next_repeat:
                repeat()
                next_repeat += every
            self.executor.spin_once(timeout_sec=0.01)

    def spin_sim(self, seconds: float, repeat=None, every: float = 0.1,
                 timeout: float = SIM_WAIT) -> None:
        """Spin until the rig has simulated `seconds` more (whatever the machine's load),
        calling `repeat` every `every` wall s; fails after `timeout` wall s."""
        goal = self.node.sim_time + seconds
        end = time.monotonic() + timeout
        next_repeat = time.monotonic()
        while self.node.sim_time < goal:
            assert time.monotonic() < end, (
                f"the rig simulated {seconds - (goal - self.node.sim_time):.3f} of "
                f"{seconds:g} s in {timeout:g} wall s")
            if repeat is not None and time.monotonic() >= next_repeat:
                repeat()
                next_repeat += every
            self.executor.spin_once(timeout_sec=0.01)

    def spin_until(self, predicate, timeout: float = 10.0) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if predicate():
                return True
            self.executor.spin_once(timeout_sec=0.01)
        return predicate()

    def close(self) -> None:
        self.executor.shutdown()
        self.node.close()
        self.node.destroy_node()
        self.probe.destroy_node()


