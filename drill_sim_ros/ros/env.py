"""The network rule: DDS must never send a packet off this machine unless the user says so."""

import os


def confine_dds_to_localhost() -> None:
    """Set ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless the user chose a range.

    Call before rclpy.init. To reach other hosts on purpose, export
    ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET (or ROS_STATIC_PEERS) before starting."""
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
