"""Topics of sim_node: QoS, message types and how each is filled from a model sample.

Frames: `borehole` (x lateral, y up, z along the well towards the bit; REP 103, SI units),
`bit` and `top_drive` for quantities of those bodies. See msg_docs/ for every field.

Serialized once: the mwd/, surface/ and /clock messages of a sample are written as CDR
bytes straight from the sample array (ros/cdr.py: one numpy gather per sample, no message
objects), and the same bytes go to the publisher (Publisher.publish takes bytes) and to every
sink. Other messages (status/, /diagnostics, the scene's fallback) are serialized once
(rclpy.serialization) while anything besides DDS takes them (the recorder, the Foxglove
WebSocket server), otherwise published as the message (rmw serializes it, once).

Lazy sample topics: a sample topic (mwd/, surface/, /clock) that nobody subscribes to is not
handed to DDS (a publish there still costs 5-13 us, most of the 14 a tick); which have
subscribers is read every LISTENERS_REFRESH wall seconds (`ListenedTopics`), so a new
subscriber hears from the first sample after that, well within DDS's own discovery time.
Sinks (the recorder, the live views) get every message either way, and the latched status/
topics are always published.

No QoS event handlers: rclpy adds two waitables per publisher and subscription (incompatible
QoS, incompatible type) that its executor rebuilds into the wait set on every wake-up, which
cost sim_node about 6 % of a core at 100 Hz; QUIET_EVENTS and QUIET_SUBSCRIPTION leave them
out, and ros/qos_watch.py warns about incompatible peers from the ROS graph instead.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PointStamped, TwistStamped, WrenchStamped
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.serialization import serialize_message
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool, Float64, Float64MultiArray, Int8, UInt8
from visualization_msgs.msg import MarkerArray

from ..model.layout import SAMPLE_FIELDS
from ..rig.string_profile import PROFILE_FIELDS, PROFILE_LABEL
from .cdr import (StampedDoubles, clock_message, float64_message,
                  float64_multi_array_dims_prefix, float64_multi_array_prefix, stamp_bytes)

COMMAND_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
STATUS_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL,
                        history=HistoryPolicy.KEEP_LAST)
SENSOR_QOS = qos_profile_sensor_data
# what a subscriber that needs every sample reads the sensor topics with (the MWD telemetry
# tool): best effort, as they are published, but a second of them at 100 Hz kept while its
# executor is busy, where sensor data's depth of 5 drops them after 50 ms
SENSOR_BUFFER_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT,
                               durability=DurabilityPolicy.VOLATILE,
                               history=HistoryPolicy.KEEP_LAST)
CLOCK_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT,
                       durability=DurabilityPolicy.VOLATILE)
SCENE_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,   # RViz's default
                       durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
SCENE_TOPIC = "viz/scene"
PROFILE_TOPIC = "string/profile"

STATE_LABEL = ",".join(SAMPLE_FIELDS)

SENSOR_TOPICS = {
    "mwd/bit_twist": TwistStamped, "mwd/bit_load": WrenchStamped,
    "mwd/pipe_position": PointStamped, "mwd/pipe_twist": TwistStamped,
    "mwd/wall_contact": WrenchStamped, "mwd/depth_of_cut": Float64,
    "mwd/state": Float64MultiArray, "surface/top_drive": TwistStamped,
    "surface/torque": WrenchStamped, "surface/hook_load": WrenchStamped,
    "surface/bit_depth": PointStamped, "surface/hole_depth": PointStamped,
    "surface/wob": WrenchStamped,
}
STATUS_TOPICS = {"status/bit_mode": UInt8, "status/stick_slip": Bool,
                 "status/bit_bounce": Bool, "status/wall_contact": Bool, "status/whirl": Int8,
                 "status/off_bottom": Bool}


def stamp_from_ns(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def ns_from_stamp(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


FRAMES = {"mwd/bit_twist": "bit", "mwd/bit_load": "bit", "mwd/pipe_position": "borehole",
          "mwd/pipe_twist": "borehole", "mwd/wall_contact": "borehole",
          "surface/top_drive": "top_drive", "surface/torque": "top_drive",
          "surface/hook_load": "top_drive", "surface/bit_depth": "borehole",
          "surface/hole_depth": "borehole", "surface/wob": "top_drive"}


Z = None           # a float64 that is always 0.0
SAMPLE_DOUBLES: dict[str, tuple[str | None, ...]] = {
    # the float64s of each mwd/ and surface/ message in CDR order (msg_docs/): twists
    # linear x y z, angular x y z; wrenches force x y z, torque x y z; points x y z
    "mwd/bit_twist": (Z, Z, "z2_dot", Z, Z, "phi2_dot"),
    "mwd/bit_load": (Z, Z, "W_b", Z, Z, "T_b"),
    "mwd/pipe_position": ("x1", "y1", "z1"),
    "mwd/pipe_twist": ("x1_dot", "y1_dot", "z1_dot", Z, Z, "phi1_dot"),
    "mwd/wall_contact": ("F1x", "F1y", Z, Z, Z, "T1"),
    "mwd/depth_of_cut": ("depth_of_cut",),
    "mwd/state": SAMPLE_FIELDS,
    "surface/top_drive": (Z, Z, "v0", Z, Z, "top_drive_speed"),
    "surface/torque": (Z, Z, Z, Z, Z, "surface_torque"),
    "surface/hook_load": (Z, Z, "hook_load", Z, Z, Z),
    "surface/bit_depth": (Z, Z, "z2"),
    "surface/wob": (Z, Z, "w0", Z, Z, Z),
    "surface/hole_depth": (Z, Z, "hole_depth"),
}
LISTENERS_REFRESH = 0.1      # wall s between reads of the sample topics' subscriber counts
QUIET_EVENTS = PublisherEventCallbacks(use_default_callbacks=False)
QUIET_SUBSCRIPTION = SubscriptionEventCallbacks(use_default_callbacks=False)


class SampleEncoder:
    """The CDR bytes of every mwd/ and surface/ message of a sample, in SENSOR_TOPICS order:
    one gather of the sample array into the doubles of all messages, then a join per
    message."""

    def __init__(self) -> None:
        index = {name: i for i, name in enumerate(SAMPLE_FIELDS)}
        zero = len(SAMPLE_FIELDS)                    # the slot of the appended 0.0
        gather, self._cuts = [], []
        for name in SENSOR_TOPICS:
            start = len(gather)
            gather += [zero if f is None else index[f] for f in SAMPLE_DOUBLES[name]]
            self._cuts.append((name, 8 * start, 8 * len(gather)))
        self._gather = np.array(gather, dtype=np.intp)
        self._padded = np.zeros(len(SAMPLE_FIELDS) + 1, dtype="<f8")
        self._frames = {name: StampedDoubles(frame) for name, frame in FRAMES.items()}
        self._state = float64_multi_array_prefix(STATE_LABEL, len(SAMPLE_FIELDS),
                                                 len(SAMPLE_FIELDS), len(SAMPLE_FIELDS))
        self._writers = [(self._writer(name), a, b) for name, a, b in self._cuts]

    def _writer(self, topic: str):
        """writer(stamp, doubles) -> the CDR bytes of `topic`'s message."""
        frame = self._frames.get(topic)
        if frame is not None:
            return frame.message
        if topic == "mwd/state":
            return lambda stamp, doubles: self._state + doubles
        return lambda stamp, doubles: float64_message(doubles)

    def encode(self, sample, stamp: bytes) -> list[bytes]:
        """The CDR bytes of each message of `sample` (layout.SAMPLE_FIELDS order), in
        SENSOR_TOPICS order."""
        self._padded[:-1] = sample
        doubles = self._padded[self._gather].tobytes()
        return [write(stamp, doubles[a:b]) for write, a, b in self._writers]


class ListenedTopics:
    """Whether each publisher has a subscriber, read again every LISTENERS_REFRESH wall
    seconds (module doc)."""

    def __init__(self, publishers: list, clock: Callable[[], float] = time.monotonic) -> None:
        self._publishers, self._clock = publishers, clock
        self._heard = [True] * len(publishers)
        self._next = -float("inf")

    def heard(self) -> list[bool]:
        now = self._clock()
        if now >= self._next:
            self._heard = [p.get_subscription_count() > 0 for p in self._publishers]
            self._next = now + LISTENERS_REFRESH
        return self._heard


def profile_prefix(elements: int) -> bytes:
    """The CDR of a string/profile message up to its doubles: layout.dim = [elements (size
    N, stride 6 N), fields (size 6, stride 6, the comma-separated field names)]."""
    width = len(PROFILE_FIELDS)
    return float64_multi_array_dims_prefix(
        [("elements", elements, elements * width), (PROFILE_LABEL, width, width)],
        elements * width)


class RigPublishers:
    """Publishers of the downhole, surface and status topics, /clock and the scene, without
    QoS event handlers (module doc)."""

    def __init__(self, node: Node, publish_clock: bool, scene: bool = False,
                 profile_elements: int = 0) -> None:
        def make(kind, name, qos):
            return node.create_publisher(kind, name, qos, event_callbacks=QUIET_EVENTS)
        self.sensor = {name: make(t, name, SENSOR_QOS) for name, t in SENSOR_TOPICS.items()}
        self.status = {name: make(t, name, STATUS_QOS) for name, t in STATUS_TOPICS.items()}
        self.clock = make(Clock, "/clock", CLOCK_QOS) if publish_clock else None
        self.scene = make(MarkerArray, SCENE_TOPIC, SCENE_QOS) if scene else None
        self.encoder = SampleEncoder()
        self._sample_publishers = [*self.sensor.values(), *filter(None, [self.clock])]
        self._listened = ListenedTopics(self._sample_publishers)
        # string/profile: the N-element string only (profile_elements > 1)
        self.profile = make(Float64MultiArray, PROFILE_TOPIC, SENSOR_QOS) \
            if profile_elements > 1 else None
        self._profile_prefix = profile_prefix(profile_elements) if self.profile else b""
        # called as sink(topic, msg_type, qos, data) with the CDR bytes of each message
        self.sinks: list = []
        self._routes: dict = {}

    def publishers(self) -> list:
        """Every publisher made here."""
        extra = [p for p in (self.clock, self.scene, self.profile) if p is not None]
        return [*self.sensor.values(), *self.status.values(), *extra]

    def publish_sample(self, sample: np.ndarray, stamp_ns: int) -> None:
        """All mwd/ and surface/ topics from one sample (layout.SAMPLE_FIELDS order), then
        /clock, every one stamped `stamp_ns`: to DDS where someone subscribes, to every
        sink (module doc)."""
        stamp = stamp_bytes(stamp_ns)
        messages = self.encoder.encode(sample, stamp)
        if self.clock is not None:
            messages.append(clock_message(stamp))
        heard = self._listened.heard()
        if self.sinks:
            for publisher, data, to_dds in zip(self._sample_publishers, messages, heard):
                self.publish_bytes(publisher, data, to_dds)
        else:
            for publisher, data, to_dds in zip(self._sample_publishers, messages, heard):
                if to_dds:
                    publisher.publish(data)

    def publish_profile(self, rows: np.ndarray) -> None:
        """string/profile from the (N, 6) block (rig/string_profile.py), serialized once:
        the fixed prefix and the block's bytes."""
        if self.profile is not None:
            self.publish_bytes(self.profile, self._profile_prefix + rows.tobytes())

    def publish(self, publisher, msg) -> None:
        """Publish `msg`; with sinks, serialized once for DDS and every sink (module doc)."""
        if not self.sinks:
            publisher.publish(msg)
            return
        self.publish_bytes(publisher, serialize_message(msg))

    def publish_bytes(self, publisher, data: bytes, to_dds: bool = True) -> None:
        """Publish CDR bytes of the publisher's type to DDS (unless not `to_dds`) and every
        sink."""
        if to_dds:
            publisher.publish(data)
        if self.sinks:
            route = self._routes.get(publisher)
            if route is None:
                route = self._routes[publisher] = (publisher.topic_name, publisher.msg_type,
                                                   publisher.qos_profile)
            topic, msg_type, qos = route
            for sink in self.sinks:
                sink(topic, msg_type, qos, data)

    def publish_flags(self, flags) -> None:
        status = self.status
        self.publish(status["status/bit_mode"], UInt8(data=flags.bit_mode))
        self.publish(status["status/stick_slip"], Bool(data=flags.stick_slip))
        self.publish(status["status/bit_bounce"], Bool(data=flags.bit_bounce))
        self.publish(status["status/wall_contact"], Bool(data=flags.wall_contact))
        self.publish(status["status/whirl"], Int8(data=flags.whirl))
        self.publish(status["status/off_bottom"], Bool(data=flags.off_bottom))
