"""The rig outside the node: time, tick budget, publishing schedule, reset, pause, parameters
and the watchdog, with fake clocks and no ROS."""

from __future__ import annotations

import logging

import numpy as np
import pytest

from drill_sim_ros.model import layout as L
from drill_sim_ros.rig.commands import SAFE
from drill_sim_ros.rig.settings import RigSettings
from drill_sim_ros.rig.virtual_rig import BUDGET_SHARE, RigOutput, VirtualRig
from drill_sim_ros.scenarios import load_scenario

EPOCH = 1_700_000_000 * 10**9


class Clock:
    """A wall clock that moves when told."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now

    def system_ns(self) -> int:
        return EPOCH + int(self.now * 1e9)


class Collect(RigOutput):
    def __init__(self) -> None:
        self.samples, self.flag_sets, self.events = [], [], []

    def sample(self, stamp_ns, values):
        self.samples.append((stamp_ns, values))

    def flags(self, flags):
        self.flag_sets.append(flags)

    def event(self, event):
        self.events.append(event)

    def column(self, name: str) -> np.ndarray:
        i = L.SAMPLE_FIELDS.index(name)
        return np.array([v[i] for _, v in self.samples])


def make(scenario="fig12b", clock=None, **settings):
    clock = clock or Clock()
    out = Collect()
    params = load_scenario(scenario).params
    rig = VirtualRig(params, RigSettings(**settings), out, monotonic=clock,
                     system_ns=clock.system_ns)
    return rig, out, clock


def run(rig, clock, seconds, period=0.01, repeat=None):
    for _ in range(int(round(seconds / period))):
        clock.now += period
        if repeat:
            repeat()
        rig.tick()


def test_ticks_step_the_wall_time_at_the_factor_and_publish_on_schedule():
    rig, out, clock = make(real_time_factor=2.0)
    run(rig, clock, 1.0)
    assert rig.sim_time == pytest.approx(2.0 - 0.02, abs=1e-9)    # the first tick owes 0
    stamps = np.array([s for s, _ in out.samples])
    assert np.allclose(np.diff(stamps), 1e7)                      # 100 Hz of simulated time
    assert stamps[0] == rig.epoch_ns and rig.epoch_ns == EPOCH + int(100.0 * 1e9)


def test_a_jittery_timer_gets_one_segment_and_one_sample_per_tick():
    """Ticks on a 10 ms schedule half a period off the publish instants, each up to 0.5 ms
    late (as a timer is): each ends at a publish instant, so the model is called once a tick
    (twice without the alignment), each sample is published in the tick that reaches it,
    samples keep their 10 ms schedule, and simulated time trails the wall by less than a
    publish period."""
    rig, out, clock = make()
    calls = []
    advance = rig.sim.advance
    rig.sim.advance = lambda n, *a, **k: calls.append(n) or advance(n, *a, **k)
    lateness = np.random.default_rng(7).uniform(0.0, 5e-4, 300)
    rig.tick()
    start = clock.now + 0.005                     # half a publish period out of phase
    for k, late in enumerate(lateness, 1):
        clock.now = start + 0.01 * k + late
        rig.tick()
        assert len(out.samples) == int(rig.sim_time * 100 + 1e-6) + 1
    assert len(calls) <= 300 + 2
    assert calls[-290:] == [1000] * 290
    behind = clock.now - start + 0.005 - rig.sim_time
    assert 0.0 <= behind < 0.01 + 1e-9
    assert np.allclose(np.diff([s for s, _ in out.samples]), 1e7)
    assert rig.pacer.stats.budget_limited == 0 and not rig.compute_limited


def slow_machine(rig, clock, seconds_per_1000_steps: float) -> None:
    """Stepping takes wall time on the fake clock."""
    advance = rig.sim.advance

    def timed(n, *args, **kwargs):
        clock.now += seconds_per_1000_steps * n / 1000
        return advance(n, *args, **kwargs)
    rig.sim.advance = timed


def test_a_tick_computes_for_its_budget_and_carries_the_rest():
    rig, out, clock = make(real_time_factor=1000.0, max_backlog=10.0)
    slow_machine(rig, clock, 2e-3)          # 2 ms per 1000 steps: at most RTF 5 here
    for _ in range(50):
        clock.now += 0.01
        start = clock.now
        rig.tick()
        assert clock.now - start <= BUDGET_SHARE * 0.01 + 2e-3     # budget + one segment
    assert rig.pacer.owed > 1.0 and rig.pacer.stats.budget_limited >= 49
    assert 2.0 < rig.rate_window().real_time_factor < 5.0     # as fast as the machine goes
    assert rig.compute_limited
    assert any("running as fast as it can" in e.text for e in out.events)


def test_free_run_is_bounded_by_the_budget_too():
    rig, out, clock = make(real_time_factor=0.0)
    slow_machine(rig, clock, 1e-3)
    start = clock.now
    rig.tick()
    assert clock.now - start <= BUDGET_SHARE * 0.01 + 1e-3 and rig.sim_time > 0.005


def test_pause_freezes_time_and_reset_never_rewinds_the_stamps():
    rig, out, clock = make()
    run(rig, clock, 0.2)
    rig.pause(True)
    frozen = rig.sim_time
    run(rig, clock, 0.2)
    assert rig.sim_time == frozen and rig.state == "paused"
    rig.pause(False)
    run(rig, clock, 0.2)
    before = rig.stamp_ns()
    assert rig.reset() == "reset to the initial state"
    assert rig.sim.time == 0.0 and rig.stamp_ns() >= before
    run(rig, clock, 0.1)
    stamps = [s for s, _ in out.samples]
    assert all(b > a for a, b in zip(stamps, stamps[1:]))


@pytest.mark.parametrize("changes, words", [
    ({"theta": -100.0}, "model.theta = -100 refused: outside the limits"),
    ({"v0": 1.0}, "model.v0"), ({"w0": 1e7}, "model.w0"),
    ({"theta_amp": 20.0, "theta_freq": 2.0}, "leaves the top-drive speed limits"),
    ({"theta_amp": 100.0, "theta_freq": 1000.0}, "model.theta_amp"),
    ({"theta": 10.0, "theta_amp": 5.0, "theta_freq": 2.0}, "limits.max_speed_rate")])
def test_parameter_inputs_are_refused_outside_the_limits(changes, words):
    rig, out, clock = make()
    run(rig, clock, 0.05)
    reason = rig.apply_changes(changes, {})
    assert words in reason
    assert rig.params.theta == load_scenario("fig12b").params.theta
    run(rig, clock, 0.2)
    assert np.all(out.column("theta") == pytest.approx(rig.params.theta))


def test_a_parameter_speed_change_is_ramped_at_the_rate_limit():
    rig, out, clock = make(limits_max_speed_rate=5.0)
    assert rig.apply_changes({"theta": 20.0}, {}) is None
    run(rig, clock, 3.0)
    theta = out.column("theta")
    assert np.max(np.diff(theta)) <= 5.0 * 0.01 + 1e-9
    assert theta[-1] == 20.0


def test_a_silent_operator_brings_the_rig_to_rest_and_the_flags_quiet():
    rig, out, clock = make(scenario="fig10a", command_timeout=0.5, timer_period=0.05)
    run(rig, clock, 0.5, 0.05, repeat=lambda: rig.command_top_drive(5.92, 0.0059, None))
    run(rig, clock, 0.6, 0.05)
    assert rig.gate.watchdog_tripped and rig.gate.target == SAFE
    assert rig.apply_changes({"theta": 9.0}, {}).endswith(
        "only a valid command on cmd/top_drive or cmd/wob ends it")
    assert "safe state holds" in rig.reset()       # reset restores the model, not motion
    run(rig, clock, 2.0, 0.05)
    assert rig.gate.at_rest                        # 5.92 rad/s at 5 rad/s^2: 1.2 s
    assert out.column("theta")[-1] == 0.0 and out.column("w0")[-1] == 0.0
    run(rig, clock, 20.0, 0.05)    # the bit rebounds on the bottom for about 10 s here
    last = out.flag_sets[-1]
    assert not last.stick_slip and not last.bit_bounce


def test_command_age_is_judged_on_one_clock():
    rig, out, clock = make(real_time_factor=5.0)
    run(rig, clock, 2.0)                        # simulated time is now 8 s ahead of the wall
    wall_stamp, sim_stamp = clock.system_ns(), rig.stamp_ns()
    assert rig.command_top_drive(5.0, 0.0, wall_stamp) is None
    assert "in the future on the rig's clock (system time)" in str(
        rig.command_top_drive(5.0, 0.0, sim_stamp))
    rig.sim_time_commands = True                # use_sim_time:=true: simulated time
    assert rig.command_top_drive(5.0, 0.0, sim_stamp) is None
    assert "s old on the rig's clock (simulated time" in str(
        rig.command_top_drive(5.0, 0.0, wall_stamp))


def test_refused_commands_are_summed_up_once_a_second():
    rig, out, clock = make()
    for _ in range(100):
        clock.now += 0.01
        for _ in range(50):
            rig.command_wob(float("nan"), None)
        rig.tick()
    summaries = [e for e in out.events if e.kind == "refused"]
    assert 1 <= len(summaries) <= 2 and summaries[0].level == logging.WARNING
    assert "refused 5000 command(s)" in summaries[0].text or len(summaries) == 2
    assert sum(rig.gate.rejected.values()) == 5000


def test_a_busy_machine_that_keeps_the_factor_is_not_said_to_miss_it():
    """Catching up after a stall (achieved above the target) or just keeping it with every
    budget used is 'near its limit', never 'cannot keep ... (achieved 1.03)'."""
    rig, out, clock = make(real_time_factor=1.0, max_backlog=0.5)
    slow_machine(rig, clock, 0.7e-3)              # about 11 times real time at most
    run(rig, clock, 0.1)
    clock.now += 0.45                             # a stall: the backlog is caught up next
    rig.rate_window()
    run(rig, clock, 0.05)
    window = rig.rate_window()
    assert rig.compute_limited and window.real_time_factor > 1.0
    texts = [e.text for e in out.events if e.kind == "behind"]
    assert len(texts) == 1 and "cannot keep" not in texts[0]
    assert "near its limit" in texts[0] and "catching up" in texts[0]


def test_a_machine_too_slow_for_the_factor_says_so():
    rig, out, clock = make(real_time_factor=50.0, max_backlog=10.0)
    slow_machine(rig, clock, 2e-3)                # at most 5 times real time here
    rig.rate_window()
    run(rig, clock, 0.5)
    assert rig.rate_window().real_time_factor < 5.0 and rig.compute_limited
    text = next(e.text for e in out.events if e.kind == "behind")
    assert text.startswith("this machine cannot keep real_time_factor = 50: running as fast")
