"""`drill-sim play FILE.mcap`: republish a ROS 2 MCAP recording.

Each recorded topic gets a publisher of its recorded type with its recorded QoS (the first
`offered_qos_profiles` entry; reliable, volatile, depth 10 when the file has none) and its
payloads are published as recorded (serialized CDR, no decoding). /clock is published from the
log times whenever they advance; a recorded /clock topic is therefore not replayed as well.
Messages keep their recorded spacing divided by --rate (0: as fast as possible).
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
from dataclasses import dataclass, field

import rclpy
from mcap.reader import make_reader
from rclpy.node import Node
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)
from rosgraph_msgs.msg import Clock

from ..recording.qos import parse_qos_yaml
from ..recording.reader import ReadReport, RecordedMessage, read_messages
from ..recording.schemas import split_type
from .env import confine_dds_to_localhost
from .messages import CLOCK_QOS, stamp_from_ns

DEFAULT_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
CLOCK_TOPIC = "/clock"


@dataclass
class PlayStats:
    played: dict[str, int] = field(default_factory=dict)
    skipped_topics: dict[str, str] = field(default_factory=dict)
    log_span_s: float = 0.0
    wall_s: float = 0.0


def message_class(type_name: str):
    """The Python class of a ROS 2 message type name ('std_msgs/msg/Float64')."""
    package, name = split_type(type_name)
    return getattr(importlib.import_module(f"{package}.msg"), name)


def recorded_qos(metadata: dict[str, str]) -> QoSProfile:
    text = metadata.get("offered_qos_profiles", "")
    profiles = parse_qos_yaml(text) if text.strip() else []
    if not profiles:
        return DEFAULT_QOS
    p = profiles[0]
    qos = QoSProfile(history=HistoryPolicy(p.history or 1), depth=max(p.depth, 1),
                     reliability=ReliabilityPolicy(p.reliability),
                     durability=DurabilityPolicy(p.durability))
    return qos


class Player(Node):
    """Publishes the messages of one file; `play_once` runs through it."""

    def __init__(self, path, rate: float, topics: set[str] | None, start: float,
                 end: float | None, publish_clock: bool, **kwargs) -> None:
        super().__init__("drill_sim_player", **kwargs)
        self.path, self.rate, self.topics = path, rate, topics
        self.start_s, self.end_s, self.publish_clock = start, end, publish_clock
        self.clock_pub = self.create_publisher(Clock, CLOCK_TOPIC, CLOCK_QOS) \
            if publish_clock else None
        self.pubs: dict[str, object] = {}
        self.stats = PlayStats()
        self.report = ReadReport()

    def prepare(self) -> None:
        """Create the publishers up front from the file's summary (complete files), so that
        subscribers can discover them before the first message; damaged files get theirs as
        their topics appear."""
        try:
            with open(self.path, "rb") as stream:
                summary = make_reader(stream).get_summary()
        except Exception:                 # no summary: truncated or not indexed
            return
        if summary is None:
            return
        for channel in summary.channels.values():
            schema = summary.schemas.get(channel.schema_id)
            if schema is not None and (self.topics is None or channel.topic in self.topics):
                self._publisher(RecordedMessage(channel.topic, schema, channel, 0, 0, b""))

    def wait_for_subscribers(self, timeout: float) -> bool:
        """Wait until every prepared publisher has a subscriber (at most `timeout` s)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self.pubs and all(p.get_subscription_count() > 0 for p in self.pubs.values()):
                return True
            time.sleep(0.05)
        self.get_logger().warning(f"not every topic has a subscriber after {timeout} s; "
                                  "playing anyway")
        return False

    def wait_acknowledged(self, timeout: float) -> None:
        """Give reliable subscribers up to `timeout` s to acknowledge the last messages."""
        from rclpy.duration import Duration
        for pub in self.pubs.values():
            pub.wait_for_all_acked(Duration(seconds=timeout))

    def _publisher(self, msg):
        topic = msg.topic
        if topic == CLOCK_TOPIC and self.clock_pub is not None:
            return None
        if topic in self.pubs or topic in self.stats.skipped_topics:
            return self.pubs.get(topic)
        try:
            if msg.channel.message_encoding != "cdr":
                raise ValueError(f"message encoding {msg.channel.message_encoding!r}, not cdr")
            cls = message_class(msg.schema.name)
            self.pubs[topic] = self.create_publisher(cls, topic, recorded_qos(
                dict(msg.channel.metadata)))
        except (ImportError, AttributeError, ValueError, LookupError) as exc:
            self.stats.skipped_topics[topic] = str(exc)
            self.get_logger().warning(f"not playing {topic}: {exc}")
            return None
        return self.pubs[topic]

    def play_once(self) -> bool:
        """Play the file once; False when interrupted or the context is shut down."""
        self.report = ReadReport()
        first = wall0 = None
        last_clock = None
        wall_start = time.monotonic()
        for msg in read_messages(self.path, self.topics, self.report):
            if not rclpy.ok(context=self.context):
                return False
            if first is None:
                first = msg.log_time
            offset = (msg.log_time - first) * 1e-9
            if offset < self.start_s:
                continue
            if self.end_s is not None and offset > self.end_s:
                self.report.complete = True        # stopped on purpose, not by damage
                break
            if wall0 is None:
                wall0 = time.monotonic() - (offset - self.start_s) / self.rate \
                    if self.rate > 0 else time.monotonic()
            if self.rate > 0:
                delay = wall0 + (offset - self.start_s) / self.rate - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
            if self.clock_pub is not None and msg.log_time != last_clock:
                self.clock_pub.publish(Clock(clock=stamp_from_ns(msg.log_time)))
                last_clock = msg.log_time
            if msg.topic == CLOCK_TOPIC and self.clock_pub is not None:
                continue
            pub = self._publisher(msg)
            if pub is not None:
                pub.publish(msg.data)
                self.stats.played[msg.topic] = self.stats.played.get(msg.topic, 0) + 1
            self.stats.log_span_s = offset - self.start_s
        self.stats.wall_s += time.monotonic() - wall_start
        return True


def play_main(args: argparse.Namespace) -> int:
    if args.rate < 0 or args.rate != args.rate:
        raise ValueError(f"--rate must be 0 (as fast as possible) or positive, got {args.rate}")
    if not args.delay >= 0:
        raise ValueError(f"--delay must be a non-negative number of seconds, got {args.delay}")
    if not args.file.is_file():
        raise ValueError(f"{args.file}: no such file")
    confine_dds_to_localhost()
    rclpy.init()
    player = Player(args.file, args.rate, set(args.topics) if args.topics else None,
                    args.start, args.end, not args.no_clock)
    try:
        player.prepare()
        if args.wait_for_subscribers:
            player.wait_for_subscribers(args.wait_for_subscribers)
        time.sleep(args.delay)                    # let subscribers discover the publishers
        while player.play_once() and args.loop and player.report.messages:
            pass
        player.wait_acknowledged(max(args.delay, 1.0))
    except KeyboardInterrupt:
        pass
    finally:
        total = sum(player.stats.played.values())
        print(player.report.describe(args.file), file=sys.stderr)
        print(f"played {total} messages on {len(player.stats.played)} topics, "
              f"{player.stats.log_span_s:.2f} s of recording in {player.stats.wall_s:.2f} s",
              file=sys.stderr)
        player.destroy_node()
        rclpy.try_shutdown()
    return 0 if player.report.complete else 1
