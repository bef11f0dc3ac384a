"""A controller in closed loop with the model, in-process (no ROS): the loop the controller
node runs over DDS, at a control rate, with the rig's command gate between them.

    run = run_closed_loop(params, "ztorque", duration=60.0)
    run.metrics.ssi, run.metrics.stick_fraction, run.metrics.mean_rop
    run.metrics.peak_motor_torque, run.trace            # samples at the control rate

Each control period (default 10 ms, the rig's 100 Hz publishing): the controller reads the
latest sample, its command passes the gate (the rig's limits and rate limits, RigSettings;
None: no gate), and the model advances one period with it. `drive_params()` are applied once
before the first period. The gate ramps once per period here (the node ramps in 1 ms
segments), so a ramp differs from the node's by less than a period.

For an ensemble (one compiled call per period for every member), keep a `ControlLoop` per
member and call its `update()` before each `Ensemble.advance(loop.steps)`; see
`run_ensemble_closed_loop`. `ControlMetrics` accumulates the measures over a window.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..model import layout as L
from ..model.ensemble import Ensemble
from ..model.params import SimParams
from ..model.simulator import RunningStats, Simulator
from .commands import CommandGate, Setpoint
from .controllers import TopDriveController, make_controller
from .settings import RigSettings

CONTROL_PERIOD = 0.01        # s: the controller node acts on every sample, 100 Hz
DEFAULT_GATE = RigSettings()


@dataclass(frozen=True)
class LoopMetrics:
    """Measures of a closed-loop window (SI units)."""

    ssi: float                # (max - min) / (2 mean) of the bit speed, every step
    stick_fraction: float     # share of the time stuck (mode 5)
    off_bottom_fraction: float
    mean_rop: float           # m/s: hole depth gained / time (never negative)
    mean_bit_speed: float     # rad/s: the bit's turn / time
    peak_motor_torque: float  # N m: max |motor_torque| over the samples
    duration: float           # s measured


@dataclass
class ControlMetrics:
    """Accumulates LoopMetrics period by period: add(stats, sample) after each advance."""

    elapsed: float = 0.0
    stick: float = 0.0
    off_bottom: float = 0.0
    bit_min: float = math.inf
    bit_max: float = -math.inf
    peak_torque: float = 0.0
    _start: tuple[float, float] | None = field(default=None, repr=False)
    _end: tuple[float, float] = (0.0, 0.0)

    @property
    def started(self) -> bool:
        return self._start is not None

    def begin(self, sample: np.ndarray) -> None:
        """The state at the start of the window (a sample array in SAMPLE_FIELDS order)."""
        self._start = self._end = (sample[L.S_PHI2], sample[L.S_HOLE])

    def add(self, stats: RunningStats, sample: np.ndarray) -> None:
        if self._start is None:
            raise ValueError("call begin() with the sample at the start of the window")
        if stats.steps == 0:
            return
        self.elapsed += stats.elapsed
        self.stick += stats.stick_time
        self.off_bottom += stats.off_bottom_time
        self.bit_min = min(self.bit_min, stats.bit_speed_min)
        self.bit_max = max(self.bit_max, stats.bit_speed_max)
        self.peak_torque = max(self.peak_torque, abs(sample[L.D_TMOTOR]))
        self._end = (sample[L.S_PHI2], sample[L.S_HOLE])

    def result(self) -> LoopMetrics:
        if self._start is None or self.elapsed <= 0:
            nan = math.nan
            return LoopMetrics(nan, nan, nan, nan, nan, nan, 0.0)
        t = self.elapsed
        mean = (self._end[0] - self._start[0]) / t
        ssi = (self.bit_max - self.bit_min) / (2 * mean) if mean > 0 else math.nan
        return LoopMetrics(ssi, self.stick / t, self.off_bottom / t,
                           (self._end[1] - self._start[1]) / t, mean, self.peak_torque, t)


class ControlLoop:
    """One rig's controller and gate; `update()` sets the model's input for the next period."""

    def __init__(self, sim: Simulator, controller: TopDriveController,
                 target_speed: float | None = None, control_period: float = CONTROL_PERIOD,
                 gate: RigSettings | None = DEFAULT_GATE) -> None:
        p = sim.params
        self.sim, self.controller = sim, controller
        self.target_speed = p.theta if target_speed is None else target_speed
        self.steps = max(1, round(control_period / p.dt))
        self.period = self.steps * p.dt
        drive = controller.drive_params()
        if drive:
            sim.set_params(**drive)
        inputs = sim.inputs
        self.gate = None if gate is None else CommandGate(
            gate, Setpoint(inputs["theta"], inputs["v0"], inputs["w0"]))
        self.last_command = math.nan

    def update(self) -> float:
        """The controller's command for the latest sample, through the gate, set as the
        model's theta for the next period; returns the theta applied (rad/s)."""
        sim = self.sim
        command = self.controller.command(self.target_speed, sim.latest(), sim.time)
        self.last_command = command
        theta = command
        if self.gate is not None:
            self.gate.offer_top_drive(command, sim.inputs["v0"], None)
            theta = self.gate.ramp(self.period).theta
        sim.set_inputs(theta=theta)
        return theta


@dataclass(frozen=True)
class ClosedLoopRun:
    law: str
    metrics: LoopMetrics      # over the measured window (after `settle`)
    trace: np.ndarray         # samples (rows x layout.N_SAMPLE) of the window, control rate
    commands: np.ndarray      # the controller's command per row (rad/s), before the gate
    status: int               # layout.STATUS_*
    message: str


def run_closed_loop(params: SimParams, law: str | TopDriveController = "none",
                    duration: float = 60.0, *, settle: float | None = None,
                    target_speed: float | None = None, control_period: float = CONTROL_PERIOD,
                    gate: RigSettings | None = DEFAULT_GATE, keep_trace: bool = True,
                    **settings) -> ClosedLoopRun:
    """Run the model of `params` for `duration` s under a controller (a law name, tuned by
    make_controller with `settings`, or a controller) at `target_speed` (default params.theta);
    metrics and trace cover the time after `settle` (default duration / 2)."""
    controller = make_controller(law, params, **settings) if isinstance(law, str) else law
    sim = Simulator(params)
    loop = ControlLoop(sim, controller, target_speed, control_period, gate)
    settle = duration / 2 if settle is None else settle
    metrics, rows, commands = ControlMetrics(), [], []
    sim.read_stats()
    while sim.time < duration - 0.5 * loop.period:
        loop.update()
        measuring = sim.time >= settle - 0.5 * loop.period
        if measuring and not metrics.started:
            metrics.begin(sim.latest_array())
        result = sim.advance(loop.steps)
        stats = sim.read_stats()
        if measuring:
            sample = sim.latest_array()
            metrics.add(stats, sample)
            if keep_trace:
                rows.append(sample)
                commands.append(loop.last_command)
        if not result.ok:
            break
    trace = np.array(rows) if rows else np.zeros((0, L.N_SAMPLE))
    return ClosedLoopRun(controller.law, metrics.result(), trace, np.array(commands),
                         sim.status, sim.status_message())


def run_ensemble_closed_loop(params: Sequence[SimParams], controllers: Sequence[
        TopDriveController], duration: float, *, settle: float | None = None,
        target_speeds: Sequence[float | None] | None = None,
        control_period: float = CONTROL_PERIOD, gate: RigSettings | None = DEFAULT_GATE
        ) -> list[LoopMetrics]:
    """The same loop for many rigs at once: one compiled `Ensemble.advance` per control period
    for every member, each member's controller called with its own latest sample. Returns each
    member's metrics after `settle` (default duration / 2); no traces."""
    ens = Ensemble(params)
    targets = target_speeds or [None] * len(ens)
    loops = [ControlLoop(sim, c, t, control_period, gate)
             for sim, c, t in zip(ens.members, controllers, targets)]
    steps, period = loops[0].steps, loops[0].period
    settle = duration / 2 if settle is None else settle
    metrics = [ControlMetrics() for _ in loops]
    ens.read_stats()
    t = 0.0
    while t < duration - 0.5 * period:
        for loop in loops:
            if loop.sim.status == L.STATUS_OK:
                loop.update()
        measuring = t >= settle - 0.5 * period
        if measuring and not metrics[0].started:
            for m, sim in zip(metrics, ens.members):
                m.begin(sim.latest_array())
        ens.advance(steps)
        stats = ens.read_stats()
        if measuring:
            for m, s, sim in zip(metrics, stats, ens.members):
                m.add(s, sim.latest_array())
        t += period
    return [m.result() for m in metrics]
