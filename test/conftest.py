"""Test-suite set-up. DDS must never send a packet off this machine: discovery is confined to
localhost, and the suite uses its own domain so it does not talk to a user's running rig."""

import os

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", "87")
