"""Where sim_node's CPU goes: an in-process SimNode timed part by part on its own thread's
CPU clock.

    python -m drill_sim_ros.ros.node_split [SECONDS] [name:=value ...] [--rclpy-executor]
    python -m drill_sim_ros.ros.node_split 20 scene.enabled:=false foxglove.enabled:=true
    python -m drill_sim_ros.ros.node_split --floor

Runs sim_node (scenario fig12b, /clock on, as `drill-sim bench --node` does) in this
process for SECONDS of simulated time (default 20) after one second of warm-up, with the
parts below wrapped by a timer of `time.thread_time_ns` (CPU seconds of the main thread,
where sim_node does all its work; the DDS threads take < 0.1 %), and prints each part's CPU
per simulated second in % of one core, inclusive (with what it calls) and what it does
outside the parts listed under it. The executor's share is the main thread's CPU outside
every callback. Each wrapper costs about 0.3 us a call (two clock reads), which is counted
in the parts. With foxglove.enabled:=true a Foxglove client subscribed to every topic runs
in a process of its own. The node spins in DirectExecutor as sim_node does
(--rclpy-executor: rclpy's SingleThreadedExecutor). --floor instead times bare rclpy nodes:
an empty 100 Hz timer, and one publishing 14 CDR messages per tick, with either executor.
Prints numbers; asserts nothing.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from .env import confine_dds_to_localhost

BENCH_DOMAIN = "89"
TICK, DIAGNOSTICS = "stepping tick (callback)", "diagnostics (1 Hz callback)"
CALLBACKS = (TICK, DIAGNOSTICS)           # the node's callbacks at work in this run


@dataclass
class Part:
    """One timed part: `owner.name` wrapped; `parent` the part it is called from."""

    label: str
    owner: object
    name: str
    parent: str | None = None
    ns: int = 0
    calls: int = 0
    children: list[str] = field(default_factory=list)


def _parts() -> list[Part]:
    import rclpy.publisher

    from ..live.scene import Scene
    from ..model import simulator
    from ..rig.commands import CommandGate
    from ..rig.flags import FlagTracker
    from ..rig.virtual_rig import VirtualRig
    from .live_view import LiveViews
    from .messages import RigPublishers, SampleEncoder
    from .sim_node import SimNode
    from .status_line import StatusLine
    return [
        Part(TICK, SimNode, "_on_tick"),
        Part("rig.tick", VirtualRig, "tick", TICK),
        Part("Simulator.advance", simulator.Simulator, "advance", "rig.tick"),
        Part("kernel (numba)", simulator, "advance", "Simulator.advance"),
        Part("set_inputs", simulator.Simulator, "set_inputs", "rig.tick"),
        Part("gate.ramp", CommandGate, "ramp", "rig.tick"),
        Part("publish instant", VirtualRig, "_publish", "rig.tick"),
        Part("sample -> topics", RigPublishers, "publish_sample", "publish instant"),
        Part("encode CDR", SampleEncoder, "encode", "sample -> topics"),
        Part("live views: sample", LiveViews, "sample", "publish instant"),
        Part("scene.add", Scene, "add", "live views: sample"),
        Part("read_stats", simulator.Simulator, "read_stats", "publish instant"),
        Part("flags add", FlagTracker, "add", "publish instant"),
        Part("flags read", FlagTracker, "flags", "publish instant"),
        Part("status topics", RigPublishers, "publish_flags", "publish instant"),
        Part("Publisher.publish", rclpy.publisher.Publisher, "publish", None),
        Part("live views: on_tick (scene)", LiveViews, "on_tick", TICK),
        Part("status line", StatusLine, "update", TICK),
        Part(DIAGNOSTICS, SimNode, "_on_diagnostics"),
        Part("Foxglove sink", LiveViews, "_to_foxglove", None),
    ]


def _wrap(part: Part, clock: Callable[[], int]) -> None:
    inner = getattr(part.owner, part.name)

    def timed(*args, **kwargs):
        start = clock()
        try:
            return inner(*args, **kwargs)
        finally:
            part.ns += clock() - start
            part.calls += 1
    setattr(part.owner, part.name, timed)


def run(seconds: float, overrides: dict[str, object], stock: bool = False
        ) -> tuple[list[Part], float, float]:
    """(parts, main-thread CPU s, simulated s) of one instrumented run."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from .executor import DirectExecutor
    from .sim_node import SimNode
    parts = _parts()
    for part in parts:
        _wrap(part, time.thread_time_ns)
    context = rclpy.Context()
    rclpy.init(context=context)
    params = {"scenario": "fig12b", "status_line": False, "publish_clock": True, **overrides}
    node = SimNode(context=context, parameter_overrides=[Parameter(k, value=v)
                                                         for k, v in params.items()])
    executor = (SingleThreadedExecutor if stock else DirectExecutor)(context=context)
    executor.add_node(node)
    client = _foxglove_client(node)
    try:
        while node.sim_time < 1.0:
            executor.spin_once()
        for part in parts:
            part.ns = part.calls = 0
        start_cpu, start_sim = time.thread_time(), node.sim_time
        while node.sim_time < start_sim + seconds:
            executor.spin_once()
        return parts, time.thread_time() - start_cpu, node.sim_time - start_sim
    finally:
        if client is not None:
            client.kill()
            client.wait()
        executor.shutdown()
        node.close()
        node.destroy_node()
        context.try_shutdown()


PROBE = """
import sys, time
from drill_sim_ros.live.foxglove_probe import FoxgloveProbe
probe = FoxgloveProbe(int(sys.argv[1]), keep_decoding=False)
probe.start()
while True:
    time.sleep(1)
"""


def _foxglove_client(node) -> subprocess.Popen | None:
    """A Foxglove client subscribed to every topic, in a process of its own (as in `drill-sim
    bench --node`), when the node serves Foxglove."""
    server = node.live.foxglove
    if server is None:
        return None
    return subprocess.Popen([sys.executable, "-c", PROBE, str(server.port)])


def report(parts: list[Part], cpu: float, sim: float) -> list[str]:
    """Lines: each part's % of a core per simulated second, inclusive and own."""
    by_label = {p.label: p for p in parts}
    for p in parts:
        if p.parent is not None:
            by_label[p.parent].children.append(p.label)
    share = lambda ns: 100 * ns * 1e-9 / sim     # noqa: E731
    lines = [f"{'part':34s} {'calls/s':>8s} {'us/call':>8s} {'incl %':>7s} {'own %':>6s}"]

    def show(p: Part, depth: int) -> None:
        own = p.ns - sum(by_label[c].ns for c in p.children)
        per = 1e-3 * p.ns / p.calls if p.calls else 0.0
        lines.append(f"{'  ' * depth + p.label:34s} {p.calls / sim:8.0f} {per:8.1f} "
                     f"{share(p.ns):7.2f} {share(own):6.2f}")
        for c in p.children:
            show(by_label[c], depth + 1)
    for p in parts:
        if p.parent is None:
            show(p, 0)
    callbacks = sum(p.ns for p in parts if p.label in CALLBACKS)
    lines.append(f"{'executor (outside callbacks)':34s} {'':8s} {'':8s} "
                 f"{share(1e9 * cpu - callbacks):7.2f}")
    lines.append(f"{'main thread total':34s} {'':8s} {'':8s} {100 * cpu / sim:7.2f}")
    return lines


def floor_share(seconds: float, messages: int, stock: bool) -> float:
    """% of a core (main thread CPU per wall second) of a bare rclpy node whose 100 Hz
    timer publishes `messages` TwistStamped CDR byte strings per tick (0: an empty timer),
    nobody subscribed: what rclpy itself costs at sim_node's rates."""
    import rclpy
    from geometry_msgs.msg import TwistStamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.serialization import serialize_message

    from .executor import DirectExecutor
    from .messages import QUIET_EVENTS, SENSOR_QOS
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("bench_floor", context=context)
    data = serialize_message(TwistStamped())
    pubs = [node.create_publisher(TwistStamped, f"bench/floor_{i}", SENSOR_QOS,
                                  event_callbacks=QUIET_EVENTS) for i in range(messages)]
    node.create_timer(0.01, lambda: [p.publish(data) for p in pubs])
    executor = (SingleThreadedExecutor if stock else DirectExecutor)(context=context)
    executor.add_node(node)
    try:
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            executor.spin_once()
        wall, cpu = time.monotonic(), time.thread_time()
        while time.monotonic() < wall + seconds:
            executor.spin_once()
        return 100 * (time.thread_time() - cpu) / (time.monotonic() - wall)
    finally:
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()


def floor_lines(seconds: float = 10.0) -> list[str]:
    """The bare-node floors, rclpy's executor and DirectExecutor alternated."""
    lines = []
    for messages in (0, 14):
        shares = [(name, floor_share(seconds, messages, name == "rclpy"))
                  for name in ("rclpy", "direct", "rclpy", "direct")]
        what = "empty 100 Hz timer" if not messages else \
            f"100 Hz timer publishing {messages} x 100 CDR messages/s"
        lines.append(f"bare node, {what}: " + ", ".join(
            f"{name} {share:.1f} %" for name, share in shares))
    return lines


def parse_overrides(args: list[str]) -> dict[str, object]:
    out: dict[str, object] = {}
    for arg in args:
        name, sep, text = arg.partition(":=")
        if not sep:
            raise ValueError(f"{arg!r}: give parameters as name:=value")
        out[name] = (text == "true") if text in ("true", "false") else _number(text)
    return out


def _number(text: str) -> object:
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def main(argv: list[str]) -> int:
    flags = {a for a in argv if a.startswith("--")}
    args = [a for a in argv if not a.startswith("--")]
    try:
        unknown = flags - {"--floor", "--rclpy-executor"}
        if unknown:
            raise ValueError(f"unknown option {sorted(unknown)[0]} (--floor, --rclpy-executor)")
        seconds = float(args[0]) if args and ":=" not in args[0] else 20.0
        overrides = parse_overrides(args[1:] if args and ":=" not in args[0] else args)
    except ValueError as exc:
        print(f"node_split: error: {exc}", file=sys.stderr)
        return 2
    os.environ.setdefault("ROS_DOMAIN_ID", BENCH_DOMAIN)
    confine_dds_to_localhost()
    if "--floor" in flags:
        print("\n".join(floor_lines()))
        return 0
    load = os.getloadavg()[0]
    stock = "--rclpy-executor" in flags
    parts, cpu, sim = run(seconds, overrides, stock)
    print(f"sim_node split (fig12b, /clock on, {sim:.0f} s simulated, "
          f"{'rclpy SingleThreaded' if stock else 'Direct'}Executor, load average {load:.1f} -> "
          f"{os.getloadavg()[0]:.1f}; % of one core per simulated second)")
    print("\n".join(report(parts, cpu, sim)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
