"""Measures of the motion a run settles on, not of its start-up: when it has settled, and
whether it then repeats.

    cycles = cycle_maxima(t, bit_speed)          # one maximum per oscillation cycle
    s = settling(t, [bit_speed, penetration])    # s.time: start of the settled motion (s)
    p = periodicity(t, bit_speed, start=s.time)  # p.residual ~ 0: periodic, p.period_s

Pure functions over sampled arrays (SI units), like metrics.py: they serve a simulated trace,
a recording or a field log. The chaos test (largest Lyapunov exponent) needs the model and is
in lyapunov.py.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

HYSTERESIS = 0.5          # crossing band around the mean, in standard deviations
SETTLE_TOLERANCE = 0.02   # of the signal's settled range
WINDOW_CYCLES = 5         # settling windows span this many oscillation cycles
PERIODIC_RESIDUAL = 0.01  # below: periodic (1 % of the signal's range)
MAX_PERIOD = 12           # longest period searched, in cycles or forcing periods
MIN_PERIODS = 4           # with fewer values than for this period: too short to tell
INTERMITTENT = 0.5        # windows doubled while their std varies more than this share


@dataclass(frozen=True)
class Cycles:
    """One maximum per oscillation cycle: `times` (s) and `values` of the maxima, refined
    by a parabola through the highest sample and its neighbours; `starts` (s) are the upward
    crossings that bound the cycles (one more than the maxima)."""

    times: np.ndarray
    values: np.ndarray
    starts: np.ndarray

    def __len__(self) -> int:
        return len(self.values)

    @property
    def period(self) -> float:
        """Median cycle duration (s); nan with fewer than two cycles."""
        return float(np.median(np.diff(self.starts))) if len(self.starts) > 2 else math.nan


def cycle_maxima(t: np.ndarray, x: np.ndarray, hysteresis: float = HYSTERESIS) -> Cycles:
    """The maximum of each oscillation cycle of `x`.

    A cycle runs from one upward crossing of the mean to the next, where a crossing counts
    only once the series has been below mean - h and then rises above mean + h (h =
    `hysteresis` standard deviations), so wiggles near the mean and secondary humps within a
    cycle do not start new cycles. Unlike "every local maximum of the samples", this gives
    one value per cycle at any sampling rate.
    """
    t, x = _finite_pair(t, x)
    empty = Cycles(np.zeros(0), np.zeros(0), np.zeros(0))
    if x.size < 3:
        return empty
    mean, band = float(np.mean(x)), hysteresis * float(np.std(x))
    if band <= 0.0:
        return empty
    side = np.where(x > mean + band, 1, np.where(x < mean - band, -1, 0))
    marked = np.flatnonzero(side)
    sides = side[marked]
    ups = marked[1:][(sides[1:] == 1) & (sides[:-1] == -1)]
    level = mean + band            # the crossing time, interpolated between two samples
    crossings = t[ups - 1] + (level - x[ups - 1]) * (t[ups] - t[ups - 1]) / (x[ups] - x[ups - 1])
    if ups.size < 2:
        return Cycles(np.zeros(0), np.zeros(0), crossings)
    peaks = [int(a + np.argmax(x[a:b])) for a, b in zip(ups[:-1], ups[1:], strict=True)]
    refined = [_parabola_peak(t, x, i) for i in peaks]
    return Cycles(np.array([p[0] for p in refined]), np.array([p[1] for p in refined]),
                  crossings)


def _parabola_peak(t: np.ndarray, x: np.ndarray, i: int) -> tuple[float, float]:
    """(time, value) of the vertex of the parabola through samples i-1, i, i+1, when it is a
    maximum between them; else sample i itself."""
    if i == 0 or i == x.size - 1:
        return float(t[i]), float(x[i])
    (t0, t1, t2), (y0, y1, y2) = t[i - 1:i + 2], x[i - 1:i + 2]
    s01, s12 = (y1 - y0) / (t1 - t0), (y2 - y1) / (t2 - t1)
    a = (s12 - s01) / (t2 - t0)
    if not a < 0.0:
        return float(t1), float(y1)
    vertex = 0.5 * (t0 + t1) - s01 / (2.0 * a)
    if not t0 <= vertex <= t2:
        return float(t1), float(y1)
    return float(vertex), float(y1 + (vertex - t1) * (s01 + a * (vertex - t0)))


@dataclass(frozen=True)
class Settling:
    """Where the start-up ends. `time` (s) is the start of the settled motion, nan when the
    record never settles (`settled` False, `reason` says why); `window` (s) is the length of
    the windows compared, `signal` the name (or index) of the series that settled last."""

    time: float
    settled: bool
    window: float
    signal: str
    reason: str = ""


def settling(t: np.ndarray, signals: Sequence[np.ndarray] | dict[str, np.ndarray],
             tolerance: float = SETTLE_TOLERANCE, scales: dict[str, float] | None = None
             ) -> Settling:
    """The time after which every signal is stationary: the latest settling time of them.

    The last third of the record gives each signal's settled band (its extent on the
    attractor: a point, a limit cycle's range or a chaotic spread), widened by `tolerance`
    times its width and by half the spread that the extremes of windows of `WINDOW_CYCLES`
    oscillation cycles have there (none for a limit cycle). The motion has settled once
    (a) no sample leaves the widened band any more (a decaying start-up excluded) and
    (b) every window reaches about as far, and varies about as much (standard deviation), as
    the windows of the last third do (a growing oscillation or a quiet spell excluded). It
    has not settled when the last third itself still drifts by more than the tolerance.
    `scales` (by signal name) sets a least width for the tolerance, in the
    signal's unit (e.g. the top-drive speed, the radial clearance), so that a motion that
    barely moves is not held to a fraction of its own tiny range.
    """
    named = signals if isinstance(signals, dict) else {str(i): s for i, s in enumerate(signals)}
    if not named:
        raise ValueError("settling needs at least one signal")
    t = np.asarray(t, dtype=float)
    pairs = {name: _finite_pair(t, x) for name, x in named.items()}
    periods = [cycle_maxima(*pair).period for pair in pairs.values()]
    slowest = max((p for p in periods if math.isfinite(p)), default=math.nan)
    results = [(name, _settling_one(*pair, tolerance, slowest, (scales or {}).get(name, 0.0)))
               for (name, pair) in pairs.items()]
    unsettled = [(n, r) for n, r in results if not r.settled]
    if unsettled:
        name, r = unsettled[0]
        return Settling(math.nan, False, r.window, name, f"{name}: {r.reason}")
    name, r = max(results, key=lambda item: item[1].time)
    return Settling(r.time, True, r.window, name)


def _settling_one(t: np.ndarray, x: np.ndarray, tolerance: float, period: float,
                  least_scale: float) -> Settling:
    """Settling of one signal with windows of WINDOW_CYCLES periods (the slowest of the
    signals compared, so that all are judged on the same time scale), doubled while the
    windows of the last third still differ widely in their standard deviation (bursts of an
    intermittent motion: longer windows average over them)."""
    if t.size < 10 or not t[-1] > t[0]:
        return Settling(math.nan, False, math.nan, "", "too few finite samples")
    span = float(t[-1] - t[0])
    window = WINDOW_CYCLES * period if math.isfinite(period) else span / 12
    window = min(max(window, 3 * float(np.median(np.diff(t)))), span / 6)
    tail = t >= t[0] + 2 * span / 3
    slack = tolerance * max(float(np.ptp(x[tail])), least_scale, 0.01 * float(np.ptp(x)),
                            1e-12)
    w = _Windows(t, x, window)
    while 2 * window <= span / 6 and _intermittent(w.spreads[w.reference], slack):
        window *= 2
        w = _Windows(t, x, window)
    ref = w.reference
    drift = _drift(w.starts[ref], w.means[ref], w.spreads[ref], slack)
    if drift:
        return Settling(math.nan, False, window, "", drift)
    # the band a settled window stays in: the tolerance, plus half the spread that the
    # window statistic has in the last third itself (nothing for a limit cycle)
    bands = [(v, v[ref].min() - slack - 0.5 * np.ptp(v[ref]),
              v[ref].max() + slack + 0.5 * np.ptp(v[ref]))
             for v in (w.highs, w.lows, w.spreads)]
    (_, _, hi_hi), (_, lo_lo, _), _ = bands
    out = np.flatnonzero((x < lo_lo) | (x > hi_hi))
    overshoot_end = float(t[min(out[-1] + 1, t.size - 1)]) if out.size else float(t[0])
    (highs, hi_lo, _), (lows, _, lo_hi), (spreads, sd_lo, _) = bands
    short = np.flatnonzero((highs < hi_lo) | (lows > lo_hi) | (spreads < sd_lo))
    undershoot_end = float(w.starts[short[-1]] + window) if short.size else float(t[0])
    return Settling(min(max(overshoot_end, undershoot_end), float(t[-1])), True, window, "")


def _intermittent(spreads: np.ndarray, slack: float) -> bool:
    """Whether windows of an oscillating signal differ widely in their standard deviation."""
    mean = float(np.mean(spreads))
    return mean > slack and float(np.ptp(spreads)) > INTERMITTENT * mean


class _Windows:
    """Overlapping windows (step a fifth of the length) of x(t): start times, maximum,
    minimum, mean, standard deviation, and which windows lie in the last third."""

    def __init__(self, t: np.ndarray, x: np.ndarray, window: float) -> None:
        self.starts = np.arange(t[0], t[-1] - window * 0.999, window / 5)
        bounds = np.searchsorted(t, np.column_stack((self.starts, self.starts + window)))
        bounds[:, 1] = np.maximum(bounds[:, 1], bounds[:, 0] + 1)
        self.highs = np.array([np.max(x[a:b]) for a, b in bounds])
        self.lows = np.array([np.min(x[a:b]) for a, b in bounds])
        self.means, self.spreads = _window_moments(x, bounds)
        third = t[0] + 2 * (t[-1] - t[0]) / 3
        self.reference = self.starts >= third - window * 1e-6
        if self.reference.sum() < 3:
            self.reference[-3:] = True


def _window_moments(x: np.ndarray, bounds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and standard deviation of x in each window [a, b) of `bounds`."""
    c1 = np.concatenate(([0.0], np.cumsum(x)))
    c2 = np.concatenate(([0.0], np.cumsum(x * x)))
    a, b = bounds[:, 0], bounds[:, 1]
    n = b - a
    mean = (c1[b] - c1[a]) / n
    return mean, np.sqrt(np.maximum((c2[b] - c2[a]) / n - mean * mean, 0.0))


def _drift(starts: np.ndarray, means: np.ndarray, spreads: np.ndarray, slack: float) -> str:
    """Why the windows of the last third are not stationary, or '': a straight line through
    their means or standard deviations changes over the last third by more than the slack
    plus three standard errors of that change (the windows overlap five-fold, which the
    error allows for)."""
    if starts.size < 3:
        return ""
    span = float(starts[-1] - starts[0])
    centred = starts - starts.mean()
    for name, values in (("window mean", means), ("window standard deviation", spreads)):
        slope = float(np.dot(centred, values - values.mean()) / np.dot(centred, centred))
        residual = values - values.mean() - slope * centred
        error = math.sqrt(5.0 * float(np.dot(residual, residual)) / (starts.size - 2)
                          / float(np.dot(centred, centred))) * span
        change = abs(slope) * span
        if change > slack + 3.0 * error:
            return (f"still drifting in the last third of the record ({name} changed by "
                    f"{change:.3g}, more than the tolerance {slack:.3g})")
    return ""


@dataclass(frozen=True)
class Periodicity:
    """How well the motion repeats after `start`.

    `residual`: min over k = 1..MAX_PERIOD of max |v[n+k] - v[n]| over the section values v,
    divided by the signal's range (about 0 for a periodic motion, 0.1 to 1 for chaos);
    `terms`: the k of the period (cycles or forcing periods), `period_s` its length in s;
    `section`: 'forcing period' (stroboscopic) or 'cycle maxima'; `values`: how many section
    values were compared. nan fields when there were too few values.
    """

    residual: float
    terms: int
    period_s: float
    section: str
    values: int

    @property
    def periodic(self) -> bool:
        return self.residual < PERIODIC_RESIDUAL


def stroboscopic(t: np.ndarray, x: np.ndarray, period: float, start: float | None = None
                 ) -> np.ndarray:
    """x once per forcing `period`, linearly interpolated at start + n period (a Poincare
    section of a periodically forced motion); start defaults to t[0]."""
    t, x = _finite_pair(t, x)
    if not (period > 0.0 and math.isfinite(period)):
        raise ValueError(f"period must be a positive number of seconds, got {period}")
    if t.size == 0:
        return np.zeros(0)
    marks = np.arange(t[0] if start is None else max(start, t[0]), t[-1], period)
    return np.interp(marks, t, x)


def repeat_residual(values: np.ndarray, scale: float, max_period: int = MAX_PERIOD
                    ) -> tuple[float, int]:
    """(residual, k): how far a sequence is from repeating every k terms, k <= max_period:
    min over k of max |v[n+k] - v[n]| / scale, and the smallest k within twice that minimum
    or within half of PERIODIC_RESIDUAL (a period-1 orbit also repeats every 2 terms,
    and sampling leaves differences that small). Fewer than 2 max_period + 2 values search
    shorter periods only; (nan, 0) with fewer than 2 MIN_PERIODS + 2 values."""
    v = np.asarray(values, dtype=float)
    max_period = min(max_period, (v.size - 2) // 2)     # each shift compared at least twice
    if max_period < MIN_PERIODS or not scale > 0.0:
        return math.nan, 0
    res = [float(np.max(np.abs(v[k:] - v[:-k]))) / scale for k in range(1, max_period + 1)]
    best = min(res)
    k = next(i for i, r in enumerate(res, start=1) if r <= max(2.0 * best, PERIODIC_RESIDUAL / 2))
    return best, k


def periodicity(t: np.ndarray, x: np.ndarray, start: float = -math.inf,
                forcing_period: float | None = None, max_period: int = MAX_PERIOD
                ) -> Periodicity:
    """Periodicity of x(t) after `start` (the settling time): from the stroboscopic section
    when the motion is driven with `forcing_period` (s), else from the cycle maxima.

    Only the later half of the section values counts (at least 2 max_period + 2 of them):
    a motion inside its settled band may still be closing in on an orbit of several cycles.
    """
    t, x = _finite_pair(t, x)
    keep = t >= start
    t, x = t[keep], x[keep]
    scale = float(np.ptp(x)) if x.size else math.nan
    if forcing_period:
        values = stroboscopic(t, x, forcing_period)
        later = values[_later_half(values.size, max_period):]
        residual, k = repeat_residual(later, scale, max_period)
        return Periodicity(residual, k, k * forcing_period if k else math.nan,
                           "forcing period", later.size)
    cycles = cycle_maxima(t, x)
    first = _later_half(len(cycles), max_period)
    values, times = cycles.values[first:], cycles.times[first:]
    residual, k = repeat_residual(values, scale, max_period)
    period = float(np.mean(times[k:] - times[:-k])) if k else math.nan
    return Periodicity(residual, k, period, "cycle maxima", values.size)


def _later_half(n: int, max_period: int) -> int:
    """Index of the first of the later half of n values, keeping at least 2 max_period + 2."""
    return max(0, min(n // 2, n - (2 * max_period + 2)))


def _finite_pair(t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.shape != x.shape:
        raise ValueError(f"time and signal differ in length ({t.size} vs {x.size})")
    ok = np.isfinite(t) & np.isfinite(x)
    return (t, x) if ok.all() else (t[ok], x[ok])
