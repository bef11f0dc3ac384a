"""The virtual rig around the drill-string model, without ROS: simulated time, the timer tick
with its wall-time budget, the command gate with its ramps and watchdog, the publishing
schedule, reset, pause and run-time parameter changes.

sim_node only translates: it hands decoded commands, parameter changes and service calls to a
`VirtualRig`, calls `tick()` from its timer and publishes what the rig gives its `RigOutput`
(as a gym bridge keeps its simulator behind one step call). Both clocks are injected, so the
timing is tested with fake clocks.

- Time: stamps are `epoch_ns` (the system clock when the rig was made) plus the simulated
  seconds since; a reset does not rewind them.
- Tick: the watchdog is checked, then the pacer says how many steps of dt the wall time since
  the previous tick owes at the real-time factor; they are stepped, publishing a sample every
  1 / publish_rate of simulated time, for at most BUDGET_SHARE of the timer period. Steps
  left over are carried to the next tick (the pacer's backlog bound still drops what is too
  old), so the node keeps answering services and parameters at any real-time factor and a
  machine too slow for it runs as fast as it can, and says so (`compute_limited`). When a
  tick spans at least one publish period, it runs up to the last publish instant it
  reaches and leaves the rest, less than a period, to the next tick
  (`pacing.aligned_steps`, `Pacer.defer`); the sample at its end is published at once. At
  the default rates each tick is then one model segment and one sample instead of two
  segments around the sample; simulated time trails the wall by that rest (under one
  publish period), and a sample is as old when published as it was before, when the tick
  ran past it.
- Command age: a stamp is judged against the rig's clock: the system clock, or with
  `sim_time_commands` (use_sim_time:=true) the simulated time the rig stamps and publishes
  on /clock.
- Lockstep (`lockstep.enabled`, rig/lockstep.py): the tick steps nothing; `step()` advances
  one `lockstep.period`, by request or on accepted commands; time starts at 0 s and command
  ages and the watchdog count simulated time.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from typing import Any

from ..model import layout as L
from ..model.params import SimParams
from ..model.simulator import Simulator
from .commands import CommandGate, Rejection, Setpoint, input_problem
from .drive import DRIVE_GAINS
from .flags import FlagTracker, Flags
from .io import RateWindow, RigEvent, RigOutput
from .lockstep import LockstepTrigger, lockstep_problem
from .parameter_changes import ParameterChanges
from .pacing import Pacer, aligned_steps
from .settings import RigSettings
from .string_profile import StringProfile

BUDGET_SHARE = 0.8           # share of the timer period one tick may compute, in every mode
RAMP_SEGMENT = 1e-3          # s of simulated time between setpoint updates while ramping
REFUSAL_REPORT_PERIOD = 1.0  # wall s between summaries of refused commands
BEHIND_REPORT_PERIOD = 10.0  # wall s between reports of falling behind real time
KEEPING_SHARE = 0.99         # an achieved factor at least this share of the target keeps it


RIG_READING: dict[str, Any] = dict(bounce_keeps_rock_surface=True)
"""What the rig runs over a paper preset unless told otherwise (docs/driller_console.md): rock
that was cut stays cut (docs/model.md, "Off bottom"), so pulling out of hole and running back
in meet the bottom where the bit left it. The paper presets pin the literal Eq. 12
(cases.PAPER_READING) for their figures; the rig's default preset never bounces, so the two
readings give it the same run."""


def rig_params(preset: SimParams) -> SimParams:
    """A preset's parameters as the rig runs them (RIG_READING applied)."""
    return preset.replace(**RIG_READING)


def configured_target(p: SimParams) -> Setpoint:
    """The inputs of a parameter set as a gate target."""
    return Setpoint(p.theta, p.v0, p.w0, p.theta_amp, p.theta_freq)


class VirtualRig(ParameterChanges):
    """The model with its gate, pacing, flags and publishing schedule (see module doc)."""

    def __init__(self, params: SimParams, settings: RigSettings,
                 output: RigOutput | None = None, *,
                 monotonic: Callable[[], float] = time.monotonic,
                 system_ns: Callable[[], int] = time.time_ns,
                 sim_time_commands: bool = False, well: Any = None) -> None:
        problem = input_problem(configured_target(params), settings)
        if problem:
            raise ValueError(f"{problem.field} = {problem.value:g}: {problem.reason}")
        lockstep = lockstep_problem(settings, params.dt)
        if lockstep:
            raise ValueError(lockstep)
        self.params, self.settings = params, settings
        self.well = well                     # the scenario's well path, None: the paper's hole
        self.output = output or RigOutput()
        self._monotonic, self._system_ns = monotonic, system_ns
        self.sim = Simulator(params, well=well)       # well: the scenario's well path
        self.sim.warm_up()
        self.gate = CommandGate(settings, configured_target(params))
        self.lockstep = LockstepTrigger(settings.lockstep_trigger, max(1, round(
            settings.lockstep_period / params.dt))) if settings.lockstep_enabled else None
        self.sim_time_commands = sim_time_commands or self.lockstep is not None
        self.pacer = Pacer(params.dt, settings.real_time_factor, settings.max_backlog,
                           settings.timer_period)
        self.flags = FlagTracker(settings.flag_window, settings.stick_slip_ssi)
        self.epoch_ns = 0 if self.lockstep else system_ns()
        self.paused = False
        self.compute_limited = False
        self.publish_steps = max(1, round(1.0 / (settings.publish_rate * params.dt)))
        self.profile = StringProfile.for_simulator(self.sim, params, well, settings)
        self.own_drive = {k: getattr(params, k) for k in DRIVE_GAINS}
        self._steps_to_publish = self._first_publish_countdown()
        self._lockstep_carry = 0             # steps a lockstep period ran beyond its own
        self._sim_before_reset = 0.0
        self._last_sample_ns = -1
        self._failure_reported = False
        self._last_flags: Flags | None = None
        self._last_flags_time = -math.inf
        now = monotonic()
        self._window = (now, 0.0, 0, 0)        # wall, sim time, ticks, budget-limited ticks
        self._refused = 0
        self._last_refusal: Rejection | None = None
        self._refusal_report_wall = now
        self._behind_report_wall = -math.inf

    # --- time ---------------------------------------------------------------------------------
    @property
    def sim_time(self) -> float:
        """Simulated seconds since the rig started (monotonic across resets)."""
        return self._sim_before_reset + self.sim.time

    def stamp_ns(self) -> int:
        return self.epoch_ns + int(round(self.sim_time * 1e9))

    def steps_left(self) -> int | None:
        """Steps of dt before `duration` of simulated time is reached (None: no duration)."""
        if self.settings.duration <= 0:
            return None
        return max(0, round((self.settings.duration - self.sim_time) / self.params.dt))

    @property
    def finished(self) -> bool:
        """The rig has run its `duration` of simulated time and steps no more."""
        return self.steps_left() == 0

    @property
    def sim_time_commands(self) -> bool:
        return self._sim_time_commands

    @sim_time_commands.setter
    def sim_time_commands(self, value: bool) -> None:
        lockstep = self.lockstep is not None
        self._sim_time_commands = bool(value) or lockstep
        self.gate.age_clock = ("simulated time (lockstep)" if lockstep else
                               "simulated time, use_sim_time is true" if value
                               else "system time")

    def _stamp_age(self, stamp_ns: int | None) -> float | None:
        if not stamp_ns:
            return None
        now = self.stamp_ns() if self._sim_time_commands else self._system_ns()
        return (now - stamp_ns) * 1e-9

    @property
    def state(self) -> str:
        if self.sim.status != L.STATUS_OK:
            return "stopped"
        return "paused" if self.paused else "running"

    # --- commands -----------------------------------------------------------------------------
    def command_top_drive(self, theta: float, v0: float, stamp_ns: int | None
                          ) -> Rejection | None:
        """A top-drive command (rad/s, m/s) stamped at `stamp_ns` (0 or None: unstamped)."""
        return self._settle(self.gate.offer_top_drive(theta, v0, self._stamp_age(stamp_ns)),
                            "top_drive")

    def command_wob(self, w0: float, stamp_ns: int | None) -> Rejection | None:
        """A weight-on-bit command (N)."""
        return self._settle(self.gate.offer_wob(w0, self._stamp_age(stamp_ns)), "wob")

    def _settle(self, rejection: Rejection | None, topic: str) -> Rejection | None:
        if rejection is None:
            self.gate.mark_valid(self._rig_clock())
            if self.lockstep is not None and self.lockstep.command_accepted(topic):
                self.step()
        else:
            self._refused += 1
            self._last_refusal = rejection
        return rejection

    def _rig_clock(self) -> float:
        """The clock of the watchdog and the flags' repeat: wall seconds (monotonic), simulated
        seconds in lockstep (so that everything a lockstep rig publishes, but the scene and
        /diagnostics, follows from simulated time alone)."""
        return self.sim_time if self.lockstep is not None else self._monotonic()

    def _first_publish_countdown(self) -> int:
        """Steps before the first sample: 0 (publish now), a whole period in lockstep (whose
        steps publish the instants after their start)."""
        return self.publish_steps if self.lockstep is not None else 0

    # --- lockstep -----------------------------------------------------------------------------
    def step(self, periods: int = 1) -> str | None:
        """Advance `periods` lockstep periods now, whatever the wall clock says, publishing
        every sample they cover (the last at their end). None, or why nothing was stepped."""
        if self.lockstep is None:
            return "not in lockstep (lockstep.enabled is false): the rig runs on the wall clock"
        if self.paused:
            return "paused: ~/pause false first"
        for _ in range(periods):
            if self.sim.status != L.STATUS_OK:
                return "the simulation has stopped; call ~/reset"
            if self.finished:
                return f"the run has reached duration = {self.settings.duration:g} s"
            self._check_watchdog(self.sim_time)
            want = self.lockstep.steps_per_period - self._lockstep_carry   # a string's
            self._lockstep_carry = self._run(self._capped(want), math.inf) - want  # overshoot
            if self._steps_to_publish <= 0:
                self._publish_due()
            self.lockstep.stepped()
        return None

    def state_report(self) -> str:
        """One line: the mode (playing / lockstep), simulated time, steps, state."""
        if self.lockstep is None:
            mode = f"playing at real-time factor {self.settings.real_time_factor:g}"
            steps = ""
        else:
            mode = f"lockstep (trigger {self.lockstep.trigger})"
            steps = (f", {self.lockstep.steps_taken} steps of "
                     f"{self.settings.lockstep_period:g} s")
        return f"{mode}: sim time {self.sim_time:.6f} s{steps}, {self.state}"

    # --- the tick -----------------------------------------------------------------------------
    def tick(self) -> None:
        """One timer tick (see module doc)."""
        start = self._monotonic()
        if self.lockstep is None:
            self._check_watchdog(start)
        self._report_refusals(start)
        if self.lockstep is not None or self.paused or self.sim.status != L.STATUS_OK \
                or self.finished:
            self.pacer.pause()
            return
        drops = self.pacer.stats.backlog_drops
        steps = self.pacer.steps_for_tick(start)
        deadline = start + BUDGET_SHARE * self.settings.timer_period
        if self.settings.real_time_factor > 0:
            steps = self._capped(self._aligned(steps))
            self.pacer.carry(steps - self._run(steps, deadline))
        else:
            self._run(self.steps_left(), deadline)
        if self.finished and self._steps_to_publish <= 0:
            self._publish()                       # the sample at the end of the run
        if self.pacer.stats.backlog_drops > drops:
            self._report_behind(start)
        self.pacer.record_work(self._monotonic() - start)

    def _capped(self, steps: int) -> int:
        left = self.steps_left()
        return steps if left is None else min(steps, left)

    def _check_watchdog(self, now: float) -> None:
        if self.gate.check_watchdog(now):
            self._event(logging.WARNING, "watchdog", "no valid command for command_timeout: "
                        "safe state (top drive and WOB ramp to 0, block stopped)")
            self._restore_drive()

    def _aligned(self, steps: int) -> int:
        """The tick's `steps` up to its last publish instant (module doc); the rest is owed
        to the next tick."""
        per_tick = round(self.settings.timer_period * self.settings.real_time_factor
                         / self.params.dt)
        moved = aligned_steps(steps, self._steps_to_publish, self.publish_steps, per_tick)
        self.pacer.defer(steps - moved)
        return moved

    def _run(self, steps: int | None, deadline: float) -> int:
        """Step `steps` steps (None: until the deadline), publishing at every publish instant
        (one reached at the end at once); stops at the wall-clock `deadline` after at least
        one segment. Returns steps done, or `steps` itself when the model stopped (nothing is
        carried then)."""
        dt = self.params.dt
        ramp_steps = max(1, round(RAMP_SEGMENT / dt))
        done = 0
        while steps is None or done < steps:
            if self._steps_to_publish <= 0:
                self._publish_due()
            n = self._steps_to_publish if steps is None else min(steps - done,
                                                                  self._steps_to_publish)
            if self.gate.ramping:
                n = min(n, ramp_steps)
            point = self.gate.ramp(n * dt, self.sim.time)
            self.sim.set_inputs(theta=point.theta, v0=point.v0, w0=point.w0, theta_amp=0.0)
            result = self.sim.advance(n)
            done += result.steps
            self._steps_to_publish -= result.steps
            if not result.ok:
                self._report_failure(result.message)
                return steps or done
            if steps is not None and done >= steps and self._steps_to_publish <= 0:
                self._publish_due()
            if self._monotonic() >= deadline:
                break
        return done

    def _publish_due(self) -> None:
        """Publish the sample due now and count to the next instant. An overshoot is carried
        (a string advances in whole string steps), so that samples keep publish_rate on
        average; the paper kernel never overshoots."""
        self._publish()
        self._steps_to_publish += self.publish_steps

    def _publish(self) -> None:
        values = self.sim.latest_array().tolist()
        self._last_sample_ns = self.stamp_ns()
        self.output.sample(self._last_sample_ns, values)
        if self.profile is not None and self.profile.due(self.sim_time):
            self.output.profile(self.stamp_ns(), self.profile.rows(self.sim))
        self.flags.add(self.sim.read_stats(), values[L.D_THETA], values[L.S_PHI2])
        flags = self.flags.flags()
        now = self._rig_clock()
        if flags != self._last_flags or now - self._last_flags_time >= \
                1.0 / self.settings.status_rate:
            self.output.flags(flags)
            self._last_flags, self._last_flags_time = flags, now

    def _restore_drive(self) -> None:
        """The safe state holds the PI drive with the gains the rig started with: a speed
        loop a controller softened (soft_torque's SoftSpeed form) lets the string unwind
        the quill backward at a set point of 0 once that controller is gone."""
        changed = {k: v for k, v in self.own_drive.items() if getattr(self.params, k) != v}
        if not changed or self.params.top_drive != "pi":
            return
        self.params = self.params.replace(**changed)
        self.sim.set_params(**changed)
        self._event(logging.WARNING, "drive", "safe state: drive gains back to the rig's own ("
                    + ", ".join(f"model.{k} = {v:g}" for k, v in changed.items()) + ")")

    def _event(self, level: int, kind: str, text: str) -> None:
        self.output.event(RigEvent(level, kind, text))

    def _report_failure(self, message: str) -> None:
        if not self._failure_reported:
            self._event(logging.ERROR, "failure", f"simulation stopped: {message}; call ~/reset")
            self._failure_reported = True

    def _report_refusals(self, now: float) -> None:
        if self._refused and now - self._refusal_report_wall >= REFUSAL_REPORT_PERIOD:
            self._event(logging.WARNING, "refused", (
                f"refused {self._refused} command(s) in the last "
                f"{now - self._refusal_report_wall:.1f} s (last: {self._last_refusal})"))
            self._refused = 0
            self._refusal_report_wall = now
        elif not self._refused:
            self._refusal_report_wall = now

    def _report_behind(self, now: float) -> None:
        if now - self._behind_report_wall < BEHIND_REPORT_PERIOD:
            return
        self._behind_report_wall = now
        s, stats = self.settings, self.pacer.stats
        why = (f"this machine cannot keep real_time_factor = {s.real_time_factor:g}: running "
               "as fast as it can" if self.compute_limited else
               f"fell behind real time by more than max_backlog = {s.max_backlog:g} s")
        self._event(logging.WARNING, "behind", (
            f"{why}; dropped the backlog ({stats.dropped_sim_time:.3f} s of simulated time "
            "skipped so far)"))

    def rate_window(self) -> RateWindow:
        """Simulated and wall time since the previous call (the diagnostics period); updates
        `compute_limited` (most ticks of the window ran out of their budget)."""
        now = self._monotonic()
        wall, sim, ticks, limited = self._window
        stats = self.pacer.stats
        window = RateWindow(self.sim_time - sim, now - wall)
        n, k = stats.ticks - ticks, stats.budget_limited - limited
        self._window = (now, self.sim_time, stats.ticks, stats.budget_limited)
        was, self.compute_limited = self.compute_limited, n > 0 and 2 * k > n
        if self.compute_limited and not was:
            self._event(logging.WARNING, "behind", self._limited_text(window))
        elif was and not self.compute_limited:
            self._event(logging.INFO, "behind", "keeping the real-time factor again")
        return window

    def _limited_text(self, window: RateWindow) -> str:
        """Most ticks ran out of their budget: clearly below the target, the machine cannot
        keep it; about at it (or above, catching up after a stall), it is near its limit."""
        target, achieved = self.settings.real_time_factor, window.real_time_factor
        if achieved < KEEPING_SHARE * target:
            return (f"this machine cannot keep real_time_factor = {target:g}: running as fast "
                    f"as it can (achieved {achieved:.3g})")
        return (f"most ticks used their whole compute budget to keep real_time_factor = "
                f"{target:g} (achieved {achieved:.3g} over the last {window.wall_seconds:.1f} s"
                f"{', catching up' if achieved > target else ''}): this machine is near its "
                "limit")

    # --- services -----------------------------------------------------------------------------
    def reset(self) -> str:
        """Back to the model's initial state; the gate keeps its safe state and operator.
        Stamps go on from the current one (one step later when a sample already has it)."""
        self._sim_before_reset += self.sim.time
        self.sim.reset()
        inputs = self.sim.inputs
        self.gate.restart(Setpoint(inputs["theta"], inputs["v0"], inputs["w0"]),
                          configured_target(self.params))
        self.flags.reset()
        self.pacer.pause()
        self._steps_to_publish = self._first_publish_countdown()
        if self._steps_to_publish <= 0 and self.stamp_ns() <= self._last_sample_ns:
            self._sim_before_reset += self.params.dt     # the new first sample's own stamp
        self._lockstep_carry = 0             # steps a lockstep period ran beyond its own
        self._failure_reported = False
        if self.gate.watchdog_tripped:
            return ("reset to the initial state; the safe state holds (targets zero) until a "
                    "valid command")
        if self.gate.armed:
            return "reset to the initial state; the operator's last command stays in force"
        return "reset to the initial state"

    def pause(self, paused: bool) -> str:
        self.paused = bool(paused)
        self.pacer.pause()
        return "paused" if self.paused else "running"
