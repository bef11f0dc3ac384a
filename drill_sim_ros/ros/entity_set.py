"""What DirectExecutor waits on in one pass: the entities of its nodes whose callback groups
can run them, the executor's own guard conditions, and which of them the wait found ready."""

from __future__ import annotations

from dataclasses import dataclass, field

from rclpy.exceptions import InvalidHandle


ADDERS = (("subscriptions", "add_subscription"), ("clients", "add_client"),
          ("services", "add_service"), ("timers", "add_timer"),
          ("guards", "add_guard_condition"), ("own_guards", "add_guard_condition"))
HANDLED = tuple(kind for kind, _ in ADDERS)    # the kinds whose handles a wait enters


def _runnable(entity) -> bool:
    """rclpy's Executor.can_execute for one thread: a group, and the group agrees."""
    group = entity.callback_group
    return group is not None and group.can_execute(entity)


@dataclass
class EntitySet:
    """The entities of one wait, by kind, in node order (as rclpy orders them)."""

    subscriptions: list = field(default_factory=list)
    guards: list = field(default_factory=list)
    timers: list = field(default_factory=list)
    clients: list = field(default_factory=list)
    services: list = field(default_factory=list)
    waitables: list = field(default_factory=list)
    own_guards: list = field(default_factory=list)     # the executor's: wake-up and SIGINT

    @classmethod
    def gather(cls, executor, nodes) -> EntitySet:
        found = cls()
        for node in nodes:
            found.subscriptions += filter(_runnable, node.subscriptions)
            found.timers += filter(_runnable, node.timers)
            found.clients += filter(_runnable, node.clients)
            found.services += filter(_runnable, node.services)
            found.waitables += filter(_runnable, node.waitables)
            for gc in filter(_runnable, node.guards):
                if gc._executor_triggered:      # triggered but not run: keep it pending
                    gc.trigger()
                found.guards.append(gc)
        found.own_guards = [gc for gc in (executor._guard, executor._sigint_gc) if gc]
        return found

    def enter(self) -> list:
        """Enter every handle (and waitable) for the wait; drop entities already destroyed.
        Returns what was entered, for leave()."""
        entered: list = []
        for kind in HANDLED:
            setattr(self, kind, _entered(getattr(self, kind), lambda e: e.handle, entered))
        self.waitables = _entered(self.waitables, lambda w: w, entered)
        return entered

    @staticmethod
    def leave(entered: list) -> None:
        for handle in reversed(entered):
            handle.__exit__(None, None, None)

    def sizes(self) -> tuple[int, int, int, int, int, int]:
        """The wait set's sizes: subscriptions, guard conditions, timers, clients, services,
        events (rclpy's NumberOfEntities order), the waitables' entities included."""
        counts = [len(self.subscriptions), len(self.guards) + len(self.own_guards),
                  len(self.timers), len(self.clients), len(self.services), 0]
        for waitable in self.waitables:
            n = waitable.get_num_entities()
            counts[0] += n.num_subscriptions
            counts[1] += n.num_guard_conditions
            counts[2] += n.num_timers
            counts[3] += n.num_clients
            counts[4] += n.num_services
            counts[5] += n.num_events
        return tuple(counts)

    def add_to(self, wait_set) -> None:
        for kind, add in ADDERS:
            adder = getattr(wait_set, add)
            for entity in getattr(self, kind):
                adder(entity.handle)
        for waitable in self.waitables:
            waitable.add_to_wait_set(wait_set)

    def ready(self, wait_set) -> tuple[list, list, list, list, list, list]:
        """The entities the wait found ready: timers, subscriptions, guard conditions (marked
        triggered, as rclpy does), clients, services and waitables."""
        timers = _ready(self.timers, wait_set.get_ready_entities("timer"))
        subscriptions = _ready(self.subscriptions,
                               wait_set.get_ready_entities("subscription"))
        guards = _ready(self.guards, wait_set.get_ready_entities("guard_condition"))
        for gc in guards:
            gc._executor_triggered = True
        clients = _ready(self.clients, wait_set.get_ready_entities("client"))
        services = _ready(self.services, wait_set.get_ready_entities("service"))
        waitables = [w for w in self.waitables if w.is_ready(wait_set)]
        return timers, subscriptions, guards, clients, services, waitables


def _entered(entities: list, guard_of, entered: list) -> list:
    """The entities whose guard (a handle, or the waitable itself) could be entered; each
    guard entered is appended to `entered`."""
    alive = []
    for entity in entities:
        guard = guard_of(entity)
        try:
            guard.__enter__()
        except InvalidHandle:
            continue
        entered.append(guard)
        alive.append(entity)
    return alive


def _ready(entities: list, pointers: list) -> list:
    if not pointers:
        return []
    ready = set(pointers)
    return [e for e in entities if e.handle.pointer in ready]
