"""The network rule: DDS must never send a packet off this machine unless the user says so."""

import os


def confine_dds_to_localhost() -> None:
    """Set ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless the user chose a range.

    Call before rclpy.init. To reach other hosts on purpose, export
    ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET (or ROS_STATIC_PEERS) before starting."""
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")


def run_node(make_node, name: str, refused: tuple[type[BaseException], ...] = (ValueError,),
             args: list[str] | None = None) -> int:
    """Start rclpy on localhost, build the node, spin it until Ctrl-C or SIGTERM, and shut
    down cleanly (the node's close() first, if it has one). A construction error of the
    `refused` kinds is printed as `name: error: ...` with exit code 2."""
    import sys

    import rclpy
    from rclpy.executors import ExternalShutdownException
    confine_dds_to_localhost()
    rclpy.init(args=args)
    try:
        node = make_node()
    except refused as exc:
        print(f"{name}: error: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        if rclpy.ok(context=node.context):
            raise                    # a real failure while running
        # else: Ctrl-C or SIGTERM shut the context down while a callback was publishing
    finally:
        close = getattr(node, "close", None)
        if close is not None:
            close()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
