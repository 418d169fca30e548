"""Every file kind and CLI value, given badly: exit 2, one line naming the file (or option), the
key and the reason, no traceback, nothing written (issue 15).

The CLI runs in-process (`app.cli.main`) in a fresh folder holding the case's input files;
the folder must hold exactly those files afterwards.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np
import pytest

from tests.app.bad_inputs_support import (
    edited,
    run_cli,
    thesis_device,
    toml_dumps,
    tree,
    world_doc,
)

BIG_INT = 10**400  # TOML allows it; float() of it overflows
NON_UTF8 = "\u00e9t\u00e9".encode("latin-1")  # "été" in Latin-1: 0xe9 is no UTF-8 start byte


@dataclass
class Case:
    id: str
    argv: list[str]
    files: dict[str, str | bytes] = field(default_factory=dict)
    expect: tuple[str, ...] = ()   # substrings of the error line (file, key)
    reason: str = r"."             # regex the error line must match (the reason)


CASES: list[Case] = []


def case(id: str, argv: list[str], files=None, expect=(), reason=r".") -> None:
    CASES.append(Case(id, argv, files or {}, tuple(expect), reason))


# -- device files ------------------------------------------------------------------------
DEVICE = thesis_device()
DEVICE_SCALARS = [
    "platform.mass", "actuator.stroke", "actuator.mid_stroke_length", "actuator.housing_mass",
    "actuator.housing_com", "actuator.rod_mass", "actuator.rod_com", "actuator.rated_force",
    "actuator.max_force", "actuator.position_counts", "sensor.mass", "sensor.height",
    "sensor.force_resolution", "sensor.torque_resolution", "sensor.force_noise",
    "sensor.torque_noise", "handle.mass", "handle.com_height",
]
RANGE = r"must be|expected"
for key in DEVICE_SCALARS:
    for label, value in (("huge", 1e30), ("nan", float("nan")), ("-inf", float("-inf")),
                         ("bigint", BIG_INT), ("text", "a lot"), ("negative", -1.0)):
        case(f"device-{key}-{label}", ["device", "check", "dev.toml"],
             {"dev.toml": toml_dumps(edited(DEVICE, key, value))},
             ("dev.toml", key), RANGE)
for key, value in (("platform.inertia[0]", 1e30), ("platform.inertia[2]", float("nan")),
                   ("sensor.force_capacity[1]", -5.0), ("sensor.torque_capacity[0]", 1e30),
                   ("geometry.home_pose[2]", 1e30), ("geometry.home_pose[3]", 2.0),
                   ("geometry.base_joints[0][0]", 1e30),
                   ("geometry.platform_joints[2][1]", float("nan")),
                   ("geometry.base_joints[4]", [0.1, 0.2]), ("platform.inertia", [1.0, 1.0])):
    case(f"device-{key}", ["device", "check", "dev.toml"],
         {"dev.toml": toml_dumps(edited(DEVICE, key, value))}, ("dev.toml", key.split("[")[0]),
         RANGE)
for label, value, reason in (("control-char", "bad\x01name", "printable"),
                             ("empty", "", "printable"), ("long", "x" * 65, "printable"),
                             ("number", 5, "expected a string")):
    case(f"device-name-{label}", ["device", "check", "dev.toml"],
         {"dev.toml": toml_dumps(edited(DEVICE, "name", value))}, ("dev.toml", "name"), reason)
case("device-payload", ["device", "check", "dev.toml"],
     {"dev.toml": toml_dumps(edited(DEVICE, "payload", "heavy"))}, ("dev.toml", "payload"),
     "unknown value")
case("device-unknown-key", ["device", "check", "dev.toml"],
     {"dev.toml": toml_dumps(edited(DEVICE, "actuator.colour", "red"))},
     ("dev.toml", "actuator.colour"), "unknown key")
case("device-non-utf8", ["device", "check", "dev.toml"],
     {"dev.toml": b"# " + NON_UTF8 + b"\n" + toml_dumps(DEVICE).encode()}, ("dev.toml",),
     "not UTF-8")
case("device-bad-toml", ["device", "check", "dev.toml"], {"dev.toml": "name = \n"},
     ("dev.toml",), "not valid TOML")
case("device-deep-toml", ["device", "check", "dev.toml"],
     {"dev.toml": "a = " + "[" * 5000 + "]" * 5000 + "\n"}, ("dev.toml",), "not valid TOML")
case("device-missing", ["device", "check", "nothing.toml"], {}, ("nothing.toml",), "not found")
case("device-is-dir", ["device", "check", "d"], {"d/keep": ""}, ("d",), "cannot read")
case("mjcf-bad-device", ["export-mjcf", "m.xml", "--device-file", "dev.toml"],
     {"dev.toml": toml_dumps(edited(DEVICE, "name", "x\x00y"))}, ("dev.toml", "name"),
     "printable")
case("mjcf-empty-out", ["export-mjcf", ""], {}, ("FILE",), "empty path")
case("mjcf-out-dir-missing", ["export-mjcf", "no/such/m.xml"], {}, ("no/such",),
     "does not exist")
case("mjcf-out-is-dir", ["export-mjcf", "d"], {"d/keep": ""}, ("d",), "suffix|type")
case("mjcf-out-suffix", ["export-mjcf", "m.txt"], {}, ("m.txt",), "unsupported file type")

# -- world files -------------------------------------------------------------------------
WORLD = world_doc("open")
WORLD["obstacle"] = [{"type": "cylinder", "center": [3.0, 3.0], "radius": 0.3},
                     {"type": "box", "center": [4.5, 2.0], "size": [0.4, 0.4], "yaw": 0.2},
                     {"type": "wall", "start": [2.0, 5.0], "end": [3.0, 5.0],
                      "thickness": 0.1}]
WORLD["route"] = {"waypoints": [[2.0, 2.0], [5.0, 5.0]]}
for key, value in (("size[0]", 1e30), ("size[1]", float("nan")), ("size[0]", 0.0),
                   ("size[1]", BIG_INT), ("start.pose[2]", float("inf")),
                   ("start.pose[0]", 1e30), ("goal.position[0]", float("nan")),
                   ("goal.radius", 0.0), ("goal.radius", 1e30), ("goal.radius", BIG_INT),
                   ("obstacle[0].radius", float("nan")), ("obstacle[0].radius", 1e30),
                   ("obstacle[0].center[1]", float("-inf")), ("obstacle[1].yaw", 1e30),
                   ("obstacle[1].size[0]", -0.4), ("obstacle[2].thickness", float("inf")),
                   ("obstacle[2].end", [2.0, 5.0]), ("obstacle[0].type", "blob"),
                   ("route.waypoints[1][0]", float("nan")), ("route.waypoints[0]", [1.0]),
                   ("name", "a\x1bb"), ("name", ""), ("size", "big"),
                   ("goal.colour", "red")):
    case(f"world-{key}={value!r}"[:60], ["world", "check", "w.toml"],
         {"w.toml": toml_dumps(edited(WORLD, key, value))}, ("w.toml", key.split("[")[0]),
         r"must|expected|unknown|differ")
case("world-non-utf8", ["world", "check", "w.toml"],
     {"w.toml": toml_dumps(WORLD).encode() + b"# " + NON_UTF8 + b"\n"}, ("w.toml",), "not UTF-8")
case("world-missing", ["world", "check", "nowhere.toml"], {}, ("nowhere.toml",), "not found")
case("world-name", ["world", "check", "nowhere"], {}, ("nowhere",), "no such world")
case("world-show-suffix", ["world", "show", "open", "--out", "w.xyz"], {}, ("w.xyz",),
     "unsupported file type")
case("world-show-empty-out", ["world", "show", "open", "--out", ""], {}, ("--out",),
     "empty path")
case("world-show-no-folder", ["world", "show", "open", "--out", "no/w.png"], {}, ("no/w.png",),
     "does not exist")
case("world-show-is-dir", ["world", "show", "open", "--out", "d.png"], {"d.png/keep": ""},
     ("d.png",), "is a directory")
case("world-show-bad-world", ["world", "show", "w.toml", "--out", "w.png"],
     {"w.toml": toml_dumps(edited(WORLD, "goal.radius", -1.0))}, ("w.toml", "goal.radius"),
     "must be")
case("world-scan-seed", ["world", "scan", "open", "--pose", "1", "1", "0", "--seed", "-1"], {},
     ("--seed",), "must be")
case("world-scan-seed-big", ["world", "scan", "open", "--pose", "1", "1", "0", "--seed",
                             str(2**40)], {}, ("--seed",), "must be")
case("world-scan-pose-nan", ["world", "scan", "open", "--pose", "nan", "1", "0"], {},
     ("--pose",), "finite")
case("world-scan-pose-outside", ["world", "scan", "open", "--pose", "100", "1", "0"], {},
     ("--pose",), "outside")

# -- scenario files (and the files they name) --------------------------------------------
SCENARIO = {"name": "bad", "run": {"duration": 1.0}}


def scenario_case(id: str, key: str, value, expect_key: str | None = None, reason=RANGE,
                  files=None, base=None, file: str = "s.toml") -> None:
    """`run s.toml` with `key` of the scenario set to `value`; the error names `file` (the
    scenario, or the file it refers to that is bad) and `expect_key`."""
    doc = edited(base or SCENARIO, key, value) if key else (base or SCENARIO)
    case(f"scenario-{id}", ["run", "s.toml", "--out", "out"],
         {"s.toml": toml_dumps(doc), **(files or {})},
         (file, expect_key if expect_key is not None else key), reason)


for label, value in (("zero", 0.0), ("zero-ticks", 1e-5), ("1e300", 1e300), ("inf", float("inf")),
                     ("nan", float("nan")), ("negative", -1.0), ("bigint", BIG_INT),
                     ("text", "long")):
    scenario_case(f"duration-{label}", "run.duration", value)
for label, value in (("negative", -1), ("huge", 2**64), ("float", 1.5), ("bigint", BIG_INT)):
    scenario_case(f"seed-{label}", "run.seed", value)
for key, value in (("run.stop_at_goal", "yes"), ("run.record_viser", 1),
                   ("device.backend", "gpu"), ("device.seed", -1), ("device.baud", BIG_INT),
                   ("device.baud", 300), ("device.leg_noise_counts", float("nan")),
                   ("device.leg_noise_counts", 1e9), ("feedback.gain", 1e30),
                   ("feedback.max_force", 0.0), ("feedback.influence_distance", float("inf")),
                   ("mapping.travel", 1.0), ("mapping.dead_zone", 1.0),
                   ("mapping.expo", float("nan")), ("faults.start", 1e30),
                   ("faults.preset", "everything"), ("controller.name", "pid"),
                   ("operator.type", "robot"), ("colour", "red"), ("run.speed", 2)):
    scenario_case(f"{key}={value!r}"[:50], key, value, reason=r"must|expected|unknown")

SIGNAL = {"axis": "fx", "kind": "sine", "amplitude": 2.0, "frequency": 0.5}
for key, value in (("frequency", 0.0), ("frequency", 1e9), ("amplitude", float("nan")),
                   ("amplitude", 1e30), ("phase", float("inf")), ("t0", -1.0),
                   ("t0", 1e300), ("axis", "fq"), ("kind", "zigzag")):
    doc = {**SCENARIO, "operator": {"type": "profile", "signal": [{**SIGNAL, key: value}]}}
    scenario_case(f"signal-{key}={value!r}", "", None, f"operator.signal[0].{key}",
                  r"must|expected|unknown", base=doc)
for sig in ({"axis": "fy", "kind": "random", "std": -1.0, "bandwidth": 1.0},
            {"axis": "fy", "kind": "random", "std": 1.0, "bandwidth": 1.0, "seed": -3},
            {"axis": "fz", "kind": "ramp", "amplitude": 1.0, "t0": 5.0, "t1": 2.0}):
    bad = next(k for k in ("std", "seed", "t1") if k in sig and (
        (k == "std" and sig[k] < 0) or (k == "seed" and sig[k] < 0) or k == "t1"))
    doc = {**SCENARIO, "operator": {"type": "profile", "signal": [sig]}}
    scenario_case(f"signal-{sig['kind']}-{bad}", "", None, f"operator.signal[0].{bad}",
                  r"must", base=doc)

PROFILE = {**SCENARIO, "operator": {"type": "profile", "csv": "push.csv"}}
for label, text, reason in (
        ("nan", "t,fx\n0,1\n1,nan\n", "finite"), ("inf", "t,fx\n0,inf\n", "finite"),
        ("huge", "t,fx\n0,1e30\n", "finite"), ("negative-t", "t,fx\n-1,0\n0,1\n", "finite"),
        ("t-nan", "t,fx\nnan,0\n", "finite"), ("decreasing", "t,fx\n0,0\n2,1\n1,1\n", "increase"),
        ("repeated-t", "t,fx\n0,0\n0,1\n", "increase"), ("no-t", "fx,fy\n0,1\n", "no 't'"),
        ("text", "t,fx\n0,push\n", "not a number"), ("empty", "", "empty"),
        ("header-only", "t,fx\n", "no data"), ("unknown-column", "t,fq\n0,1\n", "unknown column"),
        ("ragged", "t,fx\n0,1,2\n", "expected 2 values"), ("twice", "t,fx,fx\n0,1,1\n", "twice"),
        ("t-huge", "t,fx\n1e9,0\n", "finite")):
    scenario_case(f"csv-{label}", "", None, "push.csv", reason, {"push.csv": text}, PROFILE,
                  "push.csv")
scenario_case("csv-non-utf8", "", None, "push.csv", "not UTF-8",
              {"push.csv": b"t,fx\n0,1\n# " + NON_UTF8 + b"\n"}, PROFILE, "push.csv")
scenario_case("csv-missing", "", None, "push.csv", "not found", {}, PROFILE, "push.csv")


def npz_bytes(**arrays) -> bytes:
    import io

    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


REPLAY = {**SCENARIO, "operator": {"type": "replay", "session": "rec.npz"}}
for label, content, reason in (
        ("empty", b"", "not an operator recording"),
        ("junk", b"PK\x03\x04 not a zip", "not an operator recording"),
        ("period-zero", npz_bytes(hand_wrench=np.zeros((5, 6)), period=0.0), "period"),
        ("period-nan", npz_bytes(hand_wrench=np.zeros((5, 6)), period=np.nan), "period"),
        ("period-array", npz_bytes(hand_wrench=np.zeros((5, 6)), period=np.ones(3)), "period"),
        ("no-period", npz_bytes(hand_wrench=np.zeros((5, 6))), "period"),
        ("nan-wrench", npz_bytes(hand_wrench=np.full((5, 6), np.nan), period=0.001),
         "hand_wrench"),
        ("huge-wrench", npz_bytes(hand_wrench=np.full((5, 6), 1e30), period=0.001),
         "hand_wrench"),
        ("shape", npz_bytes(hand_wrench=np.zeros((5, 3)), period=0.001), "hand_wrench"),
        ("no-ticks", npz_bytes(hand_wrench=np.zeros((0, 6)), period=0.001), "hand_wrench"),
        ("text", npz_bytes(hand_wrench=np.array([["a"] * 6]), period=0.001), "hand_wrench")):
    scenario_case(f"replay-{label}", "", None, "rec.npz", reason, {"rec.npz": content}, REPLAY,
                  "rec.npz")
scenario_case("replay-missing", "", None, "rec.npz", "no recorded operator input", {}, REPLAY,
              "rec.npz")
scenario_case("replay-no-session", "operator", {"type": "replay"}, "operator.session", "missing")

BAD_WORLD = toml_dumps(edited(WORLD, "obstacle[0].radius", float("nan")))
scenario_case("world-file", "world", {"path": "w.toml"}, "obstacle[0].radius", "finite",
              {"w.toml": BAD_WORLD}, file="w.toml")
scenario_case("world-non-utf8", "world", {"path": "w.toml"}, "w.toml", "not UTF-8",
              {"w.toml": NON_UTF8}, file="w.toml")
scenario_case("world-unknown", "world", {"name": "atlantis"}, "world.name", "no shipped world")
scenario_case("world-both", "world", {"name": "open", "path": "w.toml"}, "world.path", "either")
scenario_case("device-file", "device", {"file": "dev.toml"}, "platform.mass", "must be",
              {"dev.toml": toml_dumps(edited(DEVICE, "platform.mass", 1e30))}, file="dev.toml")
scenario_case("device-file-non-utf8", "device", {"file": "dev.toml"}, "dev.toml", "not UTF-8",
              {"dev.toml": NON_UTF8}, file="dev.toml")
scenario_case("fault-file-non-utf8", "faults", {"file": "f.toml"}, "f.toml", "not UTF-8",
              {"f.toml": b"[[leg]]\n# " + NON_UTF8}, file="f.toml")
scenario_case("fault-file-missing", "faults", {"file": "f.toml"}, "f.toml", "not found",
              file="f.toml")
scenario_case("fault-both", "faults", {"file": "f.toml", "preset": "haptic"}, "faults.file",
              "either")
case("scenario-non-utf8", ["run", "s.toml", "--out", "out"], {"s.toml": NON_UTF8},
     ("s.toml",), "not UTF-8")
case("scenario-bad-toml", ["run", "s.toml", "--out", "out"], {"s.toml": "[run\n"},
     ("s.toml",), "not valid TOML")
case("scenario-missing", ["run", "s.toml", "--out", "out"], {}, ("s.toml",), "not found")

# -- CLI values of `run` and `reproduce` ----------------------------------------------------
GOOD = {"s.toml": toml_dumps(SCENARIO)}
for value in ("0", "1e-5", "1e9", "inf", "nan", "-1"):
    case(f"run-duration-{value}", ["run", "s.toml", "--out", "out", "--duration", value], GOOD,
         ("--duration",), r"must be in \[0.01, 3600\] s")
case("run-duration-text", ["run", "s.toml", "--out", "out", "--duration", "long"], GOOD,
     ("--duration",), "invalid float")
for value in ("-1", str(2**40)):
    case(f"run-seed-{value}", ["run", "s.toml", "--out", "out", "--seed", value], GOOD,
         ("--seed",), "must be an integer in")
case("run-seed-text", ["run", "s.toml", "--out", "out", "--seed", "x"], GOOD, ("--seed",),
     "invalid int")
case("run-out-empty", ["run", "s.toml", "--out", ""], GOOD, ("--out",), "empty path")
case("run-out-blank", ["run", "s.toml", "--out", "  "], GOOD, ("--out",), "empty path")
case("run-out-is-file", ["run", "s.toml", "--out", "s.toml"], GOOD, ("--out", "s.toml"),
     "not a directory")
case("run-out-under-file", ["run", "s.toml", "--out", "s.toml/out"], GOOD, ("--out", "s.toml"),
     "not a directory")
case("run-out-unwritable", ["run", "s.toml", "--out", "/proc/haptic-teleop-out"], GOOD,
     ("--out", "/proc"), "cannot write")
case("run-out-missing", ["run", "s.toml"], GOOD, ("--out",), "required")
for value in ("1", "nan", "1e9", "-5"):
    case(f"reproduce-duration-{value}", ["reproduce", "table2", "--out", "rp", "--duration",
                                         value], {}, ("--duration",), "must be in")
case("reproduce-out-empty", ["reproduce", "table2", "--out", ""], {}, ("--out",), "empty path")
case("reproduce-out-under-file", ["reproduce", "fig5", "--out", "f/rp"], {"f": "x"},
     ("--out", "f"), "not a directory")
case("reproduce-name", ["reproduce", "table99", "--out", "rp"], {}, ("name",), "invalid choice")


def test_there_are_enough_cases():
    assert len(CASES) >= 150
    assert len({c.id for c in CASES}) == len(CASES), "case ids must be unique"


@pytest.mark.parametrize("c", CASES, ids=[c.id for c in CASES])
def test_bad_input_gives_one_line_exit_2_and_writes_nothing(c: Case, tmp_path):
    for name, content in c.files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)
    before = tree(tmp_path)
    r = run_cli(c.argv, tmp_path)
    assert r.traceback is None, r.traceback
    assert "Traceback" not in r.err
    assert r.code == 2, (r.code, r.err)
    assert len(r.lines) == 1, r.err
    line = r.lines[0]
    assert line.startswith("haptic-teleop"), line
    for text in c.expect:
        assert text in line, f"{text!r} not in {line!r}"
    assert re.search(c.reason, line), f"reason /{c.reason}/ not in {line!r}"
    assert tree(tmp_path) == before, "a bad input must not write anything"
