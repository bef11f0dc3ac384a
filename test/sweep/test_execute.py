"""Sweeps on a real Dask LocalCluster of 2 worker processes: the same rows as in-process,
a killed worker's points retried (none lost, none twice), Ctrl-C keeps what is finished,
the cluster confined to loopback."""

import math
import os
import signal
import urllib.error
import urllib.request

import psutil
import pytest
from sweep_helpers import tiny_spec

from drill_sim_ros.sweep.batch import run_batch
from drill_sim_ros.sweep.execute import make_jobs, run_sweep
from drill_sim_ros.sweep.store import SweepStore, read_table


def same(a, b) -> bool:
    return a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b))


def test_sweep_on_two_workers_gives_the_rows_of_the_batches_run_here(client, tmp_path):
    spec = tiny_spec("theta=5:10:3", "w0=60e3,75e3")
    store = SweepStore.open(tmp_path / "out", spec)
    seen = []
    outcome = run_sweep(spec, store, client, batch=2, progress=lambda *a: seen.append(a))
    assert outcome.complete and outcome.done == 6 and not outcome.failed
    assert seen[-1] == (6, 0, 6)
    table = read_table(tmp_path / "out").to_pylist()
    assert [r["point"] for r in table] == list(range(6))
    assert {r["batch_points"] for r in table} == {2}
    here = {r["point"]: r for job in make_jobs(spec, list(spec.points), 2)
            for r in run_batch(job)}
    for row in table:
        for key in ("ssi", "stick_fraction", "mean_rop", "settling_time", "regime", "motion",
                    "section_values", "status", "steps"):
            assert same(row[key], here[row["point"]][key]), key
        assert (row["theta"], row["w0"]) == tuple(spec.points[row["point"]].values.values())


def test_points_of_a_killed_worker_are_retried_once(client, tmp_path):
    spec = tiny_spec("theta=5:10:8", duration=4.0)
    store = SweepStore.open(tmp_path / "out", spec)
    killed = []

    def kill_a_busy_worker(job):
        busy = [w for w, tasks in client.processing().items() if tasks]
        if not killed and busy:
            pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    outcome = run_sweep(spec, store, client, batch=1, on_batch=kill_a_busy_worker)
    assert killed and outcome.complete and not outcome.failed
    rows = read_table(tmp_path / "out").to_pylist()
    assert sorted(r["point"] for r in rows) == list(range(8))
    assert outcome.done == 8                      # each batch's rows arrived once
    client.wait_for_workers(2, timeout=30)        # the nanny restarted the worker


def test_ctrl_c_keeps_the_finished_batches_and_a_rerun_completes(client, tmp_path):
    spec = tiny_spec("theta=5:10:6")
    store = SweepStore.open(tmp_path / "out", spec)

    def interrupt(job):
        raise KeyboardInterrupt

    first = run_sweep(spec, store, client, batch=1, on_batch=interrupt)
    assert first.interrupted and first.done == 1
    assert len(read_table(tmp_path / "out")) == 1
    second = run_sweep(spec, SweepStore.open(tmp_path / "out", spec), client, batch=1)
    assert second.before == 1 and second.done == 5 and second.complete
    assert read_table(tmp_path / "out").column("point").to_pylist() == list(range(6))


def test_the_embedded_cluster_listens_on_loopback_only_and_serves_no_pages(client):
    me = psutil.Process()
    listening = [c.laddr for p in [me, *me.children(recursive=True)]
                 for c in p.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN]
    assert listening and {addr.ip for addr in listening} == {"127.0.0.1"}
    info = client.scheduler_info()
    ports = [info["services"]["dashboard"]] + [w["services"]["dashboard"]
                                               for w in info["workers"].values()]
    for port in ports:
        for page in ("/status", "/health", "/json/identity.json", "/metrics"):
            with pytest.raises(urllib.error.HTTPError) as err:
                urllib.request.urlopen(f"http://127.0.0.1:{port}{page}", timeout=5)
            assert err.value.code == 404

