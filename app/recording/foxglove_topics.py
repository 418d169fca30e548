"""The session's Foxglove topics: a `Snapshot` as messages of Foxglove's well-known schemas.

One `FoxgloveTopics` owns the channels of one `foxglove.Context`; every sink of
that context gets the messages: an MCAP file (`open_mcap`, headless and the
UI's recorder) or the live WebSocket server (`ui --foxglove`). Log times are
session time [ns]: the snapshot's `t`.

    /scan               foxglove.LaserScan        frame laser, when a new scan arrives (5 Hz)
    /robot/pose         foxglove.PoseInFrame      frame world
    /device/pose        foxglove.PoseInFrame      frame base: the measured platform pose
    /device/reference   foxglove.PoseInFrame      frame base: the admittance reference X_d
    /device/wrench      haptic_teleop.Wrench      JSON, base frame [N, N m]: the hand's wrench
    /feedback           foxglove.Vector3          handle frame [N] (x forward, y left)
    /tf                 foxglove.FrameTransforms  world->robot->laser, base->platform->handle
    /device/leg_forces  haptic_teleop.LegForces   JSON [N]: commanded, applied, limit
    /device/faults      haptic_teleop.Faults      JSON: preset, faulty legs, rho, bias [N]
    /device/safety      haptic_teleop.Safety      JSON: state, reason
"""

from __future__ import annotations

import json
import math

import foxglove
import numpy as np
from foxglove.channels import (
    FrameTransformsChannel,
    LaserScanChannel,
    PoseInFrameChannel,
    Vector3Channel,
)
from foxglove.messages import (
    FrameTransform,
    FrameTransforms,
    LaserScan,
    Pose,
    PoseInFrame,
    Quaternion,
    Timestamp,
    Vector3,
)
from viser import transforms as vtf

from app.devices.parts import LASER_HEIGHT_M
from app.recording.snapshot import Snapshot
from sim.rotation import rotation

WORLD, ROBOT, LASER = "world", "robot", "laser"
BASE, PLATFORM, HANDLE = "base", "platform", "handle"

_NUM = {"type": "number"}
_SIX = {"type": "array", "items": _NUM, "minItems": 6, "maxItems": 6}
JSON_SCHEMAS = {
    "/device/wrench": ("haptic_teleop.Wrench", {
        "type": "object", "properties": {k: _NUM for k in ("fx", "fy", "fz", "mx", "my", "mz")}}),
    "/device/leg_forces": ("haptic_teleop.LegForces", {
        "type": "object", "properties": {"commanded": _SIX, "applied": _SIX, "limit": _NUM}}),
    "/device/faults": ("haptic_teleop.Faults", {
        "type": "object", "properties": {"preset": {"type": "string"},
                                         "faulty": {"type": "array", "items": {"type": "boolean"}},
                                         "rho": _SIX, "bias": _SIX}}),
    "/device/safety": ("haptic_teleop.Safety", {
        "type": "object", "properties": {"state": {"type": "string"},
                                         "reason": {"type": ["string", "null"]}}}),
}


def _json_channel(topic: str, context: foxglove.Context) -> foxglove.Channel:
    name, schema = JSON_SCHEMAS[topic]
    return foxglove.Channel(topic, message_encoding="json", context=context,
                            schema=foxglove.Schema(name=name, encoding="jsonschema",
                                                   data=json.dumps(schema).encode()))


def stamp(t: float) -> Timestamp:
    ns = int(round(t * 1e9))
    return Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def _vector(xyz) -> Vector3:
    return Vector3(x=float(xyz[0]), y=float(xyz[1]), z=float(xyz[2]))


def _quaternion(wxyz) -> Quaternion:
    w, x, y, z = (float(v) for v in wxyz)
    return Quaternion(x=x, y=y, z=z, w=w)


def _pose(xyz, wxyz) -> Pose:
    return Pose(position=_vector(xyz), orientation=_quaternion(wxyz))


def _yaw_wxyz(yaw: float) -> tuple[float, float, float, float]:
    return (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))


def _rpy_wxyz(rpy) -> np.ndarray:
    return vtf.SO3.from_matrix(rotation(rpy)).wxyz


def _transform(ts: Timestamp, parent: str, child: str, xyz, wxyz) -> FrameTransform:
    return FrameTransform(timestamp=ts, parent_frame_id=parent, child_frame_id=child,
                          translation=_vector(xyz), rotation=_quaternion(wxyz))


class FoxgloveTopics:
    """The channels of the table above in `context`; `log(snap)` writes one frame.

    handle_height: sensing site (the handle frame) above the platform frame [m].
    status_every: the faults and safety topics are written every this many frames.
    """

    def __init__(self, context: foxglove.Context, handle_height: float,
                 status_every: int = 1) -> None:
        self.handle_height = handle_height
        self.status_every = max(1, int(status_every))
        self.scan = LaserScanChannel("/scan", context=context)
        self.robot_pose = PoseInFrameChannel("/robot/pose", context=context)
        self.device_pose = PoseInFrameChannel("/device/pose", context=context)
        self.reference = PoseInFrameChannel("/device/reference", context=context)
        self.feedback = Vector3Channel("/feedback", context=context)
        self.tf = FrameTransformsChannel("/tf", context=context)
        self.json = {topic: _json_channel(topic, context) for topic in JSON_SCHEMAS}
        self.frames = 0
        self._last_scan: tuple | None = None

    def log(self, snap: Snapshot) -> None:
        """One frame, and the scan if it differs from the last one logged (the UI's way)."""
        self.log_frame(snap)
        if snap.scan_ranges is not None:
            key = (snap.scan_pose, np.asarray(snap.scan_ranges, float).tobytes())
            if key != self._last_scan:
                self._last_scan = key
                self.log_scan(snap)

    def log_frame(self, snap: Snapshot) -> None:
        """Every topic but /scan at session time `snap.t`."""
        ns = int(round(snap.t * 1e9))
        ts = stamp(snap.t)
        x, y, yaw = snap.robot_pose
        robot = _pose((x, y, 0.0), _yaw_wxyz(yaw))
        self.robot_pose.log(PoseInFrame(timestamp=ts, frame_id=WORLD, pose=robot), log_time=ns)
        pose_q = _rpy_wxyz(snap.pose[3:6])
        self.device_pose.log(PoseInFrame(timestamp=ts, frame_id=BASE,
                                         pose=_pose(snap.pose[:3], pose_q)), log_time=ns)
        ref = np.asarray(snap.reference, float)
        self.reference.log(PoseInFrame(timestamp=ts, frame_id=BASE,
                                       pose=_pose(ref[:3], _rpy_wxyz(ref[3:6]))), log_time=ns)
        w = [float(v) for v in snap.wrench_hand]
        self.json["/device/wrench"].log(dict(zip(("fx", "fy", "fz", "mx", "my", "mz"), w)),
                                        log_time=ns)
        fb = snap.feedback_force
        self.feedback.log(Vector3(x=float(fb[0]), y=float(fb[1]), z=0.0), log_time=ns)
        self.tf.log(FrameTransforms(transforms=[
            _transform(ts, WORLD, ROBOT, (x, y, 0.0), _yaw_wxyz(yaw)),
            _transform(ts, ROBOT, LASER, (0.0, 0.0, LASER_HEIGHT_M), (1.0, 0.0, 0.0, 0.0)),
            _transform(ts, BASE, PLATFORM, snap.pose[:3], pose_q),
            _transform(ts, PLATFORM, HANDLE, (0.0, 0.0, self.handle_height),
                       (1.0, 0.0, 0.0, 0.0)),
        ]), log_time=ns)
        self.json["/device/leg_forces"].log({
            "commanded": [float(v) for v in snap.tau_command],
            "applied": [float(v) for v in snap.tau_applied], "limit": float(snap.leg_limit)},
            log_time=ns)
        if self.frames % self.status_every == 0:
            self.json["/device/faults"].log({
                "preset": snap.faults_name, "faulty": [bool(f) for f in snap.faulty],
                "rho": [float(v) for v in snap.rho], "bias": [float(v) for v in snap.bias]},
                log_time=ns)
            self.json["/device/safety"].log({"state": snap.safety_state,
                                             "reason": snap.safety_reason}, log_time=ns)
        self.frames += 1

    def log_scan(self, snap: Snapshot) -> None:
        """The snapshot's lidar scan on /scan (nothing if it has none yet)."""
        if snap.scan_ranges is None:
            return
        ns, ts = int(round(snap.t * 1e9)), stamp(snap.t)
        ranges = np.asarray(snap.scan_ranges, float)
        end = snap.scan_angle_min + snap.scan_angle_increment * (len(ranges) - 1)
        self.scan.log(LaserScan(timestamp=ts, frame_id=LASER,
                                pose=_pose((0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)),
                                start_angle=float(snap.scan_angle_min), end_angle=float(end),
                                ranges=ranges.tolist(), intensities=[]), log_time=ns)
