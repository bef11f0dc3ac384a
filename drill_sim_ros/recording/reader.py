"""Reading ROS 2 MCAP files front to back, so that a truncated or killed recording still
yields everything up to the damage (no index needed), and `recover` rewrites it whole."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from .. import __version__


@dataclass(frozen=True)
class RecordedMessage:
    topic: str
    schema: Schema
    channel: Channel
    log_time: int             # ns
    publish_time: int         # ns
    data: bytes               # CDR payload


@dataclass
class ReadReport:
    """What reading found: message count, and where and why it stopped early."""

    messages: int = 0
    bytes_read: int = 0       # file position reached (updated every 1000 messages and at end)
    complete: bool = False
    error: str = ""
    channels: dict[int, Channel] = field(default_factory=dict)
    schemas: dict[int, Schema] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)

    def describe(self, path: Path) -> str:
        if self.complete:
            return f"{path}: {self.messages} messages"
        return f"{path}: damaged or truncated after {self.messages} messages ({self.error})"


def read_messages(path: Path, topics: set[str] | None = None, report: ReadReport | None = None
                  ) -> Iterator[RecordedMessage]:
    """Every message of the file in file order (the writer's time order), optionally only of
    `topics`. Damage ends the iteration quietly; `report` says what happened."""
    report = report if report is not None else ReadReport()
    try:
        stream = open(Path(path), "rb")
    except OSError as exc:
        report.error = f"cannot open: {exc.strerror or exc}"
        return
    with stream:
        try:
            for record in StreamReader(stream).records:
                if isinstance(record, Schema):
                    report.schemas[record.id] = record
                elif isinstance(record, Channel):
                    report.channels[record.id] = record
                elif isinstance(record, Metadata):
                    report.metadata[record.name] = dict(record.metadata)
                elif isinstance(record, Message):
                    channel = report.channels.get(record.channel_id)
                    if channel is None:
                        continue
                    if topics is not None and channel.topic not in topics:
                        continue
                    report.messages += 1
                    if report.messages % 1000 == 0:
                        report.bytes_read = stream.tell()
                    yield RecordedMessage(channel.topic, report.schemas.get(channel.schema_id),
                                          channel, record.log_time, record.publish_time,
                                          record.data)
            report.complete = True
            report.bytes_read = stream.tell()
        except Exception as exc:      # truncated chunk, bad magic, CRC, decompression...
            report.error = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__


def recover(source: Path, target: Path) -> ReadReport:
    """Copy every readable message of `source` into a new, indexed file `target`."""
    report = ReadReport()
    with open(Path(target), "xb") as out:
        writer = Writer(out, compression=CompressionType.ZSTD)
        writer.start(profile="ros2", library=f"drill_sim_ros {__version__} recover")
        schema_ids: dict[int, int] = {}
        channel_ids: dict[int, int] = {}
        for msg in read_messages(source, report=report):
            ch = msg.channel
            if ch.id not in channel_ids:
                if ch.schema_id not in schema_ids:
                    s = msg.schema
                    schema_ids[ch.schema_id] = writer.register_schema(s.name, s.encoding,
                                                                      s.data)
                channel_ids[ch.id] = writer.register_channel(
                    ch.topic, ch.message_encoding, schema_ids[ch.schema_id], dict(ch.metadata))
            writer.add_message(channel_ids[ch.id], msg.log_time, msg.data, msg.publish_time)
        writer.finish()
    return report
