"""Entry points of the nodes: the network rule, usage, and one clear line (exit code 2) for
ordinary mistakes in arguments and parameters instead of a traceback.

The network rule: DDS must never send a packet off this machine unless the user says so."""

from __future__ import annotations

import contextlib
import gc
import os
import re
import sys
import tempfile
from collections.abc import Callable, Iterator

EXIT_USAGE = 2
ROS_ARGS, END_ROS_ARGS = "--ros-args", "--"
PARAMS_FILE_FLAGS = ("--params-file",)
RCL_LOCATION = re.compile(r",? at /\S+:\d+")
RCL_LEXER = re.compile(r"\. Error: Expected lexeme.*$")      # rcl's parser internals
RCL_HINTS = (("remap rule", "a remap is -r from:=to, and a namespace is absolute: "
                            "-r __ns:=/rig2"),
             ("parameter override rule", "a parameter is -p name:=value"),
             ("log level", "a log level is --log-level debug|info|warn|error|fatal"))


def confine_dds_to_localhost() -> None:
    """Set ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless the user chose a range.

    Call before rclpy.init. To reach other hosts on purpose, export
    ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET (or ROS_STATIC_PEERS) before starting."""
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")


def refuse(name: str, problem: str) -> int:
    """Print `name: error: ...` (one line per line of the problem); the exit code 2."""
    for text in str(problem).strip().splitlines() or ["(no message)"]:
        print(f"{name}: error: {text.strip()}", file=sys.stderr)
    return EXIT_USAGE


def split_ros_args(argv: list[str]) -> tuple[list[str], list[str]]:
    """(the program's own arguments, the ROS arguments) of a command line without argv[0]."""
    own, ros, inside = [], [], False
    for arg in argv:
        if arg == ROS_ARGS:
            inside = True
        elif inside and arg == END_ROS_ARGS:
            inside = False
        elif inside:
            ros.append(arg)
        else:
            own.append(arg)
    return own, ros


def argument_problem(name: str, argv: list[str]) -> str | None:
    """What is wrong with a node's command line before rcl reads it, or None."""
    own, ros = split_ros_args(argv)
    if own:
        return (f"unexpected argument {own[0]!r}; parameters go after --ros-args as "
                f"-p name:=value (see {name} --help)")
    for flag, value in zip(ros, ros[1:] + [""]):
        if flag in PARAMS_FILE_FLAGS:
            if not value:
                return f"{flag} needs a file"
            if not os.path.isfile(value):
                return f"{flag} {value}: no such file"
    return None


def start_rclpy(name: str, usage: str, args: list[str] | None = None) -> int | None:
    """--help, argument checks, the network rule and rclpy.init. Returns an exit code when
    the program should end now (0 after --help, 2 for a bad argument), else None."""
    import rclpy
    argv = list(sys.argv if args is None else args)
    own, _ = split_ros_args(argv[1:])
    if "-h" in own or "--help" in own:
        print(usage.strip())
        return 0
    problem = argument_problem(name, argv[1:])
    if problem:
        return refuse(name, problem)
    confine_dds_to_localhost()
    failure = None
    with captured_stderr() as rcl_output:
        try:
            rclpy.init(args=argv)
        except RuntimeError as exc:                  # rclpy's RCLError
            failure = rcl_message(str(exc))
    if failure is not None:
        return refuse(name, failure)
    sys.stderr.write(rcl_output())                  # what rcl said on success stays visible
    return None


def rcl_message(text: str) -> str:
    """rcl's argument error without its source locations, with a hint."""
    text = RCL_LOCATION.sub("", text.replace("failed to initialize rcl: ", "")).strip()
    text = RCL_LEXER.sub("", text)
    for pattern, hint in RCL_HINTS:
        if pattern in text:
            return f"{text} ({hint})"
    return text


@contextlib.contextmanager
def captured_stderr() -> Iterator[Callable[[], str]]:
    """Capture what C code writes to file descriptor 2; yields a function that returns it
    once the block has ended."""
    sys.stderr.flush()
    saved = os.dup(2)
    text: list[str] = []
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield lambda: "".join(text)
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            text.append(tmp.read().decode(errors="replace"))


def settings_usage(name: str, doc: str, specs) -> str:
    """--help of a node: its module doc and its parameters (name, default, unit, meaning)."""
    lines = [f"usage: {name} [--ros-args [-p name:=value]... [--params-file FILE] "
             "[-r from:=to]...]", "", doc.strip(), "", "parameters:"]
    for spec in specs.values():
        unit = f" [{spec.unit}]" if spec.unit and spec.unit != "1" else ""
        default = str(spec.default).lower() if isinstance(spec.default, bool) else \
            f'"{spec.default}"' if isinstance(spec.default, str) else \
            "(not given)" if spec.default is None else repr(spec.default)
        lines.append(f"  {spec.name} = {default}{unit}: {spec.doc}")
    return "\n".join(lines)


def node_errors() -> tuple[type[BaseException], ...]:
    """The rclpy errors of a node's construction that are the user's input, not a bug."""
    from rclpy.exceptions import NameValidationException, ParameterException
    return (NameValidationException, ParameterException)


def build(make_node, refused: tuple[type[BaseException], ...]):
    """(node, None), or (None, the message) for a construction error of the `refused` kinds
    or rclpy's name and parameter errors. The half-built node is collected before rclpy shuts
    down (destroying its handles after the shutdown can crash)."""
    try:
        return make_node(), None
    except refused + node_errors() as exc:
        problem = str(exc)
    gc.collect()
    return None, problem


def run_node(make_node, name: str, refused: tuple[type[BaseException], ...] = (ValueError,),
             args: list[str] | None = None, usage: str = "") -> int:
    """Start rclpy on localhost, build the node, spin it until Ctrl-C or SIGTERM, and shut
    down cleanly (the node's close() first, if it has one). `--help` prints `usage`; a bad
    argument or a construction error of the `refused` kinds (and rclpy's name and parameter
    errors) is printed as `name: error: ...` with exit code 2. The node spins in a
    DirectExecutor (ros/executor.py: a single-threaded executor with one reused wait set that
    calls callbacks directly)."""
    import rclpy
    from rclpy.executors import ExternalShutdownException

    from .executor import DirectExecutor
    code = start_rclpy(name, usage or f"usage: {name} [--ros-args ...]", args)
    if code is not None:
        return code
    node, problem = build(make_node, refused)
    if node is None:
        rclpy.try_shutdown()
        return refuse(name, problem)
    executor = DirectExecutor(context=node.context)
    try:
        rclpy.spin(node, executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        if rclpy.ok(context=node.context):
            raise                    # a real failure while running
        # else: Ctrl-C or SIGTERM shut the context down while a callback was publishing
    finally:
        executor.shutdown()
        close = getattr(node, "close", None)
        if close is not None:
            close()
        node.destroy_node()
        rclpy.try_shutdown()
    if args is None:
        leave_now(0)
    return 0


def leave_now(code: int) -> None:
    """End a program whose node has shut down cleanly (its close(): recording finalised,
    servers closed; rclpy shut down) without the interpreter's own teardown of every module,
    which took 1.5-2.4 s after Ctrl-C on a loaded machine (0.05-0.09 s this way): a stop
    signal stops the node within 2 s. Only for a program run as such (main() without
    arguments), never inside another program."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
