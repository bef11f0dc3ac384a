"""Flags from running statistics, and real-time pacing, without ROS."""

import numpy as np
import pytest

from drill_sim_ros.model.simulator import RunningStats
from drill_sim_ros.rig.flags import FlagTracker
from drill_sim_ros.rig.pacing import Pacer


def stats(period=0.01, mode=1, stick=0.0, bounce=0.0, contact=0.0, fwd=0.0, bwd=0.0,
          w_max=5.0):
    times = [0.0] * 5
    times[mode - 1] = period - stick - bounce
    times[4] += stick
    times[3] += bounce
    return RunningStats(tuple(times), contact, fwd, bwd, 0.0, w_max, 0.0, 0.0, period, 1000)


def test_a_stick_between_two_samples_raises_the_flag_for_the_window():
    tracker = FlagTracker(window=1.0)
    tracker.add(stats(stick=0.002))             # 2 ms of stick inside one 10 ms period
    for _ in range(50):
        tracker.add(stats())
    assert tracker.flags().stick_slip
    for _ in range(100):
        tracker.add(stats())
    assert not tracker.flags().stick_slip        # older than the window


def test_bit_mode_is_the_dominant_mode_of_the_last_period():
    tracker = FlagTracker(window=1.0)
    tracker.add(stats(mode=3))
    assert tracker.flags().bit_mode == 3
    tracker.add(stats(mode=1, stick=0.006))
    assert tracker.flags().bit_mode == 5


def test_whirl_direction_needs_a_clear_majority():
    tracker = FlagTracker(window=0.1)
    for _ in range(10):
        tracker.add(stats(bwd=0.008, fwd=0.001, contact=0.01))
    f = tracker.flags()
    assert f.whirl == -1 and f.wall_contact
    tracker = FlagTracker(window=0.1)
    for _ in range(10):
        tracker.add(stats(bwd=0.005, fwd=0.004))
    assert tracker.flags().whirl == 0


def test_empty_tracker_reports_nothing():
    assert FlagTracker(1.0).flags().bit_mode == 0


def test_pacer_owes_wall_time_times_the_factor_in_whole_steps():
    p = Pacer(dt=1e-5, real_time_factor=2.0, max_backlog=0.1, timer_period=0.01)
    assert p.steps_for_tick(100.0) == 0
    assert p.steps_for_tick(100.01) == 2000
    assert p.steps_for_tick(100.0200049) == 2000      # 0.98 of a step carries over
    rng = np.random.default_rng(3)
    times = 100.0200049 + np.cumsum(rng.uniform(0.008, 0.012, 500))
    total = 4000 + sum(p.steps_for_tick(t) for t in times)
    assert abs(total - (times[-1] - 100.0) * 2.0 / 1e-5) < 1.0


def test_pacer_drops_a_large_backlog_instead_of_catching_up():
    p = Pacer(dt=1e-5, real_time_factor=1.0, max_backlog=0.1, timer_period=0.01)
    p.steps_for_tick(0.0)
    steps = p.steps_for_tick(2.0)                      # the process stalled for 2 s
    assert steps == 1000                               # one tick's worth
    assert p.stats.backlog_drops == 1
    assert p.stats.dropped_sim_time == pytest.approx(1.99)


def test_pause_forgets_the_wall_time():
    p = Pacer(dt=1e-5, real_time_factor=1.0, max_backlog=0.1, timer_period=0.01)
    p.steps_for_tick(0.0)
    p.pause()
    assert p.steps_for_tick(5.0) == 0 and p.steps_for_tick(5.01) == 1000
    p.record_work(0.02)
    assert p.stats.overruns == 1
