"""`haptic-teleop world check|scan|show|list`."""

from __future__ import annotations

import json
import math

from app.cli import main


def test_check_prints_a_summary(capsys):
    assert main(["world", "check", "thesis-course"]) == 0
    out = capsys.readouterr().out
    assert "world 'thesis-course' OK" in out and "cylinders" in out and "route" in out


def test_check_of_a_bad_world_exits_2_with_the_message(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nsize = [4.0, 4.0]\n[start]\npose = [1.0, 1.0, 0.0]\n'
                   '[goal]\nposition = [3.0, 3.0]\nradius = 0.3\n'
                   '[[obstacle]]\ntype = "cone"\n')
    assert main(["world", "check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.strip() == (f"haptic-teleop: error: {bad}: obstacle[0].type: unknown value "
                           "'cone'; expected one of cylinder, box, wall")


def test_scan_json_has_the_ros_fields_and_null_for_no_return(capsys):
    assert main(["world", "scan", "open", "--pose", "1.0", "1.0", "0.0", "--noise-free",
                 "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {"angle_min", "angle_increment", "range_min", "range_max", "ranges"} <= set(data)
    assert len(data["ranges"]) == 360
    assert data["angle_increment"] == 2 * math.pi / 360
    assert abs(data["ranges"][180] - 0.968) < 1e-9     # the west wall, 1 mm steps
    assert data["ranges"][45] is None                  # 5.6 m to the far corner: no return


def test_scan_text_and_bad_pose(capsys):
    assert main(["world", "scan", "thesis-course", "--pose", "0.6", "0.6", "0.0"]) == 0
    assert "350 deg:" in capsys.readouterr().out
    assert main(["world", "scan", "thesis-course", "--pose", "1.4", "1.3", "0.0"]) == 2
    assert "--pose: (1.4, 1.3) is inside obstacle[3] (cylinder)" in capsys.readouterr().err


def test_show_writes_a_png(tmp_path, capsys):
    out = tmp_path / "w.png"
    assert main(["world", "show", "narrow-corridor", "--out", str(out),
                 "--pose", "2.0", "1.0", "0.0"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["world", "list"]) == 0
    assert "thesis-course" in capsys.readouterr().out
