"""The results folder: parts written whole, compacted into one row per point, the spec and
code version in the metadata, finished points known for a resume, another spec refused."""

import json

import pyarrow.parquet as pq
import pytest
from sweep_helpers import tiny_spec

from drill_sim_ros.sweep.axes import SpecError
from drill_sim_ros.sweep.store import META_KEY, PARTS, RESULTS, SweepStore, read_table


def fake_rows(indices, regime="no stick-slip"):
    return [{"point": i, "ssi": 0.1 * i, "regime": regime, "status": 0, "section_values":
             [1.0, 2.0], "code_version": "v1"} for i in indices]


def test_parts_compact_into_one_sorted_row_per_point_with_the_spec(tmp_path):
    spec = tiny_spec("theta=5:8:4", "w0=60e3,75e3")
    points = {p.index: p for p in spec.points}
    store = SweepStore.open(tmp_path / "out", spec)
    store.write_batch(fake_rows([5, 6]), points, "v1")
    store.write_batch(fake_rows([1, 0]), points, "v1")
    store.write_batch(fake_rows([6]), points, "v1")          # a batch delivered twice
    assert store.finished() == {0, 1, 5, 6}
    assert not list((tmp_path / "out" / PARTS).glob("*.tmp"))
    path = store.compact()
    assert path == tmp_path / "out" / RESULTS and not list((tmp_path / "out" / PARTS).iterdir())
    table = pq.read_table(path)
    assert table.column("point").to_pylist() == [0, 1, 5, 6]
    assert table.column("theta").to_pylist() == [5.0, 5.0, 7.0, 8.0]    # axis values added
    assert table.column("w0").to_pylist() == [60e3, 75e3, 75e3, 60e3]
    meta = json.loads(table.schema.metadata[META_KEY])
    assert meta["spec"]["fingerprint"] == spec.fingerprint()
    assert meta["spec"]["axes"]["theta"] == [5.0, 6.0, 7.0, 8.0]
    assert meta["code_versions"] == ["v1"]
    store.write_batch(fake_rows([2]), points, "v1")         # a resumed run adds a part
    assert read_table(tmp_path / "out").column("point").to_pylist() == [0, 1, 2, 5, 6]


def test_a_changed_spec_is_refused_naming_what_differs(tmp_path):
    SweepStore.open(tmp_path / "out", tiny_spec("theta=5:8:4"))
    SweepStore.open(tmp_path / "out", tiny_spec("theta=5:8:4", metric="bit_speed_max"))
    with pytest.raises(SpecError, match="another spec \\(different axes\\)"):
        SweepStore.open(tmp_path / "out", tiny_spec("theta=5:8:5"))
    with pytest.raises(SpecError, match="different duration, parameter initial_state"):
        SweepStore.open(tmp_path / "out", tiny_spec("theta=5:8:4", duration=3.0,
                                                    start="rest"))
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    with pytest.raises(SpecError, match="not empty and holds no sweep"):
        SweepStore.open(tmp_path / "other", tiny_spec("theta=5:8:4"))


def test_a_part_torn_by_a_kill_is_ignored_and_removed_at_compaction(tmp_path):
    spec = tiny_spec("theta=5:8:4")
    points = {p.index: p for p in spec.points}
    store = SweepStore.open(tmp_path / "out", spec)
    store.write_batch(fake_rows([0]), points, "v1")
    torn = tmp_path / "out" / PARTS / "batch-killed.tmp"
    torn.write_bytes(b"PAR1 half a file")
    assert store.finished() == {0}
    store.compact()
    assert not torn.exists() and read_table(tmp_path / "out").column("point").to_pylist() == [0]
