"""ROS parameters derived from the parameter dataclasses (one declaration each).

Model parameters (`SimParams`) are `model.<name>`; rig settings keep their names with the
`limits.` group. Each gets a ParameterDescriptor with its unit and description, its range,
and read_only unless a runtime change has a physical meaning.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.node import Node

from ..model.fields import FieldSpec, coerce_value
from ..model.params import FIELD_SPECS, SimParams
from ..rig.settings import RIG_SPECS, RigSettings, field_name, ros_name

MODEL_PREFIX = "model."


def descriptor(spec: FieldSpec, ros_parameter: str) -> ParameterDescriptor:
    unit = f" [{spec.unit}]" if spec.unit and spec.unit != "1" else ""
    text = f"{spec.doc}{unit}"
    if spec.choices:
        text += f"; one of: {', '.join(spec.choices)}"
    d = ParameterDescriptor(name=ros_parameter, description=text, read_only=not spec.runtime)
    if spec.kind is float and spec.minimum is not None and spec.maximum is not None:
        d.floating_point_range = [FloatingPointRange(
            from_value=float(spec.minimum), to_value=float(spec.maximum), step=0.0)]
        if spec.open_lo:
            d.additional_constraints = f"greater than {spec.minimum}"
    elif spec.kind is int and spec.minimum is not None and spec.maximum is not None:
        d.integer_range = [IntegerRange(from_value=int(spec.minimum),
                                        to_value=int(spec.maximum), step=1)]
    return d


def declare_rig_settings(node: Node) -> RigSettings:
    """Declare every rig setting (defaults from RigSettings) and return their values."""
    values = {}
    for spec in RIG_SPECS.values():
        name = ros_name(spec.name)
        value = node.declare_parameter(name, spec.default, descriptor(spec, name)).value
        values[spec.name] = coerce_value(spec, value)
    return RigSettings(**values)


def declare_settings(node: Node, cls: type, specs: Mapping[str, FieldSpec]) -> Any:
    """Declare every field of a settings dataclass under its own name; return an instance."""
    values = {}
    for spec in specs.values():
        value = node.declare_parameter(spec.name, spec.default,
                                       descriptor(spec, spec.name)).value
        values[spec.name] = coerce_value(spec, value)
    return cls(**values)


def declare_model_params(node: Node, base: SimParams) -> SimParams:
    """Declare `model.*` with the defaults of `base` (the scenario's parameters); overrides
    from a params file or the command line win."""
    values = {}
    for spec in FIELD_SPECS.values():
        name = MODEL_PREFIX + spec.name
        default = getattr(base, spec.name)
        value = node.declare_parameter(name, default, descriptor(spec, name)).value
        values[spec.name] = coerce_value(spec, value)
    return base.replace(**values)


def split_changes(changes: Iterable[Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """ROS Parameter changes -> (model field changes, rig field changes), values coerced.

    Unknown names raise ValueError."""
    model: dict[str, Any] = {}
    rig: dict[str, Any] = {}
    for param in changes:
        if param.name.startswith(MODEL_PREFIX):
            key = param.name[len(MODEL_PREFIX):]
            model[key] = coerce_value(_spec(FIELD_SPECS, key, param.name), param.value)
        elif param.name == "use_sim_time":
            continue
        else:
            key = field_name(param.name)
            rig[key] = coerce_value(_spec(RIG_SPECS, key, param.name), param.value)
    return model, rig


def _spec(specs: Mapping[str, FieldSpec], key: str, ros_parameter: str) -> FieldSpec:
    if key not in specs:
        raise ValueError(f"unknown parameter {ros_parameter}")
    return specs[key]


def node_config_yaml() -> str:
    """The default config/sim_node.yaml, generated from the dataclasses."""
    lines = ["# sim_node defaults, generated from drill_sim_ros.rig.settings.RigSettings",
             "# (python -m drill_sim_ros.ros.parameters > config/sim_node.yaml).",
             "# Model parameters go under model: (see 'drill-sim params'); they override the",
             "# scenario preset. Example: model: {mu_r: 0.6, theta: 9.4}",
             "sim_node:", "  ros__parameters:"]
    groups: dict[str, list[str]] = {}
    for spec in RIG_SPECS.values():
        name = ros_name(spec.name)
        value = spec.default
        group, _, leaf = name.rpartition(".")
        unit = f" [{spec.unit}]" if spec.unit and spec.unit != "1" else ""
        entry = f"{leaf}: {_yaml_scalar(value)}  # {spec.doc}{unit}"
        groups.setdefault(group, []).append(entry)
    for group, entries in groups.items():
        indent = "    " if not group else "      "
        if group:
            lines.append(f"    {group}:")
        lines.extend(indent + e for e in entries)
    return "\n".join(lines) + "\n"


def _yaml_scalar(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    return repr(value)


if __name__ == "__main__":
    print(node_config_yaml(), end="")
