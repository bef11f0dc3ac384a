"""Load a ROS 2 MCAP recording into arrays, without ROS: payloads are decoded from the
schemas stored in the file (mcap_ros2), so recordings of other writers load as well.

    rec = load("recordings/drill_20261213T005318Z.mcap")
    bit = rec.topics["/mwd/bit_twist"]
    bit.t, bit.fields["twist.angular.z"]          # s since the first message, rad/s
    state = rec.state()                           # every /mwd/state entry by name
"""

from __future__ import annotations

import json
from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from mcap_ros2.decoder import DecoderFactory

from ..recording.reader import ReadReport, read_messages

STATE_TOPIC = "/mwd/state"


@dataclass
class TopicSeries:
    """One topic: time in seconds since the recording's first message, and every field."""

    topic: str
    type_name: str
    t: np.ndarray
    log_time_ns: np.ndarray
    fields: dict[str, np.ndarray] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.t)


@dataclass
class Recording:
    path: Path
    start_ns: int
    topics: dict[str, TopicSeries]
    report: ReadReport
    metadata: dict[str, Any]

    def state(self) -> dict[str, np.ndarray]:
        """/mwd/state as arrays named by its layout label (layout.SAMPLE_FIELDS). 't' is the
        recording time (s since the first message, monotonic across resets); the model's own
        time, which ~/reset restarts, is 't_model'. Empty if the topic was not recorded."""
        series = self.topics.get(STATE_TOPIC)
        if series is None or "data" not in series.fields:
            return {}
        labels = str(series.fields["layout.dim.0.label"][0]).split(",")
        data = np.asarray(series.fields["data"], dtype=float)
        out = {name: data[:, i] for i, name in enumerate(labels) if i < data.shape[1]}
        out["t_model"] = out.get("t", series.t)
        out["t"] = series.t
        return out


def flatten(obj: Any, prefix: str = "") -> dict[str, Any]:
    """A decoded message as {dotted.field.path: value}; numeric sequences stay sequences,
    sequences of messages are numbered (layout.dim.0.label)."""
    slots = getattr(type(obj), "__slots__", None)
    if slots is None:
        return {prefix: obj}
    out: dict[str, Any] = {}
    for name in slots:
        value = getattr(obj, name)
        path = f"{prefix}.{name}" if prefix else name
        if isinstance(value, (list, tuple)) and value and hasattr(type(value[0]), "__slots__"):
            for i, item in enumerate(value):
                out.update(flatten(item, f"{path}.{i}"))
        else:
            out.update(flatten(value, path))
    return out


ProgressCallback = Callable[[int, int], None]     # (bytes read, total bytes)


def load(path: str | Path, topics: set[str] | None = None,
         progress: ProgressCallback | None = None) -> Recording:
    """Every message of the file (or of `topics`) decoded into arrays. A damaged file loads
    up to the damage; `Recording.report` says where it stopped."""
    path = Path(path)
    report = ReadReport()
    decoders: dict[int, Callable] = {}
    factory = DecoderFactory()
    rows: dict[str, list[dict]] = defaultdict(list)
    times: dict[str, list[int]] = defaultdict(list)
    types: dict[str, str] = {}
    total = path.stat().st_size if path.exists() else 0
    for count, msg in enumerate(read_messages(path, topics, report)):
        decode = decoders.get(msg.channel.id)
        if decode is None:
            decode = decoders[msg.channel.id] = factory.decoder_for(
                msg.channel.message_encoding, msg.schema)
            types[msg.topic] = msg.schema.name if msg.schema else ""
        if decode is None:
            continue
        rows[msg.topic].append(flatten(decode(msg.data)))
        times[msg.topic].append(msg.log_time)
        if progress is not None and count % 5000 == 0:
            progress(report.bytes_read, total)
    start = min((t[0] for t in times.values()), default=0)
    series = {topic: _series(topic, types[topic], times[topic], rows[topic], start)
              for topic in rows}
    meta = {k: _json_or_text(v) for k, v in report.metadata.get("drill_sim_ros", {}).items()}
    return Recording(path, start, series, report, meta)


def _series(topic: str, type_name: str, log_ns: list[int], rows: list[dict], start: int
            ) -> TopicSeries:
    ns = np.asarray(log_ns, dtype=np.int64)
    out = TopicSeries(topic, type_name, (ns - start) * 1e-9, ns)
    for key in rows[0]:
        values = [r.get(key) for r in rows]
        try:
            out.fields[key] = np.asarray(values)
        except ValueError:                 # ragged sequences
            out.fields[key] = np.asarray(values, dtype=object)
    return out


def _json_or_text(value: str) -> Any:
    try:
        return json.loads(value)
    except ValueError:
        return value
