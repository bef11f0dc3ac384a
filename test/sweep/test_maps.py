"""Maps and bifurcation diagrams from a sweep folder: regime boundaries between cells of
different regimes, the paper's figure points found from the presets and placed."""

import math

import numpy as np
import pytest
from sweep_helpers import tiny_spec

from drill_sim_ros.sweep.maps import _boundaries, plot_sweep
from drill_sim_ros.sweep.marks import figure_marks
from drill_sim_ros.sweep.spec import load_spec
from drill_sim_ros.sweep.store import SweepStore


def test_boundaries_lie_between_cells_of_different_regimes_only():
    ids = np.array([[0, 0, 1],
                    [0, 1, 1],
                    [-1, 1, 1]])                       # -1: a point not computed
    xe, ye = np.arange(4.0), np.arange(4.0) * 10
    segments = sorted(tuple(map(tuple, s)) for s in _boundaries(ids, xe, ye))
    assert segments == [((1.0, 10.0), (1.0, 20.0)), ((1.0, 10.0), (2.0, 10.0)),
                        ((2.0, 0.0), (2.0, 10.0))]


def identity_params(spec):
    import dataclasses
    return dataclasses.asdict(spec.base_params)


def test_the_paper_figure_points_of_the_two_maps():
    case3 = load_spec("case3_theta_w0")
    marks = {m.label: m.values for m in figure_marks(
        identity_params(case3), {a.name: list(a.values) for a in case3.axes})}
    assert marks == {"Fig. 10a": {"theta": 5.92, "w0": 75e3},
                     "Fig. 10b": {"theta": 9.9, "w0": 75e3},
                     "Fig. 10c": {"theta": 7.85, "w0": 75e3}}
    sec5 = load_spec("sec5_theta_mu_r")
    marks = {m.label: m.values for m in figure_marks(
        identity_params(sec5), {a.name: list(a.values) for a in sec5.axes})}
    assert set(marks) == {"Fig. 12a", "Fig. 12b, 14c", "Fig. 12c", "Fig. 12d", "Fig. 14a",
                          "Fig. 14b", "Fig. 14d, 15"}
    assert marks["Fig. 14d, 15"]["mu_r"] == 0.6
    assert marks["Fig. 12d"]["theta"] == pytest.approx(5 * math.pi)


def test_maps_and_bifurcation_diagrams_are_drawn(tmp_path):
    spec = tiny_spec("theta=5:10:4", "w0=60e3,75e3,90e3")
    store = SweepStore.open(tmp_path / "map", spec)
    rows = [{"point": p.index, "ssi": p.values["theta"] / 10, "status": 0,
             "regime": "stick-slip" if p.values["theta"] < 7 else "no stick-slip",
             "section_values": [p.values["theta"], p.values["theta"] + 1], "code_version": "v"}
            for p in spec.points]
    store.write_batch(rows, {p.index: p for p in spec.points}, "v")
    paths = plot_sweep(tmp_path / "map")
    assert [p.name for p in paths] == ["map_theta_w0.png"]
    line = tiny_spec("theta=5:10:4")
    store = SweepStore.open(tmp_path / "line", line)
    store.write_batch([dict(r, point=i) for i, r in enumerate(rows[:4])],
                      {p.index: p for p in line.points}, "v")
    paths = plot_sweep(tmp_path / "line")
    assert [p.name for p in paths] == ["bifurcation_theta.png"]
    assert all(p.stat().st_size < 200_000 for p in paths)


def test_a_bifurcation_diagram_of_steady_points_is_drawn(tmp_path):
    """All SSI about 1e-11 (the string steady at every speed): the SSI axis still shows its
    SSI = 1 line instead of a label drawn millions of pixels away (a FreeType overflow)."""
    line = tiny_spec("theta=5,10")
    store = SweepStore.open(tmp_path / "line", line)
    store.write_batch([{"point": p.index, "ssi": 3e-11, "status": 0,
                        "regime": "no stick-slip, steady", "code_version": "v",
                        "section_values": [p.values["theta"]]} for p in line.points],
                      {p.index: p for p in line.points}, "v")
    assert [p.name for p in plot_sweep(tmp_path / "line")] == ["bifurcation_theta.png"]
