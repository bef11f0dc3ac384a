"""Recording off the simulation's path: a bounded queue and one writer thread.

The producer (sim_node's timer) only enqueues serialized messages; when the queue is full a
message is dropped and counted, never waited for. A write error (disk full) stops the
recording, keeps what was written readable and is reported; the simulation goes on.
"""

from __future__ import annotations

import queue
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from .writer import McapRecording

QUEUE_LIMIT = 200_000        # messages, about 20 s of the node's output
FLUSH_PERIOD = 0.5           # s of wall time between chunk flushes (SIGKILL loses less)


@dataclass
class RecorderStats:
    queued: int = 0
    written: int = 0
    dropped: int = 0
    bytes: int = 0
    error: str = ""


class BackgroundRecorder:
    """Owns an McapRecording and writes it from its own thread."""

    def __init__(self, path: Path, metadata: dict | None = None,
                 queue_limit: int = QUEUE_LIMIT, flush_period: float = FLUSH_PERIOD) -> None:
        self.recording = McapRecording(path, metadata)     # raises RecordingError
        self.path = self.recording.path
        self.stats = RecorderStats()
        self._queue: queue.Queue = queue.Queue(maxsize=queue_limit)
        self._flush_period = flush_period
        self._thread = threading.Thread(target=self._run, name="mcap-recorder", daemon=True)
        self._thread.start()

    def submit(self, topic: str, type_name: str, qos_yaml: str, log_time_ns: int,
               data: bytes) -> None:
        """Queue one serialized message; drops (and counts) it when the queue is full."""
        if self.stats.error:
            return
        try:
            self._queue.put_nowait((topic, type_name, qos_yaml, log_time_ns, data))
            self.stats.queued += 1
        except queue.Full:
            self.stats.dropped += 1

    def close(self, timeout: float = 30.0) -> None:
        """Write everything queued, then the summary; idempotent."""
        if self._thread.is_alive():
            self._queue.put(None)
            self._thread.join(timeout)
        try:
            self.recording.close()
        except OSError as exc:
            self.stats.error = self.stats.error or f"closing {self.path}: {exc}"

    def _run(self) -> None:
        last_flush = time.monotonic()
        try:
            while True:
                try:
                    item = self._queue.get(timeout=self._flush_period)
                except queue.Empty:
                    item = False
                if item is None:
                    return
                if item:
                    self._write(*item)
                if time.monotonic() - last_flush >= self._flush_period:
                    self.recording.flush()
                    last_flush = time.monotonic()
        except Exception as exc:      # disk full, I/O error: stop recording, keep the sim
            self.stats.error = f"recording to {self.path} stopped: {exc}"

    def _write(self, topic: str, type_name: str, qos_yaml: str, log_time_ns: int,
               data: bytes) -> None:
        channel = self.recording.channel(topic, type_name, qos_yaml)
        self.recording.write(channel, log_time_ns, data)
        self.stats.written += 1
        self.stats.bytes += len(data)
