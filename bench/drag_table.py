"""Pick-up and slack-off hook loads of a field preset sliding without rotation, off bottom:
the N-element string with and without `axial_drag` against the soft-string model
(docs/verification.md, "Drag while sliding").

    python bench/drag_table.py [SCENARIO] [ELEMENTS] [SPEED_M_S] [SECONDS]
    python bench/drag_table.py field_3km 100 0.3 25

Each dynamic run starts steady at the preset's depth with the top drive stopped and W_0 = 0,
pulls out at SPEED for SECONDS, then runs in at SPEED for 0.8 SECONDS (the bit stays off
bottom), and takes the mean hook load of the second half of each phase and the elements'
summed wall normal force (five snapshots per phase). The soft-string rows use Eq. 9's
friction at the sliding speed, mu_r g9(SPEED), with the collars frictionless (the
N-element BHA has no wall contact) and, for reference, with them. Prints numbers; asserts
nothing.
"""

from __future__ import annotations

import os
import sys

import numpy as np

from drill_sim_ros.analysis.torque_drag import sliding_off_bottom
from drill_sim_ros.model import layout
from drill_sim_ros.model.coefficients import kernel_param_values
from drill_sim_ros.model.forces import regularized_friction
from drill_sim_ros.model.simulator import Simulator
from drill_sim_ros.scenarios import load_scenario

HOOK = layout.SAMPLE_FIELDS.index("hook_load")


def phase(sim: Simulator, v0: float, seconds: float) -> tuple[float, float]:
    """(mean hook load of the second half, mean summed normal force) of one phase, N."""
    sim.set_inputs(v0=v0)
    steps, every = round(seconds / sim.params.dt / 10), 100
    hooks, normal = [], []
    for chunk in range(10):
        trace = np.zeros((steps // every + 1, layout.N_SAMPLE))
        result = sim.advance(steps, trace, every)
        if not result.ok:
            raise RuntimeError(sim.status_message())
        if chunk >= 5:
            hooks.append(trace[:sim.last_trace_rows, HOOK].mean())
            normal.append(sim.element_loads()["F_n"].sum())
    return float(np.mean(hooks)), float(np.mean(normal))


def sliding_friction(p, speed: float) -> float:
    """mu_r g9(speed): Eq. 9's friction coefficient at a sliding speed (m/s), with the
    kernel's own argument scale."""
    return p.mu_r * regularized_friction(speed, kernel_param_values(p)["friction_scale"])


def dynamic_rows(name: str, elements: int, speed: float, seconds: float) -> list[str]:
    scenario = load_scenario(name)
    lines = []
    for drag in (False, True):
        p = scenario.params.replace(elements=elements, theta=0.0, w0=0.0, v0=-speed,
                                    axial_drag=drag)
        sim = Simulator(p, well=scenario.well)
        up, normal_up = phase(sim, -speed, seconds)
        down, normal_down = phase(sim, speed, 0.8 * seconds)
        mu = sliding_friction(p, speed)
        expected = (f"  (2 mu_eff sum F_n = {mu * (normal_up + normal_down) / 1e3:.1f} kN)"
                    if drag else "")
        lines.append(f"dynamic, axial_drag {str(drag).lower():5s}  pick-up {up / 1e3:8.1f} kN  "
                     f"slack-off {down / 1e3:8.1f} kN  apart {(up - down) / 1e3:7.1f} kN"
                     + expected)
    return lines


def soft_string_rows(name: str, speed: float) -> list[str]:
    scenario = load_scenario(name)
    p = scenario.params
    mu = sliding_friction(p, speed)
    still = sliding_off_bottom(p.replace(mu_r=0.0), scenario.well, -speed).hook_load
    lines = [f"mu_eff = mu_r g9({speed:g} m/s) = {mu:.3f}; soft-string weight along the hole "
             f"{still / 1e3:.1f} kN"]
    for collars, label in ((0.0, "collars frictionless"), (None, "collars with friction")):
        q = p.replace(mu_r=mu)
        up = sliding_off_bottom(q, scenario.well, -speed, collar_friction=collars).hook_load
        down = sliding_off_bottom(q, scenario.well, speed, collar_friction=collars).hook_load
        lines.append(f"soft string, {label:22s} pick-up {up / 1e3:8.1f} kN  slack-off "
                     f"{down / 1e3:8.1f} kN  apart {(up - down) / 1e3:7.1f} kN")
    return lines


def main(argv: list[str]) -> int:
    name = argv[0] if argv else "field_3km"
    elements = int(argv[1]) if len(argv) > 1 else 100
    speed = float(argv[2]) if len(argv) > 2 else 0.3
    seconds = float(argv[3]) if len(argv) > 3 else 25.0
    print(f"{name}, {elements} elements, sliding at {speed:g} m/s, phases of {seconds:g} and "
          f"{0.8 * seconds:g} s (load average {os.getloadavg()[0]:.1f})")
    print("\n".join(dynamic_rows(name, elements, speed, seconds)))
    print("\n".join(soft_string_rows(name, speed)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
