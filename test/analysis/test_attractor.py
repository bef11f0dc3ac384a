"""Settling, cycle maxima, periodicity and the Lyapunov exponent on signals and systems with
known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drill_sim_ros.analysis import attractor as A
from drill_sim_ros.analysis.lyapunov import LyapunovEstimate, benettin


def limit_cycle(t: np.ndarray) -> np.ndarray:
    """A period-4 s oscillation with a harmonic (two humps per cycle, one above the mean)."""
    w = 2 * math.pi / 4.0
    return 8.0 + 3.0 * np.sin(w * t) + 0.8 * np.sin(3 * w * t + 0.4)


@pytest.mark.parametrize("rate", [7.3, 25.0, 1000.0])
def test_limit_cycle_gives_one_maximum_per_cycle_and_zero_residual_at_any_rate(rate):
    t = np.arange(0.0, 200.0, 1.0 / rate)
    x = limit_cycle(t)
    cycles = A.cycle_maxima(t, x)
    assert len(cycles) in (48, 49)             # whole cycles between crossings
    assert cycles.period == pytest.approx(4.0, rel=2e-3)
    p = A.periodicity(t, x)
    assert p.terms == 1 and p.period_s == pytest.approx(4.0, rel=2e-3)
    # 7.3 samples per second is 29 per cycle: the parabola through the top samples still
    # finds the maximum to 0.3 % of the range
    assert p.residual < (4e-3 if rate < 10 else 1e-5)
    assert p.periodic


def test_every_local_maximum_would_count_the_humps():
    t = np.arange(0.0, 200.0, 1e-3)
    x = limit_cycle(t)
    local = np.flatnonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]))
    assert local.size > 1.5 * len(A.cycle_maxima(t, x))


def test_period_two_orbit_is_found_with_its_period():
    t = np.arange(0.0, 300.0, 0.01)
    x = np.sin(2 * math.pi * t / 3.0) * (1.0 + 0.3 * np.cos(math.pi * t / 3.0))
    p = A.periodicity(t, x)
    assert p.terms == 2 and p.period_s == pytest.approx(6.0, rel=1e-3)
    assert p.residual < 1e-4


def test_stroboscopic_section_of_a_forced_response():
    t = np.arange(0.0, 100.0, 3e-3)
    x = 2.0 + np.cos(math.pi * t + 0.3)                       # forcing period 2 s
    section = A.stroboscopic(t, x, 2.0)
    assert section == pytest.approx(np.full(section.size, 2.0 + math.cos(0.3)), abs=1e-4)
    p = A.periodicity(t, x, forcing_period=2.0)
    assert p.section == "forcing period" and p.terms == 1 and p.residual < 1e-4


def test_logistic_map_sequence_does_not_repeat():
    v = np.empty(400)
    v[0] = 0.3
    for i in range(1, v.size):
        v[i] = 4.0 * v[i - 1] * (1.0 - v[i - 1])
    residual, _ = A.repeat_residual(v, 1.0)
    assert residual > 0.5


def test_decaying_transient_is_excluded_by_settling():
    t = np.arange(0.0, 300.0, 0.01)
    tau = 15.0
    x = 8.0 + 2.0 * np.sin(2 * math.pi * t / 4.0) + 5.0 * np.exp(-t / tau) * np.sin(3 * t)
    s = A.settling(t, [x])
    assert s.settled
    # the transient falls below 2 % of the settled range (4) at t = tau ln(5 / 0.08) = 62 s
    assert 55.0 < s.time < 90.0
    p = A.periodicity(t, x, s.time)
    assert p.periodic and p.period_s == pytest.approx(4.0, rel=1e-3)


def test_growing_oscillation_settles_when_it_reaches_its_amplitude():
    t = np.arange(0.0, 300.0, 0.01)
    amplitude = 3.0 * (1.0 - np.exp(-t / 20.0))
    x = 8.0 + amplitude * np.sin(2 * math.pi * t / 4.0)
    s = A.settling(t, {"speed": x})
    # within 2 % of the settled range 6, i.e. amplitude above 2.88: t > 20 ln(25) = 64 s
    assert 60.0 < s.time < 95.0 and s.signal == "speed"


def test_signal_still_decaying_at_the_end_has_not_settled():
    t = np.arange(0.0, 100.0, 0.01)
    x = 8.0 + 3.0 * np.exp(-t / 60.0) * np.sin(2 * math.pi * t / 4.0)
    s = A.settling(t, [x])
    assert not s.settled and math.isnan(s.time) and "drifting" in s.reason


def test_steady_value_reached_exponentially_settles_with_a_scale():
    t = np.arange(0.0, 100.0, 0.01)
    x = 8.0 + 2.0 * np.exp(-t / 5.0)
    s = A.settling(t, {"speed": x}, scales={"speed": 8.0})
    # 2 exp(-t/5) < 2 % of 8 = 0.16 after t = 5 ln(12.5) = 12.6 s
    assert s.settled and 10.0 < s.time < 16.0


def test_chaotic_but_stationary_signal_settles_early():
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 300.0, 0.01)
    kicks = np.repeat(rng.uniform(0.5, 1.5, t.size // 400 + 1), 400)[:t.size]
    x = kicks * np.sin(2 * math.pi * t / 4.0)
    s = A.settling(t, [x])
    assert s.settled and s.time < 150.0
    assert not A.periodicity(t, x, s.time).periodic


def test_latest_signal_decides_and_nan_samples_are_ignored():
    t = np.arange(0.0, 300.0, 0.01)
    early = np.sin(t)
    late = np.sin(t) * (1.0 + 4.0 * np.exp(-t / 20.0))
    late[::97] = np.nan
    s = A.settling(t, {"early": early, "late": late})
    assert s.signal == "late" and s.time > 60.0


# --- Lyapunov exponent ----------------------------------------------------------------------
class MapTwin:
    """A one-dimensional map iterated from x and from a twin at x + d."""

    def __init__(self, step, x: float, d: float) -> None:
        self.step, self.x, self.y = step, x, x + d

    def advance(self) -> None:
        self.x, self.y = self.step(self.x), self.step(self.y)

    def separation(self) -> float:
        return abs(self.y - self.x)

    def rescale(self, factor: float) -> None:
        self.y = self.x + factor * (self.y - self.x)


def test_benettin_gives_ln2_for_the_logistic_map():
    est = benettin(MapTwin(lambda x: 4.0 * x * (1.0 - x), 0.3, 1e-9), 1e-9, 20000, 1.0)
    assert est.exponent == pytest.approx(math.log(2.0), abs=0.03)
    assert est.low < math.log(2.0) < est.high
    assert est.verdict == "chaotic"


def test_benettin_gives_the_contraction_rate_of_a_stable_map():
    est = benettin(MapTwin(lambda x: 0.5 * x + 1.0, 0.0, 1e-6), 1e-6, 200, 0.1)
    assert est.exponent == pytest.approx(math.log(0.5) / 0.1)       # per unit time
    assert est.verdict == "not chaotic"


class RotationTwin(MapTwin):
    """A rotation of the plane by 1 rad per step: neither grows nor shrinks a deviation."""

    def __init__(self, d: float) -> None:
        c, s = math.cos(1.0), math.sin(1.0)
        super().__init__(lambda v: np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]]),
                         np.array([1.0, 0.0]), np.array([0.0, d]))

    def separation(self) -> float:
        return float(np.linalg.norm(self.y - self.x))


def test_rotation_is_neutral():
    est = benettin(RotationTwin(1e-8), 1e-8, 400, 1.0)
    assert abs(est.exponent) < 1e-6 and est.verdict == "not chaotic"


def test_estimate_needs_enough_intervals_and_reports_undecided():
    with pytest.raises(ValueError, match="intervals"):
        benettin(MapTwin(lambda x: x, 0.0, 1.0), 1.0, 5, 1.0)
    est = LyapunovEstimate(0.05, -0.01, 0.11, 100, 0.5, 10, 1e-7)
    assert est.verdict == "undecided" and "+0.050 1/s" in est.describe()


def test_a_motion_settling_only_at_the_very_end_is_judged_on_the_last_third(monkeypatch):
    """An intermittent motion whose last window is quieter gave a settling time at the last
    sample (Case III, theta = 4.6 rad/s, 300 s): no samples were left to judge."""
    from drill_sim_ros.analysis import motion as M
    t = np.linspace(0.0, 30.0, 3001)
    series = {k: np.zeros_like(t) for k in ("mode", "z2", "penetration", "x1", "y1", "psi",
                                            "psi_dot", "phi1_dot", "theta")}
    series.update(t=t, phi2_dot=5.0 + np.sin(t))
    monkeypatch.setattr(M, "settling", lambda *a, **k: A.Settling(30.0, True, 3.0, "bit speed"))
    motion = M.judge_motion(series, M.MotionContext(5.0, None, False, 0.0445, 0.1))
    assert motion.start == pytest.approx(20.0)
    assert motion.start_reason == "settled only at the end of the run: the last third"

