"""Real rclpy in-process: each test gets a private context and its rigs are torn down."""

import pytest
import rclpy
from rig_harness import Rig


@pytest.fixture
def context():
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    yield ctx
    rclpy.try_shutdown(context=ctx)


@pytest.fixture
def make_rig(context):
    rigs = []

    def make(**params) -> Rig:
        params.setdefault("status_line", False)
        rig = Rig(context, **params)
        rigs.append(rig)
        return rig

    yield make
    for rig in rigs:
        rig.close()
