"""Top-drive control laws for the sweep's `controller` axis, behind the controller interface
shared with the rig (stream D2's drill_sim_ros/rig/controllers.py):

    CONTROLLER_LAWS                                   # names a sweep accepts
    make_controller(law, params) -> TopDriveController
    ctl.drive_params()                                # SimParams changes, applied once
    ctl.command(target_speed, sample, t) -> float     # top-drive set point (rad/s)

TO BE REPLACED: rig/controllers.py (CONTROLLER_LAWS = none, stiff_pi, soft_torque, ztorque)
was not on this branch when the sweep was written. Until it is, this thin adapter offers
"none" (the driller's speed, unchanged) and "soft_torque" (rig/soft_torque.py's
SoftTorqueController, tuned by its documented rule); when it lands, this module should only
re-export rig.controllers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Protocol

from ..model.params import FIELD_SPECS, SimParams
from ..rig.soft_torque import SoftTorqueController, characteristic_impedance

CONTROLLER_LAWS: tuple[str, ...] = ("none", "soft_torque")
SOFT_TORQUE_CUTOFF_HZ = 0.05       # the soft_torque node's default corner


class TopDriveController(Protocol):
    law: str

    def reset(self) -> None: ...

    def drive_params(self) -> dict[str, float]: ...

    def command(self, target_speed: float, sample: Mapping[str, float], t: float) -> float: ...


class NoController:
    """The driller's target speed goes to the top drive unchanged."""

    law = "none"

    def reset(self) -> None:
        pass

    def drive_params(self) -> dict[str, float]:
        return {}

    def command(self, target_speed: float, sample: Mapping[str, float], t: float) -> float:
        return target_speed


class SoftTorqueLaw:
    """SoftTorque on the surface torque: omega = target - HPF(T_surface) / Z, Z matched to
    the string (rig/soft_torque.py): the pipe's characteristic impedance I_0 sqrt(G rho), or
    sqrt(k_t J) of a lumped string. Commands stay within the theta parameter's range."""

    law = "soft_torque"

    def __init__(self, params: SimParams, cutoff_hz: float = SOFT_TORQUE_CUTOFF_HZ) -> None:
        impedance = math.sqrt(params.kt_lumped * params.J_lumped) if params.lumped else \
            characteristic_impedance(params.G, params.rho, params.D_p1, params.D_p2)
        theta = FIELD_SPECS["theta"]
        self._ctl = SoftTorqueController(impedance, cutoff_hz, 0.0, float(theta.maximum))

    @property
    def impedance(self) -> float:
        return self._ctl.impedance

    def reset(self) -> None:
        self._ctl.reset()

    def drive_params(self) -> dict[str, float]:
        return {}

    def command(self, target_speed: float, sample: Mapping[str, float], t: float) -> float:
        return self._ctl.command(target_speed, sample["surface_torque"], t)


def make_controller(law: str, params: SimParams, **settings: float) -> TopDriveController:
    """The controller `law` for a rig with `params`."""
    if law == "none":
        return NoController()
    if law == "soft_torque":
        return SoftTorqueLaw(params, **settings)
    raise ValueError(f"unknown controller {law!r}; known: {', '.join(CONTROLLER_LAWS)}")
