"""`run --mcap`: session.mcap reads back with the `mcap` library, in Foxglove's schemas, at the
documented rates, with the run's own scans."""

from __future__ import annotations

import json

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from app.cli import main
from app.session.build import build_engine
from app.session.scenario import load_scenario, with_overrides

DURATION = 5.0
SCHEMAS = {
    "/scan": "foxglove.LaserScan", "/robot/pose": "foxglove.PoseInFrame",
    "/device/pose": "foxglove.PoseInFrame", "/device/reference": "foxglove.PoseInFrame",
    "/device/wrench": "haptic_teleop.Wrench", "/feedback": "foxglove.Vector3",
    "/tf": "foxglove.FrameTransforms", "/device/leg_forces": "haptic_teleop.LegForces",
    "/device/faults": "haptic_teleop.Faults", "/device/safety": "haptic_teleop.Safety",
}
RATES_HZ = {"/scan": 5.0, "/device/faults": 10.0, "/device/safety": 10.0}   # others 100 Hz


@pytest.fixture(scope="module")
def mcap_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    assert main(["run", "profile-push", "--duration", str(DURATION), "--mcap", "--no-viser",
                 "--out", str(out)]) == 0
    return out / "session.mcap"


def summary(path):
    with open(path, "rb") as f:
        s = make_reader(f).get_summary()
    counts = {s.channels[c].topic: n for c, n in s.statistics.channel_message_counts.items()}
    schemas = {c.topic: s.schemas[c.schema_id].name for c in s.channels.values()}
    return schemas, counts


def messages(path, topic):
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        if topic.startswith("/device/") and topic not in ("/device/pose", "/device/reference"):
            return [(m.log_time, json.loads(m.data)) for _, _, m in
                    reader.iter_messages(topics=[topic])]
        return [(m.log_time, d) for _, _, m, d in reader.iter_decoded_messages(topics=[topic])]


def test_channels_use_the_foxglove_schemas(mcap_file):
    schemas, _ = summary(mcap_file)
    assert schemas == SCHEMAS


def test_message_counts_match_the_rates(mcap_file):
    _, counts = summary(mcap_file)
    for topic in SCHEMAS:
        assert abs(counts[topic] - RATES_HZ.get(topic, 100.0) * DURATION) <= 1, topic


def test_timestamps_are_session_time(mcap_file):
    poses = messages(mcap_file, "/robot/pose")
    t = np.array([lt for lt, _ in poses]) * 1e-9
    assert t[0] == pytest.approx(0.0, abs=2e-3) and t[-1] == pytest.approx(DURATION, abs=0.02)
    assert np.allclose(np.diff(t), 0.01, atol=1e-6)
    stamp = poses[10][1].timestamp
    assert stamp.seconds + stamp.nanos * 1e-9 == pytest.approx(t[10], abs=1e-9)
    assert poses[-1][1].frame_id == "world"


def test_laser_scan_ranges_are_the_runs_scans(mcap_file):
    # the same scenario and seed again, keeping the world's scans (the run is deterministic)
    scenario = with_overrides(load_scenario("profile-push"), duration=DURATION)
    engine = build_engine(scenario)
    scans = []
    engine.on_tick = lambda e: (e.world.latest_scan is not None and
                                (not scans or scans[-1] is not e.world.latest_scan)
                                and scans.append(e.world.latest_scan))
    engine.run(DURATION, stop_at_goal=False)
    recorded = messages(mcap_file, "/scan")
    assert len(recorded) == len(scans) > 20
    for (_, msg), scan in zip(recorded, scans):
        assert msg.frame_id == "laser"
        assert np.array_equal(np.array(msg.ranges), np.asarray(scan.ranges, float))
        assert msg.start_angle == pytest.approx(scan.angle_min)
        assert msg.end_angle == pytest.approx(scan.angle_min + scan.angle_increment * 359)


def test_frames_and_json_topics(mcap_file):
    _, tf = messages(mcap_file, "/tf")[-1]
    pairs = [(t.parent_frame_id, t.child_frame_id) for t in tf.transforms]
    assert pairs == [("world", "robot"), ("robot", "laser"), ("base", "platform"),
                     ("platform", "handle")]
    _, pose = messages(mcap_file, "/robot/pose")[-1]
    assert tf.transforms[0].translation.x == pytest.approx(pose.pose.position.x)
    _, legs = messages(mcap_file, "/device/leg_forces")[-1]
    assert len(legs["commanded"]) == len(legs["applied"]) == 6 and legs["limit"] > 0
    _, faults = messages(mcap_file, "/device/faults")[-1]
    # the haptic preset's legs 2, 4, 6 fault from 10 s: none is faulty yet
    assert faults["preset"] == "haptic" and faults["faulty"] == [False] * 6
    _, safety = messages(mcap_file, "/device/safety")[-1]
    assert safety["state"] == "running"
    wrench = messages(mcap_file, "/device/wrench")
    fx = np.array([w["fx"] for _, w in wrench])
    assert fx[-1] > 4.0 and abs(fx[0]) < 1.0     # the profile pushes 6 N forward from 1 s
