"""The executor the nodes spin in: single-threaded, one reused wait set, callbacks called
directly.

rclpy's SingleThreadedExecutor spends most of an idle node's CPU in Python around the wait:
each pass it builds the lists of entities, enters every handle through an ExitStack, creates
and destroys an rcl wait set (and Fast DDS's behind it), makes a timer for the timeout, then
wraps the one callback it runs in a Task whose coroutine triggers its guard condition twice,
and reads the timer callback's signature with `inspect` on every call. For a bare node with a
100 Hz timer that is 6-8 % of a core here (docs/benchmarks.md, "The executor").

`DirectExecutor` keeps rclpy's contract and does the same work once:
- one `_rclpy.WaitSet`, made again only when the number of entities changes, cleared and
  filled each pass (rcl requires it); handles are entered for the wait and left after it;
- every entity that is ready runs in the same pass: timers, subscriptions, guard conditions,
  clients, services (rclpy's order within a node), then waitables (QoS events), each kind
  in node order (rclpy runs one callback per `spin_once` and waitables first);
- callback groups decide as in rclpy: an entity whose group's `can_execute` says no stays out
  of the wait set (the command intake's `RateLimitedGroup`), and `beginning_execution` /
  `ending_execution` bracket every callback;
- a callback runs as a plain call; a coroutine callback runs until it first waits, then
  continues as an rclpy Task, driven each pass like rclpy's, with its group held until it
  ends; `create_task`, futures and `spin_until_future_complete` are rclpy's own.
It takes rclpy's private `_take_subscription` / `_take_service` / `_take_client` /
`_take_guard_condition` / `_take_waitable`, which return the work to run. Should an rclpy
release lack them, `DirectExecutor` is rclpy's SingleThreadedExecutor unchanged.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from functools import partial
from typing import Any
from weakref import WeakKeyDictionary

from rclpy.exceptions import InvalidHandle, TimerCancelledError
from rclpy.executors import (ExternalShutdownException, SingleThreadedExecutor,
                             TimeoutObject)
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.task import Task
from rclpy.timer import TimerInfo

from .entity_set import EntitySet

TAKES = ("_take_subscription", "_take_service", "_take_client", "_take_guard_condition",
         "_take_waitable", "_tasks", "_tasks_lock", "_guard", "_sigint_gc", "_context")


def timeout_nsec(timeout_sec: float | TimeoutObject | None) -> int:
    """rclpy's timeout convention in ns: None or negative waits forever (-1), 0 polls."""
    if isinstance(timeout_sec, TimeoutObject):
        timeout_sec = timeout_sec.timeout
    if timeout_sec is None or timeout_sec < 0:
        return -1
    return int(timeout_sec * 1e9)


async def _call(callback: Callable[[], Any]) -> None:
    callback()


async def _guarded(work: Callable[[], Any], group, entity) -> None:
    try:
        await work()
    finally:
        if group is not None:
            group.ending_execution(entity)


class DirectExecutor(SingleThreadedExecutor):
    """A single-threaded executor with one reused wait set and direct calls (module doc)."""

    def __init__(self, *, context=None) -> None:
        super().__init__(context=context)
        self._direct = all(hasattr(self, name) for name in TAKES)
        self._wait_set = None
        self._wait_sizes: tuple[int, ...] = ()
        self._timer_kinds: WeakKeyDictionary = WeakKeyDictionary()   # Timer -> kind

    def shutdown(self, timeout_sec: float | None = None) -> bool:
        done = super().shutdown(timeout_sec)
        if self._wait_set is not None:
            self._wait_set.destroy_when_not_in_use()
            self._wait_set = None
        return done

    def _spin_once_impl(self, timeout_sec=None, wait_condition=lambda: False) -> None:
        if not self._direct:
            return super()._spin_once_impl(timeout_sec, wait_condition)
        if self._is_shutdown or wait_condition():
            return
        self._run_pending_tasks()
        entities = EntitySet.gather(self, self.get_nodes())
        ready = self._wait(entities, timeout_nsec(timeout_sec))
        if ready is not None:
            self._run_ready(ready)

    # waiting -----------------------------------------------------------------------------
    def _wait(self, entities: EntitySet, wait_ns: int):
        """Wait on the entities; their ready ones (EntitySet.ready's form) or None."""
        entered = entities.enter()
        try:
            self._context.handle.__enter__()
            try:
                wait_set = self._wait_set_for(entities.sizes())
                wait_set.clear_entities()
                entities.add_to(wait_set)
                wait_set.wait(wait_ns)
                if self._is_shutdown:
                    return None
                if not self._context.ok():
                    raise ExternalShutdownException()
                return entities.ready(wait_set)
            finally:
                self._context.handle.__exit__(None, None, None)
        finally:
            entities.leave(entered)

    def _wait_set_for(self, sizes: tuple[int, ...]):
        if self._wait_set is None or sizes != self._wait_sizes:
            self._wait_set = _rclpy.WaitSet(*sizes, self._context.handle)
            self._wait_sizes = sizes
        return self._wait_set

    # running -----------------------------------------------------------------------------
    def _run_ready(self, ready) -> None:
        timers, subscriptions, guards, clients, services, waitables = ready
        for tmr in timers:
            if tmr.handle.is_timer_ready():
                self._run(tmr, self._take_timer_directly)
        for sub in subscriptions:
            self._run(sub, self._take_subscription)
        for gc in guards:
            self._run(gc, self._take_guard_condition)
        for client in clients:
            self._run(client, self._take_client)
        for srv in services:
            self._run(srv, self._take_service)
        for wt in waitables:
            self._run(wt, self._take_waitable)

    def _run(self, entity, take) -> None:
        group = entity.callback_group
        if group is not None and not group.beginning_execution(entity):
            return
        work = None
        try:
            work = take(entity)
        finally:
            if work is None and group is not None:     # nothing to run, or the take failed
                group.ending_execution(entity)
        if work is None:
            return
        coroutine = _guarded(work, group, entity)
        try:
            coroutine.send(None)
        except StopIteration:
            return
        task = Task(coroutine, executor=self)   # it awaits: rclpy drives the rest
        with self._tasks_lock:
            self._tasks.append((task, entity, None))

    def _run_pending_tasks(self) -> None:
        with self._tasks_lock:
            tasks = list(self._tasks)
        if not tasks:
            return
        for task, _entity, _node in tasks:
            if not task.executing() and not task.done():
                task()
                exception = task.exception()
                if exception is not None:
                    raise exception
        with self._tasks_lock:
            self._tasks = [t for t in self._tasks if not t[0].done() and not t[0].cancelled()]

    def _take_timer_directly(self, tmr):
        """rclpy's _take_timer without the per-call signature read: whether the callback
        takes a TimerInfo is read once per callback object."""
        try:
            with tmr.handle:
                info = tmr.handle.call_timer_with_info()
        except (InvalidHandle, TimerCancelledError):   # destroyed or cancelled meanwhile
            return None
        callback = tmr.callback
        if callback is None:
            return None
        argument, is_coroutine = self._timer_callback_kind(tmr, callback)
        if argument is not None:
            callback = partial(callback, **{argument: TimerInfo(
                expected_call_time=info["expected_call_time"],
                actual_call_time=info["actual_call_time"], clock_type=tmr.clock.clock_type)})
        if is_coroutine:
            return callback
        return partial(_call, callback)

    def _timer_callback_kind(self, tmr, callback) -> tuple[str | None, bool]:
        """(the parameter annotated TimerInfo or None, whether it is a coroutine function),
        read once per callback object (rclpy reads the signature on every call)."""
        cached = self._timer_kinds.get(tmr)
        if cached is not None and cached[0] is callback:
            return cached[1], cached[2]
        argument = None
        for param in inspect.signature(callback).parameters.values():
            if param.annotation == TimerInfo:
                argument = param.name
                break
        is_coroutine = inspect.iscoroutinefunction(callback)
        self._timer_kinds[tmr] = (callback, argument, is_coroutine)
        return argument, is_coroutine
