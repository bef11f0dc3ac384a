"""Mode flags from the core's running statistics, so that an event between two published
samples still raises its flag.

Each publish period the node reads the statistics of the steps since the previous read and
adds them here; the flags look back over a window of simulated time:
- bit_mode: the mode (1-5, Sec. 3.2) the bit spent the most time in over the last period;
- stick_slip: the bit stuck (mode 5) at some time in the window while also turning;
- bit_bounce: the bit left the rock (mode 4) at some time in the window;
- wall_contact: the pipe touched the wall during the last period;
- whirl: +1 (forward) / -1 (backward) when the pipe centre whirled in one direction for more
  than half of the window and at least three times as long as in the other; else 0.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from ..model.simulator import RunningStats


@dataclass(frozen=True)
class Flags:
    bit_mode: int
    stick_slip: bool
    bit_bounce: bool
    wall_contact: bool
    whirl: int


@dataclass(frozen=True)
class _Period:
    elapsed: float
    stick: float
    bounce: float
    turning: bool
    forward: float
    backward: float


class FlagTracker:
    """Keeps the statistics of the periods inside the window (simulated seconds)."""

    def __init__(self, window: float) -> None:
        self.window = window
        self._periods: deque[_Period] = deque()
        self._span = 0.0
        self._last: RunningStats | None = None

    def add(self, stats: RunningStats) -> None:
        if stats.steps == 0:
            return
        period = _Period(stats.elapsed, stats.stick_time, stats.bounce_time,
                         stats.bit_speed_max > 0.0, stats.forward_whirl_time,
                         stats.backward_whirl_time)
        self._periods.append(period)
        self._span += period.elapsed
        while self._periods and self._span - self._periods[0].elapsed >= self.window:
            self._span -= self._periods.popleft().elapsed
        self._last = stats

    def reset(self) -> None:
        self._periods.clear()
        self._span = 0.0
        self._last = None

    def flags(self) -> Flags:
        last = self._last
        if last is None:
            return Flags(0, False, False, False, 0)
        periods = self._periods
        stuck = any(p.stick > 0.0 for p in periods)
        turned = any(p.turning for p in periods)
        forward = sum(p.forward for p in periods)
        backward = sum(p.backward for p in periods)
        whirl = 0
        if forward > 0.5 * self._span and forward > 3 * backward:
            whirl = 1
        elif backward > 0.5 * self._span and backward > 3 * forward:
            whirl = -1
        mode = 1 + max(range(5), key=lambda i: last.time_in_mode[i])
        return Flags(mode, stuck and turned, any(p.bounce > 0.0 for p in periods),
                     last.contact_time > 0.0, whirl)
