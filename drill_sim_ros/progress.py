"""A dependency-free progress bar on stderr for long offline runs."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class ProgressBar:
    """Shows `done / total` after `delay` s of wall time; redraws in place on a terminal and
    prints a line every 10 % otherwise."""

    def __init__(self, total: float, enabled: bool = True, delay: float = 2.0,
                 unit: str = "s", stream: TextIO | None = None) -> None:
        self.total = total
        self.enabled = enabled
        self.delay = delay
        self.unit = unit
        self.stream = stream or sys.stderr
        self._start = time.monotonic()
        self._shown = False
        self._last_decile = -1

    def update(self, done: float, total: float | None = None) -> None:
        if not self.enabled:
            return
        total = total or self.total
        elapsed = time.monotonic() - self._start
        if elapsed < self.delay:
            return
        frac = min(done / total, 1.0) if total else 1.0
        text = self.text(done, total, elapsed)
        if self.stream.isatty():
            self.stream.write("\r" + text)
        elif int(frac * 10) > self._last_decile:
            self._last_decile = int(frac * 10)
            self.stream.write(text + "\n")
        self.stream.flush()
        self._shown = True

    def text(self, done: float, total: float, elapsed: float) -> str:
        """The bar's line for `done` of `total` after `elapsed` s of wall time."""
        frac = min(done / total, 1.0) if total else 1.0
        eta = elapsed * (1 - frac) / frac if frac > 0 else float("inf")
        return (f"{self._bar(frac)} {100 * frac:5.1f} % {done:.1f}/{total:.1f} {self.unit} "
                f"elapsed {elapsed:.0f} s, eta {eta:.0f} s")

    def close(self) -> None:
        if self._shown and self.stream.isatty():
            self.stream.write("\n")
            self.stream.flush()

    @staticmethod
    def _bar(frac: float, width: int = 30) -> str:
        filled = int(round(frac * width))
        return "[" + "#" * filled + "-" * (width - filled) + "]"
