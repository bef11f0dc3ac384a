"""ros/messages.py's lazy sample topics: DDS gets a sample topic only while someone
subscribes to it (read every LISTENERS_REFRESH wall seconds), sinks get every message."""

from __future__ import annotations

import numpy as np
import rclpy
from geometry_msgs.msg import TwistStamped

from drill_sim_ros.model.layout import SAMPLE_FIELDS
from drill_sim_ros.ros.messages import (LISTENERS_REFRESH, SENSOR_QOS, ListenedTopics,
                                        RigPublishers)


class CountedPublisher:
    def __init__(self, subscribers: int) -> None:
        self.subscribers, self.reads = subscribers, 0

    def get_subscription_count(self) -> int:
        self.reads += 1
        return self.subscribers


def test_subscriber_counts_are_read_again_only_after_the_refresh():
    now = [10.0]
    pubs = [CountedPublisher(0), CountedPublisher(2)]
    listened = ListenedTopics(pubs, clock=lambda: now[0])
    assert listened.heard() == [False, True]
    pubs[0].subscribers = 1
    now[0] += LISTENERS_REFRESH / 2
    assert listened.heard() == [False, True] and pubs[0].reads == 1
    now[0] += LISTENERS_REFRESH
    assert listened.heard() == [True, True] and pubs[0].reads == 2


def test_a_topic_nobody_hears_skips_dds_but_not_the_sinks(context):
    node = rclpy.create_node("lazy_topics", context=context)
    try:
        rig = RigPublishers(node, publish_clock=True)
        sent = []
        for publisher in rig._sample_publishers:
            publisher.publish = lambda data, name=publisher.topic_name: sent.append(name)
        sunk = []
        rig.sinks.append(lambda topic, kind, qos, data: sunk.append(topic))
        sample = np.zeros(len(SAMPLE_FIELDS))
        rig.publish_sample(sample, 1_000_000_000)
        assert sent == [] and len(sunk) == len(rig._sample_publishers)
        heard = []
        node.create_subscription(TwistStamped, "mwd/bit_twist", heard.append, SENSOR_QOS)
        rig._listened._next = -float("inf")                # the next refresh is due
        rig.publish_sample(sample, 1_010_000_000)
        assert sent == ["/mwd/bit_twist"]
        assert len(sunk) == 2 * len(rig._sample_publishers)
    finally:
        node.destroy_node()
