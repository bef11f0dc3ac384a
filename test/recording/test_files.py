"""MCAP files as rosbag2 writes them: schemas, QoS metadata, chunks and summary, damage."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from geometry_msgs.msg import TwistStamped, WrenchStamped
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rclpy.qos import qos_profile_sensor_data
from rclpy.serialization import serialize_message
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from drill_sim_ros.recording.qos import QosProfile, parse_qos_yaml, qos_yaml
from drill_sim_ros.recording.reader import ReadReport, read_messages, recover
from drill_sim_ros.recording.schemas import message_definition, type_hash
from drill_sim_ros.recording.writer import McapRecording, RecordingError
from drill_sim_ros.ros.recording import offered_profile, type_name_of

TYPES = ["geometry_msgs/msg/TwistStamped", "geometry_msgs/msg/WrenchStamped",
         "geometry_msgs/msg/PointStamped", "std_msgs/msg/Float64MultiArray",
         "std_msgs/msg/Float64", "std_msgs/msg/Bool", "std_msgs/msg/UInt8", "std_msgs/msg/Int8",
         "rosgraph_msgs/msg/Clock", "diagnostic_msgs/msg/DiagnosticArray"]


def twist(i: int) -> TwistStamped:
    msg = TwistStamped()
    msg.header.stamp.sec, msg.header.frame_id = i, "bit"
    msg.twist.angular.z, msg.twist.linear.z = 8.0 + 0.1 * i, 0.006
    return msg


def write_file(path, n=500, chunk_bytes=4096):
    rec = McapRecording(path, {"scenario": "test"}, chunk_bytes=chunk_bytes)
    qos = qos_yaml([offered_profile(qos_profile_sensor_data)])
    ch = rec.channel("/mwd/bit_twist", type_name_of(twist(0)), qos)
    for i in range(n):
        rec.write(ch, 1_000_000_000 + i * 10_000_000, serialize_message(twist(i)))
    rec.close()
    return path


@pytest.mark.parametrize("type_name", TYPES)
def test_definitions_parse_in_an_independent_typestore(type_name):
    text = message_definition(type_name)
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg(text, type_name))
    assert type_name in store.fielddefs


def test_definition_layout_is_rosbag2s():
    text = message_definition("geometry_msgs/msg/TwistStamped")
    assert text.startswith("# A twist with reference coordinate frame and timestamp")
    headers = [line for line in text.splitlines() if line.startswith("MSG: ")]
    assert headers == ["MSG: std_msgs/Header", "MSG: geometry_msgs/Twist",
                       "MSG: builtin_interfaces/Time", "MSG: geometry_msgs/Vector3"]
    assert text.count("=" * 80 + "\n") == 4


def test_type_hash_is_the_generated_rihs01():
    h = type_hash("geometry_msgs/msg/TwistStamped")
    assert h.startswith("RIHS01_") and len(h) == 7 + 64


def test_qos_yaml_has_integer_policies_and_round_trips():
    text = qos_yaml([offered_profile(qos_profile_sensor_data)])
    doc = yaml.safe_load(text)[0]
    assert (doc["history"], doc["depth"], doc["reliability"], doc["durability"]) == (1, 5, 2, 2)
    assert doc["deadline"] == {"sec": 0, "nsec": 0}
    assert parse_qos_yaml(text) == [offered_profile(qos_profile_sensor_data)]
    with pytest.raises(ValueError, match="malformed"):
        parse_qos_yaml("- {history: keep}")
    assert QosProfile(1, 10, 1, 1).durability == 1


def test_round_trip_every_field_and_the_summary(tmp_path):
    path = write_file(tmp_path / "a.mcap")
    with open(path, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        assert summary.statistics.message_count == 500 and summary.statistics.chunk_count > 5
        assert summary.chunk_indexes and all(c.compression == "zstd"
                                             for c in summary.chunk_indexes)
        channel = next(iter(summary.channels.values()))
        assert channel.message_encoding == "cdr"
        assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
        schema = summary.schemas[channel.schema_id]
        assert (schema.name, schema.encoding) == ("geometry_msgs/msg/TwistStamped", "ros2msg")
        decoded = [(m.log_time, d) for _, _, m, d in reader.iter_decoded_messages()]
    for i, (log_time, d) in enumerate(decoded):
        assert log_time == 1_000_000_000 + i * 10_000_000
        assert d.header.stamp.sec == i and d.header.frame_id == "bit"
        assert d.twist.angular.z == 8.0 + 0.1 * i and d.twist.linear.z == 0.006


def test_rosbags_deserializes_the_payloads(tmp_path):
    path = write_file(tmp_path / "a.mcap", n=3)
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg(message_definition(type_name_of(twist(0))),
                                      "geometry_msgs/msg/TwistStamped"))
    msgs = list(read_messages(path))
    first = store.deserialize_cdr(msgs[2].data, "geometry_msgs/msg/TwistStamped")
    assert first.twist.angular.z == pytest.approx(8.2) and first.header.frame_id == "bit"


def test_multiarray_and_wrench_payloads_decode(tmp_path):
    rec = McapRecording(tmp_path / "b.mcap")
    arr = Float64MultiArray(data=[1.0, 2.5, -3.0])
    arr.layout.dim = [MultiArrayDimension(label="a,b,c", size=3, stride=3)]
    wrench = WrenchStamped()
    wrench.wrench.force.z = 45e3
    for topic, msg in (("/mwd/state", arr), ("/cmd/wob", wrench)):
        rec.write(rec.channel(topic, type_name_of(msg), qos_yaml([])), 5, serialize_message(msg))
    rec.close()
    with open(tmp_path / "b.mcap", "rb") as fh:
        got = {c.topic: d for _, c, _, d in make_reader(
            fh, decoder_factories=[DecoderFactory()]).iter_decoded_messages()}
    assert list(got["/mwd/state"].data) == [1.0, 2.5, -3.0]
    assert got["/mwd/state"].layout.dim[0].label == "a,b,c"
    assert got["/cmd/wob"].wrench.force.z == 45e3


def test_existing_files_are_never_overwritten(tmp_path):
    path = tmp_path / "keep.mcap"
    path.write_bytes(b"precious")
    with pytest.raises(RecordingError, match="never overwritten"):
        McapRecording(path)
    assert path.read_bytes() == b"precious"


def test_unwritable_path_is_a_clear_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(RecordingError, match="cannot create"):
        McapRecording(blocker / "sub" / "r.mcap")


def test_truncated_file_reads_up_to_the_damage_and_recovers(tmp_path):
    path = write_file(tmp_path / "a.mcap", n=2000, chunk_bytes=2048)
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * 0.6)])
    report = ReadReport()
    got = [m.log_time for m in read_messages(cut, report=report)]
    assert not report.complete and report.error
    assert 1000 < len(got) < 2000
    assert np.all(np.diff(got) > 0)
    fixed = tmp_path / "fixed.mcap"
    assert recover(cut, fixed).messages == len(got)
    with open(fixed, "rb") as fh:
        assert make_reader(fh).get_summary().statistics.message_count == len(got)


def test_not_an_mcap_file(tmp_path):
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file at all")
    report = ReadReport()
    assert list(read_messages(junk, report=report)) == []
    assert not report.complete and report.error
