"""Quasi-static soft-string torque and drag along a well path: the cross-check the dynamic
N-element string is verified against (docs/verification.md, "Torque and drag").

The model is that of Johancsik, Friesen and Dawson, "Torque and drag in directional wells -
prediction and measurement", IADC/SPE 11380 (1983; JPT 36(6), 1984): the string is a cable
lying on the low or high side of the hole (no bending stiffness), loaded by its buoyed weight,
the axial force and the wall's normal force and friction. Here it is written in vectors, with
s the measured depth (down), t the unit tangent, h the high-side direction and a = t x h:

    normal force of a segment   N = | F beta u - W sin(I) h |
        (~ sqrt((F dA sin I)^2 + (F dI - W sin I)^2), Johancsik's Eq. with dI the build)
    tension, bottom to top      F_top = F_bottom + W cos(I) - mu N v_axial / |v|
    torque, bottom to top       M_top = M_bottom + mu N r (omega r) / |v|

with W the segment's buoyed weight, r its contact radius, v = (v_axial, omega r) the pipe's
sliding velocity at the wall (v_axial > 0 into the hole): the friction force mu N opposes it,
so pure rotation (v_axial = 0) puts all friction into torque, pure sliding all into drag;
beta is the segment's dogleg and u the direction of t_bottom - t_top (the arc's exact
tension term, where the chord would fall short by beta^2 / 24).
F is the effective tension (buoyancy factor method: weights in mud, valid where the mud is the
same inside and outside), positive in tension; at the bit F = -WOB and M = bit torque. Each
segment is integrated with a predictor-corrector (N from F at the segment's middle), so the
profile converges with the second power of `step`. Buckling and the pipe's stiffness are out
of scope, as in the original model.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..model.coefficients import tube_section
from ..model.initial import steady_bit_loads
from ..model.params import SimParams
from ..model.well_path import WellPath, WellPathError


@dataclass(frozen=True)
class StringSection:
    """A stretch of the string with one buoyed weight (N/m) and contact radius (m), and its
    own friction factor (None: the one torque_and_drag is given)."""

    length: float
    weight: float
    radius: float
    friction: float | None = None


@dataclass(frozen=True, eq=False)
class TorqueDragProfile:
    """Effective tension (N) and torque (N m) along the string, surface first."""

    md: np.ndarray            # node depths (m), the string's top first, the bit last
    tension: np.ndarray       # N, positive in tension
    torque: np.ndarray        # N m
    normal_force: np.ndarray  # N/m on each segment between nodes (one fewer than md)

    @property
    def hook_load(self) -> float:
        """Tension at the top of the string (N): the hook load without the blocks."""
        return float(self.tension[0])

    @property
    def surface_torque(self) -> float:
        """Torque at the top of the string (N m)."""
        return float(self.torque[0])


def buoyed_weight(density: float, outer: float, inner: float, mud_density: float,
                  g: float = 9.81) -> float:
    """Weight in mud per length (N/m) of a tube: rho A g (1 - rho_mud / rho)."""
    return density * tube_section(outer, inner).area * g * (1.0 - mud_density / density)


def string_from_params(p: SimParams, mud_density: float,
                       collar_friction: float | None = None) -> list[StringSection]:
    """The paper's string in soft-string terms, bit first: the BHA (drill collars, L_c) and
    the drill pipe (L_p), with the model's own density and diameters. collar_friction 0 is
    the BHA as the N-element model has it, without wall contact."""
    return [StringSection(p.L_c, buoyed_weight(p.rho, p.D_c1, p.D_c2, mud_density, p.g),
                          p.D_c1 / 2.0, collar_friction),
            StringSection(p.L_p, buoyed_weight(p.rho, p.D_p1, p.D_p2, mud_density, p.g),
                          p.D_p1 / 2.0)]


def torque_and_drag(well: WellPath, md_bit: float, string: Sequence[StringSection],
                    wob: float, bit_torque: float, friction: float, *,
                    axial_speed: float = 0.0, rotary_speed: float = 1.0,
                    step: float = 1.0) -> TorqueDragProfile:
    """Tension and torque from the bit (at `md_bit`) up the sections of `string` (bit
    first), at most `step` m per segment; `friction` is the friction factor mu, speeds in
    m/s (positive into the hole) and rad/s set the direction of the friction force only."""
    if not math.hypot(axial_speed, rotary_speed) > 0.0:
        raise ValueError("the string must move (axial or rotary speed) for friction to have "
                         "a direction")
    if not (friction >= 0.0 and step > 0.0):
        raise ValueError(f"friction {friction} must be >= 0 and step {step} m > 0")
    md, weight, radius, mu = _nodes(md_bit, string, step, friction)
    if md[0] < well.md_range[0] - 1e-9:
        raise WellPathError(f"the string reaches above the survey: top at {md[0]:g} m, the "
                            f"survey starts at {well.md_range[0]:g} m")
    seg = np.diff(md)
    load = weight * seg
    cos_inc, turn2, cross, low2 = _segment_geometry(well.at(np.maximum(md, well.md_range[0]))
                                                    .tangent)
    v = np.hypot(axial_speed, rotary_speed * radius)
    drag = (mu * axial_speed / v).tolist()
    twist = (mu * rotary_speed * radius ** 2 / v).tolist()
    n = len(md) - 1
    tension, torque, normal = np.empty(n + 1), np.empty(n + 1), np.empty(n)
    f_bottom, m_bottom = -float(wob), float(bit_torque)
    tension[n], torque[n] = f_bottom, m_bottom
    geometry = zip(load.tolist(), cos_inc.tolist(), turn2.tolist(), cross.tolist(),
                   low2.tolist())
    for i, (w, c, a, b, g) in zip(range(n - 1, -1, -1), list(geometry)[::-1]):
        f_mid = f_bottom                     # segment i: from node i + 1 (bottom) up to node i
        for _ in range(2):                   # predictor, then corrector at the middle
            force = math.sqrt(max(f_mid * f_mid * a + 2.0 * f_mid * w * b + w * w * g, 0.0))
            df = w * c - force * drag[i]
            f_mid = f_bottom + df / 2.0
        f_bottom += df
        m_bottom += force * twist[i]
        tension[i], torque[i], normal[i] = f_bottom, m_bottom, force
    return TorqueDragProfile(md, tension, torque, normal / seg)


def _segment_geometry(t: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per segment between consecutive tangents: cos of the mean inclination, and the dot
    products of the turn vector beta u and the low-side vector -sin(I) h, from which
    |F beta u + W (-sin(I) h)| follows for any F and W."""
    mean = t[:-1] + t[1:]
    mean /= np.linalg.norm(mean, axis=1, keepdims=True)
    cos_inc = mean[:, 2]
    low = np.array([0.0, 0.0, 1.0]) - cos_inc[:, None] * mean        # = -sin(I) h
    turn = t[1:] - t[:-1]
    chord = np.linalg.norm(turn, axis=1)
    scale = np.where(chord > 1e-12, 2.0 * np.arcsin(np.minimum(chord / 2.0, 1.0))
                     / np.maximum(chord, 1e-300), 1.0)
    turn *= scale[:, None]      # the dogleg's length: the chord would be 2 sin(beta / 2)
    return (cos_inc, np.einsum("ij,ij->i", turn, turn), np.einsum("ij,ij->i", turn, low),
            np.einsum("ij,ij->i", low, low))


def _nodes(md_bit: float, string: Sequence[StringSection], step: float, friction: float
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Node depths (top first) and each segment's weight, radius and friction factor."""
    if not string:
        raise ValueError("the string has no sections")
    depths, columns = [np.array([md_bit])], ([], [], [])
    bottom = md_bit
    for s in string:
        mu = friction if s.friction is None else s.friction
        if not (s.length > 0.0 and math.isfinite(s.weight) and s.radius > 0.0 and mu >= 0.0):
            raise ValueError(f"string section {s}: length and radius must be > 0, the "
                             "weight finite, the friction factor >= 0")
        count = max(1, math.ceil(s.length / step - 1e-9))
        depths.append(np.linspace(bottom, bottom - s.length, count + 1)[1:])
        for column, value in zip(columns, (s.weight, s.radius, mu)):
            column.append(np.full(count, value))
        bottom -= s.length
    md = np.concatenate(depths)[::-1]
    weight, radius, mu = (np.concatenate(c)[::-1] for c in columns)
    return md, weight, radius, mu


def rotating_on_bottom(p: SimParams, well: WellPath, step: float = 1.0) -> TorqueDragProfile:
    """Torque and drag of the paper's string drilling steadily at the parameters' inputs:
    the bit at md L_c + L_p, WOB and bit torque of the steady cutting law (Eqs. 14-16 at
    d0 = 2 pi V0 / theta), friction factor mu_r, turning at theta and advancing at V0."""
    t_b, w_b, _ = steady_bit_loads(p, p.theta, p.v0, p.w0)
    return torque_and_drag(well, p.L_c + p.L_p, string_from_params(p, well.mud_density), w_b,
                           t_b, p.mu_r, axial_speed=p.v0, rotary_speed=p.theta, step=step)


def sliding_off_bottom(p: SimParams, well: WellPath, axial_speed: float, *,
                       collar_friction: float | None = None, step: float = 1.0
                       ) -> TorqueDragProfile:
    """Hook load of the paper's string sliding without rotation, off bottom (no WOB, no bit
    torque), the bit at md L_c + L_p: picking up (axial_speed < 0, out of the hole) or
    slacking off (> 0); all the friction mu_r N is drag. collar_friction as in
    string_from_params."""
    return torque_and_drag(well, p.L_c + p.L_p,
                           string_from_params(p, well.mud_density, collar_friction), 0.0, 0.0,
                           p.mu_r, axial_speed=axial_speed, rotary_speed=0.0, step=step)


def depth_table(p: SimParams, well: WellPath, step: float = 1.0) -> list[str]:
    """Tension, torque and wall normal force (of the segment below) of `rotating_on_bottom`
    at the survey stations, the top of the BHA and the bit, one line each (kN, kN m, N/m)."""
    prof = rotating_on_bottom(p, well, step)
    marks = sorted({*well.survey.md.tolist(), 0.0, p.L_p, p.L_p + p.L_c})
    lines = [f"{'md m':>8} {'tvd m':>8} {'inc deg':>8} {'tension kN':>11} {'torque kN m':>12} "
             f"{'N/m below':>10}"]
    for md in (m for m in marks if m <= p.L_p + p.L_c):
        i = int(np.argmin(np.abs(prof.md - md)))
        at = well.at(prof.md[i])
        contact = prof.normal_force[min(i, len(prof.normal_force) - 1)]
        lines.append(f"{prof.md[i]:8.0f} {float(at.tvd):8.1f} {math.degrees(at.inc):8.1f} "
                     f"{prof.tension[i] / 1e3:11.1f} {prof.torque[i] / 1e3:12.2f} "
                     f"{contact:10.1f}")
    lines.append(f"hook load {prof.hook_load / 1e3:.1f} kN, surface torque "
                 f"{prof.surface_torque / 1e3:.2f} kN m (mu = {p.mu_r:g}, WOB "
                 f"{-prof.tension[-1] / 1e3:.1f} kN, bit torque {prof.torque[-1] / 1e3:.2f} "
                 f"kN m)")
    return lines


def main(argv: list[str] | None = None) -> int:
    """`python -m drill_sim_ros.analysis.torque_drag SCENARIO [STEP_M]`: the soft-string
    profile of a scenario with a well, rotating on bottom."""
    import sys

    from ..scenarios import ScenarioError, load_scenario
    args = sys.argv[1:] if argv is None else argv
    try:
        if len(args) not in (1, 2):
            raise ValueError("usage: python -m drill_sim_ros.analysis.torque_drag SCENARIO "
                             "[STEP_M]")
        s = load_scenario(args[0])
        if s.well is None:
            raise ValueError(f"scenario {s.name} has no well: section")
        print("\n".join(depth_table(s.params, s.well, float(args[1]) if args[1:] else 1.0)))
    except BrokenPipeError:             # piped into head and closed early
        sys.stderr.close()
    except (ScenarioError, ValueError) as exc:
        print(f"torque_drag: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
