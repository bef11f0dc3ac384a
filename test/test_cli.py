"""The drill-sim command as a user runs it."""

import subprocess
import sys

import numpy as np
import pytest

from drill_sim_ros.analysis.tracefile import load_trace
from drill_sim_ros.cli import main


def test_run_prints_metrics_and_saves_the_series(tmp_path, capsys):
    out = tmp_path / "run.npz"
    code = main(["run", "--scenario", "fig10a", "--duration", "8", "--set", "theta=5.92",
                 "--out", str(out), "--quiet"])
    text = capsys.readouterr().out
    assert code == 0
    for needle in ("real-time factor", "stick-slip severity", "mean ROP", "status: ok"):
        assert needle in text
    arrays, meta = load_trace(out)
    assert meta["scenario"] == "fig10a" and meta["params"]["theta"] == 5.92
    assert arrays["t"][-1] == pytest.approx(8.0, abs=2e-3)
    assert np.all(np.diff(arrays["t"]) > 0)


def test_run_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "run.npz"
    out.write_bytes(b"keep me")
    assert main(["run", "--scenario", "fig7a", "--duration", "1", "--out", str(out),
                 "--quiet"]) == 2
    assert "exists" in capsys.readouterr().err
    assert out.read_bytes() == b"keep me"


@pytest.mark.parametrize("args, needle", [
    (["run", "--set", "mu_r=abc"], "mu_r must be a number"),
    (["run", "--set", "nokey=1"], "unknown parameter 'nokey'"),
    (["run", "--set", "dt=0"], "dt"),
    (["run", "--scenario", "fig99"], "unknown scenario"),
    (["run", "--duration", "nan"], "duration"),
])
def test_bad_input_gives_a_clear_error(args, needle, capsys):
    assert main(args + ["--quiet"]) == 2
    assert needle in capsys.readouterr().err


def test_scenarios_lists_one_line_per_preset(capsys):
    assert main(["scenarios"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 23 and lines[0].startswith("fig7a")


def test_params_lists_every_field_with_units(capsys):
    assert main(["params"]) == 0
    text = capsys.readouterr().out
    assert "mu_r" in text and "[rad/s]" in text and "one of cutting, switch_friction" in text


@pytest.mark.parametrize("command", ["run", "scenarios", "params", "bench"])
def test_every_command_has_help(command):
    out = subprocess.run([sys.executable, "-m", "drill_sim_ros.cli", command, "--help"],
                         capture_output=True, text=True, check=True)
    assert "usage: drill-sim" in out.stdout


def test_unhealthy_run_reports_the_cause_and_exits_nonzero(capsys):
    code = main(["run", "--scenario", "fig12c", "--duration", "2", "--set",
                 "max_penetration=1e-6", "--quiet"])
    assert code == 1
    assert "outside the borehole" in capsys.readouterr().out
