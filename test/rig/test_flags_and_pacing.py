"""Flags from running statistics, and real-time pacing, without ROS."""

import numpy as np
import pytest

from drill_sim_ros.measures import Whirl
from drill_sim_ros.model.simulator import RunningStats
from drill_sim_ros.rig.flags import FlagTracker, SlidingExtreme
from drill_sim_ros.rig.pacing import Pacer, aligned_steps


def stats(period=0.01, mode=1, stick=0.0, bounce=0.0, contact=0.0, fwd=0.0, bwd=0.0,
          w_min=5.0, w_max=5.0, modes=5):
    times = [0.0] * modes
    times[mode - 1] = period - stick - bounce
    times[4] += stick
    times[3] += bounce
    return RunningStats(tuple(times), contact, fwd, bwd, w_min, w_max, 0.0, 0.0, period, 1000)


class Feed:
    """Adds periods to a tracker with the top-drive speed and the bit angle they imply."""

    def __init__(self, tracker: FlagTracker) -> None:
        self.tracker, self.angle = tracker, 0.0

    def add(self, n=1, drive=5.0, bit=5.0, **kw):
        for _ in range(n):
            s = stats(**kw)
            self.angle += bit * s.elapsed
            self.tracker.add(s, drive, self.angle)
        return self.tracker.flags()


def test_a_stick_between_two_samples_raises_the_flag_for_the_window():
    feed = Feed(FlagTracker(window=1.0))
    feed.add(stick=0.002)                       # 2 ms of stick inside one 10 ms period
    assert feed.add(50).stick_slip
    assert not feed.add(100).stick_slip          # older than the window


def test_a_stuck_bit_under_a_stopped_top_drive_is_no_stick_slip():
    feed = Feed(FlagTracker(window=1.0))
    f = feed.add(200, drive=0.0, bit=0.0, mode=5, w_min=0.0, w_max=0.0)
    assert f.bit_mode == 5 and not f.stick_slip


def test_severe_torsional_oscillation_under_a_steady_top_drive_raises_stick_slip():
    feed = Feed(FlagTracker(window=1.0, ssi_threshold=0.8))
    assert not feed.add(150, drive=10.0, bit=10.0, w_min=3.0, w_max=17.0).stick_slip  # 0.7
    assert feed.tracker.severity() == pytest.approx(0.7)
    assert feed.add(150, drive=10.0, bit=10.0, w_min=1.5, w_max=18.5).stick_slip      # 0.85


def test_a_speed_change_is_not_taken_for_stick_slip():
    feed = Feed(FlagTracker(window=1.0, ssi_threshold=0.8))
    for speed in np.linspace(1.0, 25.0, 100):      # a driller's ramp: SSI over 0.8
        f = feed.add(drive=speed, bit=speed, w_min=speed, w_max=speed)
    assert feed.tracker.severity() > 0.8 and not f.stick_slip


def test_bounce_needs_the_bit_back_on_the_rock_within_the_window():
    feed = Feed(FlagTracker(window=1.0))
    feed.add(50)
    assert feed.add(5, mode=4, bounce=0.01).bit_bounce            # left the rock while drilling
    assert not feed.add(200, drive=0.0, bit=0.0, mode=4, bounce=0.01).bit_bounce  # lifted


def test_off_bottom_is_its_own_state_not_a_bounce():
    feed = Feed(FlagTracker(window=1.0))
    feed.add(50, modes=6)                                     # drilling
    f = feed.add(1, mode=6, modes=6, drive=5.0)               # lifted off: the whole period
    assert f.bit_mode == 6 and f.off_bottom and not f.bit_bounce and not f.stick_slip
    f = feed.add(1, mode=1, modes=6, bounce=0.004)            # back on the rock, part bounce
    assert not f.off_bottom and f.bit_bounce
    f = feed.add(200, mode=6, modes=6, drive=0.0, bit=0.0)    # held up, at rest
    assert f.off_bottom and not f.bit_bounce and not f.stick_slip


def test_sliding_extremes_match_a_brute_force_window():
    rng = np.random.default_rng(5)
    values = rng.normal(size=400)
    hi, lo = SlidingExtreme(+1), SlidingExtreme(-1)
    for i, v in enumerate(values):
        hi.push(i, v)
        lo.push(i, v)
        hi.drop_through(i - 30)
        lo.drop_through(i - 30)
        window = values[max(0, i - 29):i + 1]
        assert hi.value == window.max() and lo.value == window.min()


def test_bit_mode_is_the_dominant_mode_of_the_last_period():
    feed = Feed(FlagTracker(window=1.0))
    assert feed.add(mode=3).bit_mode == 3
    assert feed.add(mode=1, stick=0.006).bit_mode == 5


def test_whirl_direction_needs_a_clear_majority():
    f = Feed(FlagTracker(window=0.1)).add(10, bwd=0.008, fwd=0.001, contact=0.01)
    assert f.whirl == Whirl.BACKWARD and f.wall_contact
    assert Feed(FlagTracker(window=0.1)).add(10, bwd=0.005, fwd=0.004).whirl == Whirl.NONE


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


def test_steps_a_tick_had_no_time_for_are_owed_to_the_next():
    p = Pacer(dt=1e-5, real_time_factor=1.0, max_backlog=0.1, timer_period=0.01)
    p.steps_for_tick(0.0)
    assert p.steps_for_tick(0.01) == 1000
    p.carry(600)
    assert p.steps_for_tick(0.02) == 1600 and p.stats.budget_limited == 1


def test_a_tick_ends_at_the_last_publish_instant_it_reaches():
    # instants 400 steps from now and every 1000 after; ticks of 1000 steps
    assert aligned_steps(1030, 400, 1000, 1000) == 400           # 630 left to the next
    assert aligned_steps(1430, 400, 1000, 1000) == 1400
    assert aligned_steps(1000, 0, 1000, 1000) == 1000            # one due now: next at 1000
    assert aligned_steps(1040, -30, 1000, 1000) == 970           # overshot by a string step
    assert aligned_steps(2100, 1000, 1000, 1000) == 2000         # two periods owed
    assert aligned_steps(300, 400, 1000, 1000) == 300            # reaches none
    assert aligned_steps(1030, 400, 1000, 500) == 1030           # ticks shorter than a period
    assert aligned_steps(0, 10, 1000, 1000) == 0


def test_steps_deferred_on_purpose_are_owed_but_no_budget_limit():
    pacer = Pacer(timer_period=0.01, dt=1e-5, real_time_factor=1.0, max_backlog=1.0)
    pacer.steps_for_tick(0.0)
    pacer.defer(30)
    assert pacer.steps_for_tick(0.01) == 1030
    assert pacer.stats.budget_limited == 0
