"""DirectExecutor: one reused wait set and direct calls, and otherwise rclpy's behaviour
(timers, services, clients, subscriptions, guard conditions, QoS events, callback groups,
coroutine callbacks, futures, wake(), errors)."""

from __future__ import annotations

import threading
import time

import pytest
import rclpy
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.timer import TimerInfo
from std_msgs.msg import Int8
from std_srvs.srv import Trigger

from drill_sim_ros.ros import executor as executor_module
from drill_sim_ros.ros.executor import DirectExecutor
from drill_sim_ros.ros.intake import RateLimitedGroup


class CountingGuard:
    """Wraps the executor's guard condition and counts its triggers."""

    def __init__(self, guard) -> None:
        self.guard, self.triggers = guard, 0

    def __getattr__(self, name):
        return getattr(self.guard, name)

    def trigger(self) -> None:
        self.triggers += 1
        self.guard.trigger()


@pytest.fixture
def node_and_executor(context):
    made = []

    def make(name: str):
        node = rclpy.create_node(name, context=context)
        executor = DirectExecutor(context=context)
        executor.add_node(node)
        made.append((node, executor))
        return node, executor
    yield make
    for node, executor in made:
        executor.shutdown()
        node.destroy_node()


def spin_until(executor, predicate, timeout: float = 10.0) -> bool:
    end = time.monotonic() + timeout
    while not predicate() and time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)
    return predicate()


def guard_triggers(context, kind, callbacks: int = 10) -> int:
    """How often `kind`'s guard condition is triggered while a timer runs `callbacks` times."""
    node = rclpy.create_node("direct_timer", context=context)
    ran = []
    node.create_timer(0.005, lambda: ran.append(1))
    executor = kind(context=context)
    executor.add_node(node)
    executor.spin_once(timeout_sec=0.5)          # adding the node woke it: take that first
    counting = executor._guard = CountingGuard(executor._guard)
    try:
        while len(ran) < callbacks:
            executor.spin_once(timeout_sec=1.0)
        return counting.triggers
    finally:
        executor._guard = counting.guard
        executor.shutdown()
        node.destroy_node()


def test_callbacks_do_not_wake_the_executor_again(context):
    assert guard_triggers(context, SingleThreadedExecutor) >= 10   # what it saves
    assert guard_triggers(context, DirectExecutor) == 0


def test_the_wait_set_is_made_once_and_again_only_when_the_entities_change(node_and_executor):
    node, executor = node_and_executor("direct_reuse")
    ran = []
    node.create_timer(0.002, lambda: ran.append(1))
    assert spin_until(executor, lambda: len(ran) >= 3)
    first = executor._wait_set
    assert spin_until(executor, lambda: len(ran) >= 8)
    assert executor._wait_set is first
    heard = []
    sub = node.create_subscription(Int8, "direct/late", lambda m: heard.append(m.data), 10)
    publisher = node.create_publisher(Int8, "direct/late", 10)
    assert spin_until(executor, lambda: heard or publisher.publish(Int8(data=7)))
    assert heard[0] == 7 and executor._wait_set is not first
    node.destroy_subscription(sub)                 # gone from the next wait, no error
    count = len(ran)
    assert spin_until(executor, lambda: len(ran) >= count + 3)


def test_services_subscriptions_and_wake_work_as_in_rclpy(node_and_executor):
    node, executor = node_and_executor("direct_server")
    node.create_service(Trigger, "direct/ping", lambda req, res: setattr(res, "success", True)
                        or res)
    heard = []
    node.create_subscription(Int8, "direct/numbers", lambda msg: heard.append(msg.data), 10)
    publisher = node.create_publisher(Int8, "direct/numbers", 10)
    client = node.create_client(Trigger, "direct/ping")
    assert client.wait_for_service(timeout_sec=10.0)
    future = client.call_async(Trigger.Request())
    executor.spin_until_future_complete(future, timeout_sec=10.0)
    assert future.done() and future.result().success
    end, sent = time.monotonic() + 10.0, 0
    while len(heard) < 3 and time.monotonic() < end:
        publisher.publish(Int8(data=sent))
        sent += 1
        executor.spin_once(timeout_sec=0.1)
    assert heard == list(range(len(heard))) and len(heard) >= 3
    woke = threading.Timer(0.2, executor.wake)     # wake() from another thread still wakes
    woke.start()
    start = time.monotonic()
    executor.spin_once(timeout_sec=5.0)
    assert time.monotonic() - start < 4.0


def test_a_timer_callback_gets_its_timer_info_when_it_asks(node_and_executor):
    node, executor = node_and_executor("direct_info")
    infos, plain = [], []

    def with_info(info) -> None:
        infos.append(info)
    with_info.__annotations__ = {"info": TimerInfo}  # the class, as rclpy compares it
    node.create_timer(0.003, with_info)
    node.create_timer(0.003, lambda: plain.append(1))
    assert spin_until(executor, lambda: len(infos) >= 2 and plain)
    assert isinstance(infos[0], TimerInfo)
    assert infos[1].expected_call_time.nanoseconds > infos[0].expected_call_time.nanoseconds


def test_a_coroutine_callback_holds_its_group_until_it_ends(node_and_executor):
    node, executor = node_and_executor("direct_coroutine")
    group = MutuallyExclusiveCallbackGroup()
    gate = executor.create_future()
    events = []

    async def waits() -> None:
        events.append("started")
        await gate
        events.append("finished")
        timer.cancel()
    timer = node.create_timer(0.002, waits, callback_group=group)
    node.create_timer(0.002, lambda: events.append("other"), callback_group=group)
    assert spin_until(executor, lambda: "started" in events)
    for _ in range(20):                            # the group is held: nothing else in it runs
        executor.spin_once(timeout_sec=0.01)
    assert events == ["started"]
    gate.set_result(True)
    assert spin_until(executor, lambda: "other" in events)
    assert events[:2] == ["started", "finished"]


def test_a_guard_condition_and_a_qos_event_run_their_callbacks(node_and_executor):
    node, executor = node_and_executor("direct_events")
    fired, incompatible = [], []
    guard = node.create_guard_condition(lambda: fired.append(1))
    from rclpy.event_handler import SubscriptionEventCallbacks
    node.create_subscription(
        Int8, "direct/qos", lambda m: None, QoSProfile(depth=1,
                                                       reliability=ReliabilityPolicy.RELIABLE),
        event_callbacks=SubscriptionEventCallbacks(
            incompatible_qos=lambda event: incompatible.append(event)))
    node.create_publisher(Int8, "direct/qos",
                          QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
    guard.trigger()
    assert spin_until(executor, lambda: fired)
    assert spin_until(executor, lambda: incompatible)   # a waitable, taken and executed
    for _ in range(5):
        executor.spin_once(timeout_sec=0.01)
    assert fired == [1]                            # taken once per trigger


def test_an_error_in_a_callback_reaches_the_spinner(node_and_executor):
    node, executor = node_and_executor("direct_error")

    def fails() -> None:
        raise RuntimeError("callback failed")
    node.create_timer(0.002, fails)
    with pytest.raises(RuntimeError, match="callback failed"):
        for _ in range(500):
            executor.spin_once(timeout_sec=0.05)


def test_without_rclpys_private_parts_it_is_rclpys_executor(context, monkeypatch):
    monkeypatch.setattr(executor_module, "TAKES", (*executor_module.TAKES, "_not_in_rclpy"))
    node = rclpy.create_node("direct_fallback", context=context)
    executor = DirectExecutor(context=context)
    executor.add_node(node)
    ran = []
    node.create_timer(0.002, lambda: ran.append(1))
    try:
        assert spin_until(executor, lambda: len(ran) >= 3)
        assert executor._wait_set is None          # rclpy's own path waited
    finally:
        executor.shutdown()
        node.destroy_node()


def test_a_rate_limited_group_still_holds_back_a_flood(node_and_executor):
    node, executor = node_and_executor("direct_intake")
    group = RateLimitedGroup(20.0)                 # 20 callbacks per wall second, burst 1
    heard = []
    node.create_subscription(Int8, "direct/flood", lambda msg: heard.append(msg.data), 100,
                             callback_group=group)
    publisher = node.create_publisher(Int8, "direct/flood", 100)
    start = time.monotonic()
    while time.monotonic() - start < 1.0:
        publisher.publish(Int8(data=1))
        executor.spin_once(timeout_sec=0.001)
    seconds = time.monotonic() - start
    assert 0 < len(heard) <= 20 * seconds + 2
    assert group.dry_spells > 0
