"""The paper's figure points on a sweep: every scenario preset (config/fig*.yaml) whose
parameters are the sweep's base parameters except on the swept fields lies on the sweep's
grid (or between its points); its values of those fields place it, its figure labels it."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from ..scenarios import list_scenarios
from .axes import CONTROLLER

IGNORED = {"initial_state"}       # a preset's start does not make it another point


@dataclass(frozen=True)
class FigureMark:
    """A paper figure at `values` (by axis name), labelled `label` ('Fig. 10a')."""

    label: str
    values: dict[str, Any]
    verdict: str


def figure_marks(base_params: dict[str, Any], axes: dict[str, list[Any]]) -> list[FigureMark]:
    """The presets that differ from `base_params` (SimParams fields by name, as stored with
    the sweep) only on swept fields, within the swept ranges; presets at the same point are
    merged into one mark ('Fig. 14d, 15')."""
    swept = set(axes) - {CONTROLLER}
    marks: dict[tuple, FigureMark] = {}
    for s in list_scenarios():
        if not s.figure:
            continue
        p = dataclasses.asdict(s.params)
        if any(not _same(p[k], v) for k, v in base_params.items()
               if k not in swept and k not in IGNORED and k in p):
            continue
        values = {k: p[k] for k in swept}
        if not all(_inside(values[k], axes[k]) for k in swept):
            continue
        if CONTROLLER in axes:
            values[CONTROLLER] = "none"
        key = tuple(sorted((k, round(v, 9) if isinstance(v, float) else v)
                           for k, v in values.items()))
        old = marks.get(key)
        label = f"{old.label}, {s.figure}" if old else f"Fig. {s.figure}"
        marks[key] = FigureMark(label, values, old.verdict if old else s.verdict)
    return list(marks.values())


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, (int, float)):
        return math.isclose(a, b, rel_tol=1e-12, abs_tol=0.0) or a == b
    return a == b


def _inside(value: Any, values: list[Any]) -> bool:
    """Whether `value` is one of `values` or, for numbers, within their range."""
    if any(_same(value, v) for v in values):
        return True
    numbers = [v for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)]
    return isinstance(value, (int, float)) and len(numbers) > 1 and \
        min(numbers) <= value <= max(numbers)
