"""One run's motion judged after its start-up: where it settles, the drilling metrics of the
settled motion, whether it repeats, and (with the model at hand) whether it is chaotic.

    motion = judge_motion(trace.series(), MotionContext.of(params))
    motion.start, motion.metrics["ssi"], motion.kind       # 'periodic', 'chaotic', ...
    for line in motion.describe(): print(line)

`drill-sim run`, `drill-sim analyze` and the paper-claim tests all judge a run this way, so
their numbers agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.params import SimParams
from .attractor import PERIODIC_RESIDUAL, Periodicity, Settling, periodicity, settling
from .lyapunov import LyapunovEstimate
from .metrics import drilling_summary

STEADY_RANGE = 0.01      # settled bit-speed range below this share of the mean: no oscillation
MIN_SETTLED_SAMPLES = 10  # a settling time leaving fewer samples counts as not settled


@dataclass(frozen=True)
class MotionContext:
    """What the judgement needs to know of the model: mean top-drive speed (rad/s), the
    forcing period of a sinusoidal theta profile (s, None for constant speed), whether the
    pipe moves laterally, the radial clearance (m) and the whirl threshold (rad/s)."""

    theta: float
    forcing_period: float | None
    lateral: bool
    clearance: float
    whirl_speed_min: float

    @classmethod
    def of(cls, p: SimParams) -> MotionContext:
        return cls.from_mapping({k: getattr(p, k) for k in
                                 ("theta", "theta_amp", "theta_freq", "lateral", "lumped",
                                  "D_b", "D_p1", "whirl_speed_min")})

    @classmethod
    def from_mapping(cls, model: dict[str, Any], theta: float | None = None
                     ) -> MotionContext:
        """From model parameters by name (recording or trace metadata); missing ones take
        the SimParams defaults, `theta` (the recorded mean speed) overrides the parameter."""
        d = SimParams()
        get = lambda k: model.get(k, getattr(d, k))           # noqa: E731
        forced = float(get("theta_amp")) > 0.0 and float(get("theta_freq")) > 0.0
        return cls(float(get("theta") if theta is None else theta),
                   2.0 * math.pi / float(get("theta_freq")) if forced else None,
                   bool(get("lateral")) and not bool(get("lumped")),
                   (float(get("D_b")) - float(get("D_p1"))) / 2.0,
                   float(get("whirl_speed_min")))


@dataclass(frozen=True)
class Motion:
    """The judgement of one run (see module doc). `start` (s) is where the metrics begin and
    `start_reason` why there; `metrics` are metrics.drilling_summary over t >= start."""

    settling: Settling
    start: float
    start_reason: str
    periodicity: Periodicity
    lyapunov: LyapunovEstimate | None
    metrics: dict[str, float]
    steady: bool

    @property
    def kind(self) -> str:
        """'steady' (no oscillation), 'periodic', 'chaotic' (Lyapunov exponent above 0),
        'aperiodic' (does not repeat, no exponent or one that does not show chaos), or
        'too short' (too few cycles after settling to tell)."""
        if self.steady:
            return "steady"
        if self.periodicity.periodic:
            return "periodic"
        if self.lyapunov is not None and self.lyapunov.verdict == "chaotic":
            return "chaotic"
        if math.isnan(self.periodicity.residual):
            return "too short"
        return "aperiodic"

    def describe(self) -> list[str]:
        """Plain lines for a terminal or a report: start, settling, motion, exponent."""
        s, p = self.settling, self.periodicity
        lines = [f"metrics over t >= {self.start:.1f} s ({self.start_reason})"]
        if self.steady:
            lines.append("motion: steady, no oscillation of the bit speed after settling")
        elif math.isnan(p.residual):
            lines.append(f"motion: too few {p.section} after settling ({p.values}) to judge "
                         "periodicity; run longer")
        else:
            what = "periodic" if p.periodic else "does not repeat"
            lines.append(f"motion: {what}; {p.section} repeat every {p.terms} to "
                         f"{100 * p.residual:.2f} % of the bit-speed range (period "
                         f"{p.period_s:.3f} s, {p.values} values)")
        if self.lyapunov is not None:
            lines.append(self.lyapunov.describe())
        if not s.settled:
            lines.append(f"not settled: {s.reason}")
        return lines


def settling_signals(series: dict[str, np.ndarray], context: MotionContext
                     ) -> tuple[dict[str, np.ndarray], dict[str, float]]:
    """The series settling is judged on, with the least width of their tolerance: the bit
    speed (top-drive speed) and, with lateral motion, the wall penetration (clearance)."""
    signals = {"bit speed": series["phi2_dot"]}
    scales = {"bit speed": abs(context.theta)}
    if context.lateral:
        signals["wall penetration"] = series["penetration"]
        scales["wall penetration"] = context.clearance
    return signals, scales


def judge_motion(series: dict[str, np.ndarray], context: MotionContext,
                 skip: float | None = None, lyapunov: LyapunovEstimate | None = None
                 ) -> Motion:
    """Settle, measure and classify the motion of `series` (arrays by layout.SAMPLE_FIELDS
    name). `skip` (s from the first sample) replaces the settling time as the start of the
    metrics; without settling the metrics are over the last third."""
    t = np.asarray(series["t"], dtype=float)
    if t.size < 2:
        raise ValueError("too few samples to judge the motion")
    signals, scales = settling_signals(series, context)
    settled = settling(t, signals, scales=scales)
    if skip is not None:
        start, reason = float(t[0] + skip), f"start-up of {skip:g} s skipped as asked"
    elif settled.settled and np.count_nonzero(t >= settled.time) >= MIN_SETTLED_SAMPLES:
        start = settled.time
        reason = f"settled after {settled.time - t[0]:.1f} s, judged on the {settled.signal}"
    else:
        start = float(t[0] + 2.0 * (t[-1] - t[0]) / 3.0)
        reason = "not settled: the last third of the run" if not settled.settled else \
            "settled only at the end of the run: the last third"
    keep = t >= start
    if keep.sum() < 2:
        raise ValueError(f"no samples after t = {start:g} s (the run ends at {t[-1]:g} s)")
    part = {k: np.asarray(v)[keep] for k, v in series.items()}
    metrics = drilling_summary(part, context.whirl_speed_min)
    metrics["settling_time"] = settled.time
    bit = part["phi2_dot"]
    steady = bool(np.ptp(bit) < STEADY_RANGE * max(abs(float(np.mean(bit))), 1e-9))
    period = periodicity(t, series["phi2_dot"], start, context.forcing_period)
    metrics.update(periodicity_residual=period.residual, period=period.period_s)
    return Motion(settled, start, reason, period, lyapunov, metrics, steady)


__all__ = ["Motion", "MotionContext", "PERIODIC_RESIDUAL", "judge_motion", "settling_signals"]
