"""Real-time pacing: how many steps a timer tick owes, with a bounded backlog.

At a real-time factor r > 0 each tick owes r times the wall time since the previous tick, in
whole steps of dt (the remainder carries over). When the simulation has fallen behind by more
than `max_backlog` wall seconds (a slow tick, a paused process), the excess is dropped and
counted instead of being caught up: the simulation never spirals. A tick computes for at most
its budget (a share of the timer period, decided by the caller): the steps it had no time for
are carried to the next tick (`carry`), so a machine too slow for r runs as fast as it can and
the backlog bound still holds; steps run beyond those owed (an N-element string advances in
whole string steps) are taken off the next tick's. At r = 0 (free run) a tick owes as many
steps as fit in its budget.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

LATENESS_WINDOW = 6000  # ticks kept for the lateness percentiles (a minute at 100 Hz)
STEP_ROUNDING = 1e-6   # a step owed to within this fraction counts (0.01 / 1e-5 = 999.99...)


@dataclass
class PacerStats:
    ticks: int = 0
    overruns: int = 0            # ticks whose work took longer than the timer period
    budget_limited: int = 0      # ticks that ran out of their compute budget with steps owed
    backlog_drops: int = 0       # times the backlog was dropped
    dropped_sim_time: float = 0.0   # simulated seconds skipped by drops
    lateness: deque = field(default_factory=lambda: deque(maxlen=LATENESS_WINDOW))

    def lateness_percentiles(self) -> tuple[float, float]:
        """(p50, p99) of how late the recent ticks started after the previous one plus the
        timer period, in seconds; nan before two ticks."""
        if not self.lateness:
            return float("nan"), float("nan")
        p50, p99 = np.percentile(np.fromiter(self.lateness, float), [50, 99])
        return float(p50), float(p99)


class Pacer:
    def __init__(self, dt: float, real_time_factor: float, max_backlog: float,
                 timer_period: float) -> None:
        self.dt = dt
        self.real_time_factor = real_time_factor
        self.max_backlog = max_backlog
        self.timer_period = timer_period
        self.owed = 0.0               # simulated seconds not yet stepped
        self.stats = PacerStats()
        self._last_wall: float | None = None

    def steps_for_tick(self, wall_now: float) -> int:
        """Steps owed at wall time `wall_now` (s, monotonic); 0 on the first tick."""
        self.stats.ticks += 1
        last, self._last_wall = self._last_wall, wall_now
        if last is not None:
            self.stats.lateness.append(wall_now - last - self.timer_period)
        if last is None or self.real_time_factor <= 0:
            return 0
        self.owed += (wall_now - last) * self.real_time_factor
        limit = (self.max_backlog + self.timer_period) * self.real_time_factor
        if self.owed > limit:
            keep = self.timer_period * self.real_time_factor
            self.stats.backlog_drops += 1
            self.stats.dropped_sim_time += self.owed - keep
            self.owed = keep
        steps = max(0, int(self.owed / self.dt + STEP_ROUNDING))   # owed < 0: an overshoot
        self.owed -= steps * self.dt                                # not yet worked off
        return steps

    def carry(self, steps: int) -> None:
        """Owe `steps` the tick had no time for to the next tick; negative `steps` (a string
        advances in whole string steps, beyond what the tick owed) make it owe less."""
        self.owed += steps * self.dt
        if steps > 0:
            self.stats.budget_limited += 1

    def defer(self, steps: int) -> None:
        """Owe `steps` to the next tick by choice, to end a tick at a publish instant
        (aligned_steps): as `carry`, but not a budget limit."""
        self.owed += steps * self.dt

    def record_work(self, seconds: float) -> None:
        """How long the tick's work took (wall s): counts an overrun past the timer period."""
        if seconds > self.timer_period:
            self.stats.overruns += 1

    def pause(self) -> None:
        """Forget the wall time while paused, so resuming owes nothing."""
        self._last_wall = None
        self.owed = 0.0


def aligned_steps(steps: int, to_instant: int, period: int, per_tick: float) -> int:
    """Steps a tick that owes `steps` runs so that it ends at a publish instant: up to the
    last instant it reaches, where instants come `to_instant` steps from now (<= 0: one is
    due now) and every `period` steps after; the rest (less than a period) is left to the
    next tick. Unchanged when a tick of `per_tick` steps spans less than a period (a tick
    would often reach no instant) or when it reaches none."""
    if steps <= 0 or period > per_tick:
        return steps
    first = to_instant if to_instant > 0 else to_instant + period
    if steps < first:
        return steps
    return first + (steps - first) // period * period
