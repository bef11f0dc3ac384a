"""One-way layering: model/ imports only numpy, numba and the standard library (never rclpy);
analysis/, rig/, live/, telemetry/, wits/, sweep/ and the offline tools import no rclpy
either; only ros/ does."""

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "drill_sim_ros"
MODEL_ALLOWED = {"numpy", "numba"}


def imported_roots(path: Path) -> set[str]:
    roots = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            roots.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            roots.add(node.module.split(".")[0])
    return roots


def test_model_imports_only_numpy_numba_and_stdlib():
    stdlib = set(sys.stdlib_module_names)
    for path in sorted((PACKAGE / "model").glob("*.py")):
        foreign = imported_roots(path) - stdlib - MODEL_ALLOWED
        assert not foreign, f"{path.name} imports {sorted(foreign)}"


def test_offline_layers_import_no_rclpy():
    for sub in ("model", "analysis", "rig", "live", "telemetry", "wits", "sweep"):
        for path in sorted((PACKAGE / sub).glob("*.py")):
            assert "rclpy" not in imported_roots(path), path


def test_importing_model_and_cli_loads_no_rclpy():
    code = ("import sys, drill_sim_ros.model, drill_sim_ros.cli, drill_sim_ros.analysis.metrics,"
            " drill_sim_ros.rig.commands, drill_sim_ros.rig.flags, drill_sim_ros.rig.pacing,"
            " drill_sim_ros.telemetry.closed_loop, drill_sim_ros.wits.feed,"
            " drill_sim_ros.wits.server;"
            "print('rclpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=PACKAGE.parent)
    assert out.stdout.strip() == "False"


def test_every_rclpy_entry_point_confines_dds_to_localhost():
    for path in sorted(PACKAGE.rglob("*.py")):
        text = path.read_text()
        if "rclpy.init(" in text:
            assert "confine_dds_to_localhost()" in text, path
