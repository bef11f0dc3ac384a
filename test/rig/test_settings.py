"""Rig settings, their ROS names and the generated default config file."""

from pathlib import Path

import yaml

from drill_sim_ros.rig.settings import RIG_SPECS, RigSettings, field_name, ros_name

REPO = Path(__file__).resolve().parents[2]


def test_ros_names_round_trip():
    assert ros_name("limits_max_wob") == "limits.max_wob"
    assert ros_name("publish_rate") == "publish_rate"
    for name in RIG_SPECS:
        assert field_name(ros_name(name)) == name


def test_config_file_is_the_generated_one():
    from drill_sim_ros.ros.parameters import node_config_yaml
    assert (REPO / "config" / "sim_node.yaml").read_text() == node_config_yaml()


def test_config_file_values_are_valid_settings():
    doc = yaml.safe_load((REPO / "config" / "sim_node.yaml").read_text())
    params = doc["sim_node"]["ros__parameters"]
    flat = {k: v for k, v in params.items() if not isinstance(v, dict)}
    flat.update({f"limits_{k}": v for k, v in params["limits"].items()})
    assert RigSettings(**flat) == RigSettings()
