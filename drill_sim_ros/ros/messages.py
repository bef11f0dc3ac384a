"""Topics of sim_node: QoS, message types and how each is filled from a model sample.

Frames: `borehole` (x lateral, y up, z along the well towards the bit; REP 103, SI units),
`bit` and `top_drive` for quantities of those bodies. See msg_docs/ for every field.
"""

from __future__ import annotations

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PointStamped, TwistStamped, WrenchStamped
from rclpy.node import Node
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)
from rosgraph_msgs.msg import Clock
from std_msgs.msg import (Bool, Float64, Float64MultiArray, Int8, MultiArrayDimension, UInt8)

from ..model.layout import SAMPLE_FIELDS

COMMAND_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
STATUS_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL,
                        history=HistoryPolicy.KEEP_LAST)
SENSOR_QOS = qos_profile_sensor_data
CLOCK_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT,
                       durability=DurabilityPolicy.VOLATILE)

STATE_LABEL = ",".join(SAMPLE_FIELDS)

SENSOR_TOPICS = {
    "mwd/bit_twist": TwistStamped, "mwd/bit_load": WrenchStamped,
    "mwd/pipe_position": PointStamped, "mwd/pipe_twist": TwistStamped,
    "mwd/wall_contact": WrenchStamped, "mwd/depth_of_cut": Float64,
    "mwd/state": Float64MultiArray, "surface/top_drive": TwistStamped,
    "surface/torque": WrenchStamped, "surface/hook_load": WrenchStamped,
    "surface/bit_depth": PointStamped,
}
STATUS_TOPICS = {"status/bit_mode": UInt8, "status/stick_slip": Bool,
                 "status/bit_bounce": Bool, "status/wall_contact": Bool, "status/whirl": Int8}


def stamp_from_ns(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def ns_from_stamp(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class RigPublishers:
    """Publishers of the downhole, surface and status topics and /clock."""

    def __init__(self, node: Node, publish_clock: bool) -> None:
        self.sensor = {name: node.create_publisher(t, name, SENSOR_QOS)
                       for name, t in SENSOR_TOPICS.items()}
        self.status = {name: node.create_publisher(t, name, STATUS_QOS)
                       for name, t in STATUS_TOPICS.items()}
        self.clock = node.create_publisher(Clock, "/clock", CLOCK_QOS) if publish_clock else None
        self._state_msg = Float64MultiArray()
        self._state_msg.layout.dim = [MultiArrayDimension(
            label=STATE_LABEL, size=len(SAMPLE_FIELDS), stride=len(SAMPLE_FIELDS))]

    def publish_sample(self, s: dict[str, float], values: list[float], stamp: Time) -> None:
        """All mwd/ and surface/ topics from one sample (layout.SAMPLE_FIELDS)."""
        pub = self.sensor
        pub["mwd/bit_twist"].publish(_twist(stamp, "bit", s["z2_dot"], s["phi2_dot"]))
        pub["mwd/bit_load"].publish(_wrench(stamp, "bit", fz=s["W_b"], tz=s["T_b"]))
        pub["mwd/pipe_position"].publish(_point(stamp, "borehole", s["x1"], s["y1"], s["z1"]))
        pipe = _twist(stamp, "borehole", s["z1_dot"], s["phi1_dot"])
        pipe.twist.linear.x, pipe.twist.linear.y = s["x1_dot"], s["y1_dot"]
        pub["mwd/pipe_twist"].publish(pipe)
        pub["mwd/wall_contact"].publish(
            _wrench(stamp, "borehole", fx=s["F1x"], fy=s["F1y"], tz=s["T1"]))
        pub["mwd/depth_of_cut"].publish(Float64(data=s["depth_of_cut"]))
        self._state_msg.data = values
        pub["mwd/state"].publish(self._state_msg)
        pub["surface/top_drive"].publish(_twist(stamp, "top_drive", s["v0"], s["theta"]))
        pub["surface/torque"].publish(_wrench(stamp, "top_drive", tz=s["surface_torque"]))
        pub["surface/hook_load"].publish(_wrench(stamp, "top_drive", fz=s["hook_load"]))
        pub["surface/bit_depth"].publish(_point(stamp, "borehole", 0.0, 0.0, s["z2"]))

    def publish_flags(self, flags) -> None:
        self.status["status/bit_mode"].publish(UInt8(data=flags.bit_mode))
        self.status["status/stick_slip"].publish(Bool(data=flags.stick_slip))
        self.status["status/bit_bounce"].publish(Bool(data=flags.bit_bounce))
        self.status["status/wall_contact"].publish(Bool(data=flags.wall_contact))
        self.status["status/whirl"].publish(Int8(data=flags.whirl))

    def publish_clock(self, stamp: Time) -> None:
        if self.clock is not None:
            self.clock.publish(Clock(clock=stamp))


def _twist(stamp: Time, frame: str, linear_z: float, angular_z: float) -> TwistStamped:
    msg = TwistStamped()
    msg.header.stamp, msg.header.frame_id = stamp, frame
    msg.twist.linear.z, msg.twist.angular.z = linear_z, angular_z
    return msg


def _wrench(stamp: Time, frame: str, fx: float = 0.0, fy: float = 0.0, fz: float = 0.0,
            tz: float = 0.0) -> WrenchStamped:
    msg = WrenchStamped()
    msg.header.stamp, msg.header.frame_id = stamp, frame
    f = msg.wrench.force
    f.x, f.y, f.z = fx, fy, fz
    msg.wrench.torque.z = tz
    return msg


def _point(stamp: Time, frame: str, x: float, y: float, z: float) -> PointStamped:
    msg = PointStamped()
    msg.header.stamp, msg.header.frame_id = stamp, frame
    msg.point.x, msg.point.y, msg.point.z = x, y, z
    return msg
