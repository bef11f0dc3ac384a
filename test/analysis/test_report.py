"""`analyze` of a real sim_node recording: plots, summary page, damaged and foreign files, and
metrics equal to the core's for the same scenario run in memory."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from drill_sim_ros.analysis import metrics as M
from drill_sim_ros.analysis.plots import decimate_indices, mode_spans
from drill_sim_ros.analysis.recording import STATE_TOPIC, load
from drill_sim_ros.analysis.report import analyze
from drill_sim_ros.cli import main
from drill_sim_ros.model.run import simulate
from drill_sim_ros.scenarios import load_scenario

REPO = Path(__file__).resolve().parents[2]
SCENARIO = "fig10a"
# the free-running node records until the file holds about 170 s of fig10a (41 kB per
# simulated second at 100 Hz): long enough for the stick-slip to settle however fast the
# machine runs it (8 s of wall time gave 117 s on a loaded machine, too short to settle)
RECORDED_BYTES = 7_000_000
RUN_DEADLINE = 90.0             # s of wall time at most
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
COMPARED = ("ssi", "stick_fraction", "bounce_fraction", "mean_rop", "contact_fraction",
            "bit_speed_min", "bit_speed_max", "quadrant_I", "quadrant_II", "quadrant_III",
            "quadrant_IV", "whirl_forward_share", "whirl_backward_share",
            "whirl_backward_speed_share", "whirl_net_revolutions", "whirl_max_abs_psi_dot",
            "whirl_max_ratio")


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Path:
    """sim_node in free run (fig10a, recording on) until RECORDED_BYTES, stopped with SIGINT."""
    pytest.importorskip("rclpy")
    path = tmp_path_factory.mktemp("rec") / f"{SCENARIO}.mcap"
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               PYTHONPATH=os.pathsep.join(filter(None, [str(REPO),
                                                        os.environ.get("PYTHONPATH")])))
    node = subprocess.Popen(
        [sys.executable, "-m", "drill_sim_ros.ros.sim_node", "--ros-args",
         "-p", "record.enabled:=true", "-p", f"record.path:={path}", "-p",
         f"scenario:={SCENARIO}", "-p", "real_time_factor:=0.0", "-p", "status_line:=false"],
        env=env, cwd=path.parent, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 60.0
        while not path.exists() and node.poll() is None and time.monotonic() < deadline:
            time.sleep(0.1)
        deadline = time.monotonic() + RUN_DEADLINE
        while node.poll() is None and time.monotonic() < deadline and \
                (not path.exists() or path.stat().st_size < RECORDED_BYTES):
            time.sleep(0.2)
        node.send_signal(signal.SIGINT)
        out, _ = node.communicate(timeout=60.0)
    finally:
        if node.poll() is None:
            node.kill()
            node.wait()
    assert path.exists() and path.stat().st_size > 100_000, out.decode(errors="replace")
    return path


@pytest.fixture(scope="module")
def result(recording, tmp_path_factory):
    """Metrics over every sample (skip 0): comparable with the core run from t = 0."""
    return analyze(recording, tmp_path_factory.mktemp("out") / "analysis", progress=False,
                   skip=0.0)


def test_plots_are_real_pngs_linked_from_the_page(result):
    assert result.complete
    names = [p.name for p in result.plots]        # a lumped case: no lateral plots
    assert names == ["speeds.png", "bit_loads.png", "phase_portraits.png"]
    assert not (result.page.parent / "cross_section.png").exists()
    page = result.page.read_text()
    summary = (result.page.parent / "summary.md").read_text()
    for plot in result.plots:
        data = plot.read_bytes()
        assert data[:8] == PNG_MAGIC, plot
        assert len(data) > 10_000, plot
        assert f"src='{plot.name}'" in page and f"href='{plot.name}'" in page
        assert f"({plot.name})" in summary
    for text in (page, summary):
        assert "Metrics" in text and "SSI per 20 s window" in text and SCENARIO in text
        assert "Model parameters" in text


def test_metrics_equal_the_core_run_over_the_same_span(recording, result):
    rec = load(recording, {STATE_TOPIC})
    series = rec.topics[STATE_TOPIC]
    labels = str(series.fields["layout.dim.0.label"][0]).split(",")
    model_t = np.asarray(series.fields["data"], dtype=float)[:, labels.index("t")]
    # rec.state()["t"] is the recording's clock (the /mwd/state layout's own 't' is replaced
    # by it); without resets both are the simulated time since the node started.
    assert rec.state()["t"] == pytest.approx(model_t, abs=1e-6)
    params = load_scenario(SCENARIO).params
    trace = simulate(params, model_t[-1] + 0.05, sample_dt=0.01)
    core = trace.series()
    keep = core["t"] <= model_t[-1] + 1e-6
    core = {k: v[keep] for k, v in core.items()}
    assert len(core["t"]) == len(model_t)
    expected = M.drilling_summary(core, params.whirl_speed_min)
    for key in COMPARED:
        assert result.metrics[key] == pytest.approx(expected[key], rel=1e-9, abs=1e-12), key
    shares = M.mode_shares(core["mode"])
    for k in range(1, 6):
        assert result.metrics[f"mode_{k}"] == shares[k]
    windows = M.ssi_per_window(core["t"], core["phi2_dot"], 20.0)
    assert result.ssi_windows == pytest.approx(windows, rel=1e-9, abs=1e-12)
    assert result.metrics["ssi"] > 1.0 and result.metrics["stick_fraction"] > 0.05   # Fig. 10a


def test_text_lists_metrics_with_units_and_the_page(result):
    text = result.text()
    assert "SSI" in text and "mm/s" in text and "rpm" in text and " %" in text
    assert str(result.page) in text
    assert "truncated" not in text


def test_truncated_copy_is_analysed_up_to_the_damage(recording, result, tmp_path):
    cut = tmp_path / "cut.mcap"
    data = recording.read_bytes()
    cut.write_bytes(data[:int(0.6 * len(data))])
    damaged = analyze(cut, tmp_path / "cut_analysis", progress=False)
    assert not damaged.complete
    assert "truncated" in damaged.text() or "damaged" in damaged.text()
    assert "truncated" in damaged.page.read_text()
    assert 0 < damaged.metrics["duration"] < result.metrics["duration"]
    assert all(p.stat().st_size > 10_000 for p in damaged.plots)


def test_file_without_state_topic_is_refused_by_name(recording, tmp_path, capsys):
    from mcap.writer import Writer

    from drill_sim_ros.recording.reader import read_messages
    other = tmp_path / "no_state.mcap"
    with open(other, "wb") as stream:
        writer = Writer(stream)
        writer.start(profile="ros2")
        channels: dict[int, int] = {}
        for msg in read_messages(recording):
            if msg.topic == STATE_TOPIC:
                continue
            if msg.channel.id not in channels:
                schema = writer.register_schema(msg.schema.name, msg.schema.encoding,
                                                msg.schema.data)
                channels[msg.channel.id] = writer.register_channel(
                    msg.topic, msg.channel.message_encoding, schema)
            writer.add_message(channels[msg.channel.id], msg.log_time, msg.data, msg.log_time)
        writer.finish()
    with pytest.raises(ValueError, match="/mwd/state"):
        analyze(other, tmp_path / "out", progress=False)
    assert main(["analyze", str(other), "--out", str(tmp_path / "cli"), "--quiet"]) == 2
    assert "no /mwd/state messages" in capsys.readouterr().err


def test_cli_analyze_prints_the_summary(recording, tmp_path, capsys):
    assert main(["analyze", str(recording), "--out", str(tmp_path / "cli"), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "stick-slip severity" in out and "index.html" in out


def test_decimation_keeps_extremes_and_bounds_the_points():
    n = 1_000_003
    rng = np.random.default_rng(1)
    x = rng.normal(size=n)
    y = np.cumsum(rng.normal(size=n))
    keep = decimate_indices(x, y, max_points=200_000)
    assert len(keep) <= 200_010 and np.all(np.diff(keep) > 0)
    for v in (x, y):
        assert v[keep].max() == v.max() and v[keep].min() == v.min()
    assert keep[0] == 0 and keep[-1] == n - 1
    assert len(decimate_indices(x[:1000])) == 1000


def test_mode_spans_cover_the_runs():
    t = np.arange(8) * 0.5
    mode = np.array([1, 1, 5, 5, 5, 1, 3, 3])
    spans = mode_spans(t, mode)
    assert spans[1].tolist() == [[0.0, 1.0], [2.5, 0.5]]
    assert spans[5].tolist() == [[1.0, 1.5]]
    assert spans[3].tolist() == [[3.0, 0.5]]


def test_default_metrics_start_once_the_motion_has_settled(recording, result, tmp_path):
    default = analyze(recording, tmp_path / "default", progress=False)
    start = default.metrics["settling_time"]
    assert 0.0 < start < result.metrics["duration"]
    assert default.metrics["duration"] == pytest.approx(result.metrics["duration"] - start,
                                                        abs=0.05)
    assert f"settled after {start:.1f} s" in default.text()
    assert "motion: " in default.text()


def test_skip_leaves_the_start_up_out_of_the_metrics_only(recording, result, tmp_path):
    skipped = analyze(recording, tmp_path / "skip", window=5.0, progress=False, skip=2.0)
    assert skipped.metrics["duration"] == pytest.approx(result.metrics["duration"] - 2.0,
                                                        abs=0.02)
    assert skipped.metrics["samples"] < result.metrics["samples"]
    assert len(skipped.plots) == len(result.plots)           # the plots still show it all
    assert "start-up of 2 s skipped as asked" in skipped.text()
    with pytest.raises(ValueError, match="--skip"):
        analyze(recording, tmp_path / "bad", skip=-1.0, progress=False)
    with pytest.raises(ValueError, match="leaves no samples"):
        analyze(recording, tmp_path / "bad", skip=1e6, progress=False)
