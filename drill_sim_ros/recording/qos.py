"""The `offered_qos_profiles` channel metadata of ROS 2 MCAP files.

rosbag2 (Humble and newer) reads a YAML list of profiles with integer policies and durations
as {sec, nsec}; `ros2 bag play` uses it to recreate the publishers' QoS.
"""

from __future__ import annotations

from dataclasses import dataclass

import yaml

@dataclass(frozen=True)
class QosProfile:
    """One offered QoS profile with the integer policy values of rmw (history 1 keep last,
    2 keep all; reliability 1 reliable, 2 best effort; durability 1 transient local,
    2 volatile; liveliness 1 automatic; 0 is the system default for each)."""

    history: int
    depth: int
    reliability: int
    durability: int
    deadline_ns: int = 0
    lifespan_ns: int = 0
    liveliness: int = 1
    liveliness_lease_duration_ns: int = 0
    avoid_ros_namespace_conventions: bool = False


def _duration(ns: int) -> dict[str, int]:
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def qos_yaml(profiles: list[QosProfile]) -> str:
    """The YAML text rosbag2 writes for a topic's offered profiles."""
    docs = []
    for p in profiles:
        docs.append({
            "history": p.history, "depth": p.depth, "reliability": p.reliability,
            "durability": p.durability, "deadline": _duration(p.deadline_ns),
            "lifespan": _duration(p.lifespan_ns), "liveliness": p.liveliness,
            "liveliness_lease_duration": _duration(p.liveliness_lease_duration_ns),
            "avoid_ros_namespace_conventions": p.avoid_ros_namespace_conventions})
    return yaml.safe_dump(docs, sort_keys=False)


def parse_qos_yaml(text: str) -> list[QosProfile]:
    """Profiles from `offered_qos_profiles` text; raises ValueError on anything malformed."""
    try:
        docs = yaml.safe_load(text) or []
        return [QosProfile(
            history=int(d["history"]), depth=int(d["depth"]),
            reliability=int(d["reliability"]), durability=int(d["durability"]),
            deadline_ns=_ns(d.get("deadline")), lifespan_ns=_ns(d.get("lifespan")),
            liveliness=int(d.get("liveliness", 1)),
            liveliness_lease_duration_ns=_ns(d.get("liveliness_lease_duration")),
            avoid_ros_namespace_conventions=bool(d.get("avoid_ros_namespace_conventions")))
            for d in docs]
    except (yaml.YAMLError, KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"malformed offered_qos_profiles: {exc}") from None


def _ns(d) -> int:
    if not d:
        return 0
    return int(d["sec"]) * 1_000_000_000 + int(d["nsec"])

