"""The driller's commands: validation, rate limits (a step becomes a ramp), and the watchdog.

No ROS here: the node feeds decoded fields and stamps in, and applies what comes out.

Safe state (watchdog): after the first valid command, if none arrives for `command_timeout`
wall seconds, the targets become top-drive speed 0, block velocity 0 and weight on bit 0; the
speed and WOB ramp down at their rate limits, the block stops at once. A new valid command
ends it.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

from .settings import RigSettings


@dataclass(frozen=True)
class Rejection:
    """Why a command was refused: the field, its value and the reason."""

    field: str
    value: float
    reason: str

    def __str__(self) -> str:
        return f"{self.field} = {self.value!r} refused: {self.reason}"


@dataclass(frozen=True)
class Setpoint:
    """What the top drive and the WOB system apply: theta (rad/s), V0 (m/s), W0 (N)."""

    theta: float
    v0: float
    w0: float


class CommandGate:
    """Accepts or refuses commands and turns accepted targets into rate-limited setpoints."""

    def __init__(self, settings: RigSettings, initial: Setpoint) -> None:
        self.settings = settings
        self.target = initial
        self.applied = initial
        self.rejected: Counter[str] = Counter()
        self.accepted = 0
        self.last_valid_wall: float | None = None
        self.watchdog_tripped = False
        self.watchdog_trips = 0

    def offer_top_drive(self, theta: float, v0: float, stamp_age: float | None
                        ) -> Rejection | None:
        """A cmd/top_drive: speed theta (rad/s), block velocity v0 (m/s); `stamp_age` (s) is
        how old its stamp is (None: unstamped)."""
        s = self.settings
        problem = (self._stale(stamp_age)
                   or _check("twist.angular.z (top-drive speed)", theta,
                             s.limits_min_top_drive_speed, s.limits_max_top_drive_speed, "rad/s")
                   or _check("twist.linear.z (block velocity)", v0, s.limits_min_block_velocity,
                             s.limits_max_block_velocity, "m/s"))
        if problem:
            return self._refuse(problem)
        self.target = Setpoint(theta, v0, self.target.w0)
        return None

    def offer_wob(self, w0: float, stamp_age: float | None) -> Rejection | None:
        """A cmd/wob: weight on bit w0 (N)."""
        problem = self._stale(stamp_age) or _check(
            "wrench.force.z (weight on bit)", w0, 0.0, self.settings.limits_max_wob, "N")
        if problem:
            return self._refuse(problem)
        self.target = Setpoint(self.target.theta, self.target.v0, w0)
        return None

    def mark_valid(self, wall_now: float) -> None:
        """Record a valid command at wall time `wall_now` (s, monotonic); ends a safe state."""
        self.accepted += 1
        self.last_valid_wall = wall_now
        self.watchdog_tripped = False

    def check_watchdog(self, wall_now: float) -> bool:
        """Trip the watchdog if commands stopped; True when it trips now."""
        timeout = self.settings.command_timeout
        if (timeout <= 0 or self.last_valid_wall is None or self.watchdog_tripped
                or wall_now - self.last_valid_wall <= timeout):
            return False
        self.watchdog_tripped = True
        self.watchdog_trips += 1
        self.target = Setpoint(0.0, 0.0, 0.0)
        return True

    def ramp(self, sim_dt: float) -> Setpoint:
        """Move the applied setpoint toward the target over `sim_dt` simulated seconds."""
        s = self.settings
        a, t = self.applied, self.target
        self.applied = Setpoint(_toward(a.theta, t.theta, s.limits_max_speed_rate * sim_dt),
                                t.v0, _toward(a.w0, t.w0, s.limits_max_wob_rate * sim_dt))
        return self.applied

    @property
    def ramping(self) -> bool:
        return self.applied != self.target

    def reset(self, initial: Setpoint) -> None:
        self.target = self.applied = initial
        self.watchdog_tripped = False
        self.last_valid_wall = None

    def _stale(self, stamp_age: float | None) -> Rejection | None:
        timeout = self.settings.command_timeout
        if stamp_age is not None and timeout > 0 and stamp_age > timeout:
            return Rejection("header.stamp", stamp_age, f"{stamp_age:.3f} s old, older than "
                             f"command_timeout = {timeout} s")
        return None

    def _refuse(self, problem: Rejection) -> Rejection:
        self.rejected[problem.field] += 1
        return problem


def _check(name: str, value: float, lo: float, hi: float, unit: str) -> Rejection | None:
    if not math.isfinite(value):
        return Rejection(name, value, "not a finite number")
    if not lo <= value <= hi:
        return Rejection(name, value, f"outside the limits [{lo}, {hi}] {unit}")
    return None


def _toward(current: float, target: float, max_step: float) -> float:
    if abs(target - current) <= max_step:
        return target
    return current + math.copysign(max_step, target - current)
