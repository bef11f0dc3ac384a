"""sim_node's recorder: serializes what the node publishes and receives, stamped with the
simulated clock, and hands it to the background MCAP writer (drill_sim_ros.recording).

log_time and publish_time are both the simulated time (the epoch of every stamp) at which
the node published or received the message.
"""

from __future__ import annotations

import datetime
from pathlib import Path

from rclpy.qos import QoSProfile
from rclpy.serialization import serialize_message

from ..recording.qos import QosProfile, qos_yaml
from ..recording.recorder import BackgroundRecorder


def type_name_of(msg) -> str:
    """'geometry_msgs/msg/TwistStamped' for a geometry_msgs TwistStamped instance."""
    cls = type(msg)
    return f"{cls.__module__.split('.')[0]}/msg/{cls.__name__}"


def offered_profile(qos: QoSProfile) -> QosProfile:
    return QosProfile(
        history=int(qos.history), depth=int(qos.depth), reliability=int(qos.reliability),
        durability=int(qos.durability), deadline_ns=qos.deadline.nanoseconds,
        lifespan_ns=qos.lifespan.nanoseconds, liveliness=int(qos.liveliness),
        liveliness_lease_duration_ns=qos.liveliness_lease_duration.nanoseconds,
        avoid_ros_namespace_conventions=bool(qos.avoid_ros_namespace_conventions))


def expand_path(pattern: str, now: datetime.datetime | None = None) -> Path:
    now = now or datetime.datetime.now(datetime.timezone.utc)
    return Path(pattern.replace("{utc}", now.strftime("%Y%m%dT%H%M%SZ")))


class NodeRecorder:
    """What the node hands over per message: topic, message, its QoS and the sim time."""

    def __init__(self, path: Path, topics: str, metadata: dict) -> None:
        self.backend = BackgroundRecorder(path, metadata)      # raises RecordingError
        wanted = {t.strip() for t in topics.split(",") if t.strip()}
        self.all_topics = "*" in wanted or not wanted
        self.topics = {t if t.startswith("/") else "/" + t for t in wanted}
        self._qos: dict[str, str] = {}

    def wants(self, topic: str) -> bool:
        return self.all_topics or topic in self.topics

    def record(self, topic: str, msg, qos: QoSProfile, log_time_ns: int) -> None:
        if not self.wants(topic):
            return
        text = self._qos.get(topic)
        if text is None:
            text = self._qos[topic] = qos_yaml([offered_profile(qos)])
        self.backend.submit(topic, type_name_of(msg), text, log_time_ns,
                            serialize_message(msg))

    def close(self) -> None:
        self.backend.close()
