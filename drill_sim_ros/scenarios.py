"""Scenario presets: one small YAML file per paper figure in `config/`.

    figure: "12a"                 # the paper figure it reproduces
    case: section5                # a key of model.cases.CASES
    claim: >-                     # what the paper says happens
      ...
    duration: 60                  # s of simulated time
    overrides:                    # SimParams fields; numbers may be written as 5*pi/3
      theta: "5*pi/3"

Unknown keys, unknown parameters and bad values raise `ScenarioError` naming the file and key.
"""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from .model.cases import CASES, case_params
from .model.fields import coerce_value
from .model.params import FIELD_SPECS, SimParams, parse_number

SCENARIO_KEYS = {"figure", "case", "claim", "duration", "overrides"}
REQUIRED_KEYS = {"case", "claim", "duration"}
NON_SCENARIO_FILES = {"sim_node.yaml"}


class ScenarioError(ValueError):
    """A scenario file or name that cannot be used; the message says why."""


@dataclass(frozen=True)
class Scenario:
    """A preset: the parameters of one paper figure and what it should show."""

    name: str
    figure: str
    case: str
    claim: str
    duration: float
    overrides: dict[str, Any]
    params: SimParams
    path: Path


def scenario_dirs() -> list[Path]:
    """Where presets are looked up: $DRILL_SIM_CONFIG, the source tree's config/, then the
    installed share/drill_sim_ros/config (pip or colcon)."""
    dirs = []
    if os.environ.get("DRILL_SIM_CONFIG"):
        dirs.append(Path(os.environ["DRILL_SIM_CONFIG"]))
    dirs.append(Path(__file__).resolve().parent.parent / "config")
    dirs.append(Path(sys.prefix) / "share" / "drill_sim_ros" / "config")
    try:
        from ament_index_python.packages import get_package_share_directory
        dirs.append(Path(get_package_share_directory("drill_sim_ros")) / "config")
    except Exception:  # not on a ROS install, or the package is not in the ament index
        pass
    return [d for d in dirs if d.is_dir()]


def list_scenarios() -> list[Scenario]:
    """Every preset found, sorted by name (the first directory wins on a name clash)."""
    found: dict[str, Path] = {}
    for d in scenario_dirs():
        for path in sorted(d.glob("*.yaml")):
            if path.name not in NON_SCENARIO_FILES:
                found.setdefault(path.stem, path)
    return [load_scenario_file(path) for _, path in sorted(found.items(), key=_natural_key)]


def _natural_key(item: tuple[str, Path]) -> tuple:
    name = item[0]
    digits = "".join(c for c in name if c.isdigit())
    return (int(digits) if digits else math.inf, name)


def load_scenario(name_or_path: str) -> Scenario:
    """A preset by name (fig12a) or by path to a YAML file."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or path.exists():
        if not path.is_file():
            raise ScenarioError(f"scenario file {path} does not exist")
        return load_scenario_file(path)
    for d in scenario_dirs():
        candidate = d / f"{name_or_path}.yaml"
        if candidate.is_file():
            return load_scenario_file(candidate)
    known = sorted({p.stem for d in scenario_dirs() for p in d.glob("*.yaml")}
                   - {Path(n).stem for n in NON_SCENARIO_FILES})
    raise ScenarioError(f"unknown scenario {name_or_path!r}; known: {', '.join(known)}")


def load_scenario_file(path: Path) -> Scenario:
    """Parse and validate one preset file."""
    try:
        doc = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ScenarioError(f"{path}: cannot read scenario: {exc}") from None
    if not isinstance(doc, dict):
        raise ScenarioError(f"{path}: a scenario is a mapping of {sorted(SCENARIO_KEYS)}")
    unknown = set(doc) - SCENARIO_KEYS
    missing = REQUIRED_KEYS - set(doc)
    if unknown or missing:
        raise ScenarioError(f"{path}: unknown key(s) {sorted(unknown)}, missing {sorted(missing)}"
                            f"; a scenario has {sorted(SCENARIO_KEYS)}")
    case = str(doc["case"])
    if case not in CASES:
        raise ScenarioError(f"{path}: unknown case {case!r}; known: {', '.join(CASES)}")
    duration = doc["duration"]
    if isinstance(duration, bool) or not isinstance(duration, (int, float)) \
            or not (0 < duration < math.inf):
        raise ScenarioError(f"{path}: duration must be a positive number of seconds, "
                            f"got {duration!r}")
    overrides = doc.get("overrides") or {}
    if not isinstance(overrides, dict):
        raise ScenarioError(f"{path}: overrides must be a mapping of parameter: value")
    try:
        values = {k: _override_value(k, v) for k, v in overrides.items()}
        params = case_params(case, **values)
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"{path}: {exc}") from None
    return Scenario(path.stem, str(doc.get("figure", "")), case, str(doc["claim"]).strip(),
                    float(duration), values, params, path)


def _override_value(key: str, value: Any) -> Any:
    spec = FIELD_SPECS.get(key)
    if spec is None:
        raise ValueError(f"unknown parameter {key!r} in overrides; see 'drill-sim params'")
    if spec.kind in (float, int) and isinstance(value, str):
        value = parse_number(value)
    return coerce_value(spec, value)
