"""Small specs for the sweep tests."""

from drill_sim_ros.sweep.axes import parse_axis_option
from drill_sim_ros.sweep.spec import SweepSpec, load_spec


def tiny_spec(*axes: str, **options) -> SweepSpec:
    """A spec from the command line's pieces: axes as NAME=VALUES, options as spec keys
    (default: Case III, Fig. 10b, 2 s points)."""
    options.setdefault("base", "fig10b")
    options.setdefault("duration", 2.0)
    return load_spec(None, options, tuple(parse_axis_option(a) for a in axes))
