"""An MCAP file as rosbag2_storage_mcap writes it: profile `ros2`, one `ros2msg` schema per
type (the full definition text), channels with `cdr` encoding and `offered_qos_profiles` /
`topic_type_hash` metadata, zstd chunks, statistics and indexes on close.

Small chunks and a flush at least every second keep a killed recording readable up to its
last second with a streaming reader (see `reader.py` and `drill-sim recover`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import BinaryIO

from mcap.writer import CompressionType, Writer

from .. import __version__
from .schemas import message_definition, type_hash

PROFILE = "ros2"
CHUNK_BYTES = 256 * 1024
METADATA_NAME = "drill_sim_ros"


class RecordingError(OSError):
    """The recording cannot be created or written; the message says why."""


def open_exclusive(path: Path) -> BinaryIO:
    """Create `path` for writing; never replaces an existing file."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return open(path, "xb")
    except FileExistsError:
        raise RecordingError(f"{path} exists; recordings are never overwritten") from None
    except OSError as exc:
        raise RecordingError(f"cannot create {path}: {exc.strerror or exc}") from None


class McapRecording:
    """Writes ROS 2 messages (already CDR-serialized) to a new MCAP file. Not thread-safe:
    one writer thread owns it."""

    def __init__(self, path: Path, metadata: dict | None = None,
                 chunk_bytes: int = CHUNK_BYTES) -> None:
        self.path = Path(path)
        self._file = open_exclusive(self.path)
        self._writer = Writer(self._file, chunk_size=chunk_bytes,
                              compression=CompressionType.ZSTD)
        self._writer.start(profile=PROFILE, library=f"drill_sim_ros {__version__}")
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self.messages = 0
        self.bytes = 0
        if metadata:
            self._writer.add_metadata(METADATA_NAME, {k: json.dumps(v) if not isinstance(v, str)
                                                      else v for k, v in metadata.items()})
        self._writer.flush()

    def channel(self, topic: str, type_name: str, qos_yaml: str) -> int:
        """The channel id of `topic`, registering its schema and channel on first use."""
        if topic in self._channels:
            return self._channels[topic]
        if type_name not in self._schemas:
            self._schemas[type_name] = self._writer.register_schema(
                name=type_name, encoding="ros2msg",
                data=message_definition(type_name).encode())
        self._channels[topic] = self._writer.register_channel(
            topic=topic, message_encoding="cdr", schema_id=self._schemas[type_name],
            metadata={"offered_qos_profiles": qos_yaml, "topic_type_hash": type_hash(type_name)})
        return self._channels[topic]

    def write(self, channel_id: int, log_time_ns: int, data: bytes,
              publish_time_ns: int | None = None) -> None:
        self._writer.add_message(channel_id=channel_id, log_time=log_time_ns, data=data,
                                 publish_time=log_time_ns if publish_time_ns is None
                                 else publish_time_ns)
        self.messages += 1
        self.bytes += len(data)

    def flush(self) -> None:
        """Close the current chunk and push it to the file."""
        self._writer.flush()

    def close(self) -> None:
        """Write the statistics, indexes and footer, and close the file."""
        if self._file.closed:
            return
        try:
            self._writer.finish()
        finally:
            self._file.close()
