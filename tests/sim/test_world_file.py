"""World files: shipped worlds load; every invalid case names file, key and reason."""

from __future__ import annotations

import re

import pytest

from app.errors import InputError
from sim.world import Box, Cylinder, Wall
from sim.world_file import load_world, shipped_worlds

GOOD = """
name = "w"
size = [8.0, 6.0]

[start]
pose = [0.6, 0.6, 0.0]

[goal]
position = [7.2, 5.2]
radius = 0.3

[route]
waypoints = [[2.0, 0.6], [3.0, 2.5]]

[[obstacle]]
type = "cylinder"
center = [2.0, 1.5]
radius = 0.25

[[obstacle]]
type = "box"
center = [4.0, 3.0]
size = [0.6, 0.4]
yaw = 0.3

[[obstacle]]
type = "wall"
start = [5.5, 0.0]
end = [5.5, 3.5]
thickness = 0.1
"""


def write(tmp_path, text: str):
    path = tmp_path / "world.toml"
    path.write_text(text)
    return path


def test_the_issue_example_loads(tmp_path):
    spec = load_world(write(tmp_path, GOOD))
    assert spec.name == "w" and spec.size == (8.0, 6.0)
    assert spec.start_pose == (0.6, 0.6, 0.0)
    assert spec.goal_position == (7.2, 5.2) and spec.goal_radius == 0.3
    assert spec.waypoints == ((2.0, 0.6), (3.0, 2.5))
    assert spec.obstacles == (Cylinder((2.0, 1.5), 0.25), Box((4.0, 3.0), (0.6, 0.4), 0.3),
                              Wall((5.5, 0.0), (5.5, 3.5), 0.1))


def test_shipped_worlds_load_by_name():
    names = shipped_worlds()
    assert {"thesis-course", "open", "narrow-corridor"} <= set(names)
    for name in names:
        assert load_world(name).name == name


def test_thesis_course_has_cylinders_boxes_and_walls_along_a_route():
    spec = load_world("thesis-course")
    kinds = [ob.kind for ob in spec.obstacles]
    assert kinds.count("cylinder") >= 3 and kinds.count("box") >= 3 and kinds.count("wall") >= 2
    assert len(spec.waypoints) >= 3


def edit(old: str, new: str) -> str:
    assert old in GOOD
    return GOOD.replace(old, new, 1)


CASES = [
    # (what, text, expected message after "world.toml: ")
    ("unknown type", edit('type = "cylinder"', 'type = "cone"'),
     "obstacle[0].type: unknown value 'cone'; expected one of cylinder, box, wall"),
    ("negative radius", edit("radius = 0.25", "radius = -1"),
     "obstacle[0].radius: must be in (0, 1000] m, got -1"),
    ("negative box size", edit("size = [0.6, 0.4]", "size = [0.6, -0.4]"),
     "obstacle[1].size[1]: must be in (0, 1000] m, got -0.4"),
    ("negative thickness", edit("thickness = 0.1", "thickness = -0.1"),
     "obstacle[2].thickness: must be in (0, 1000] m, got -0.1"),
    ("zero-length wall", edit("end = [5.5, 3.5]", "end = [5.5, 0.0]"),
     "obstacle[2].end: must differ from start (zero-length wall)"),
    ("negative world size", edit("size = [8.0, 6.0]", "size = [8.0, -6.0]"),
     "size[1]: must be in (0, 1000] m, got -6"),
    ("negative goal radius", edit("radius = 0.3", "radius = -0.3"),
     "goal.radius: must be in (0, 1000] m, got -0.3"),
    ("start inside an obstacle", edit("center = [2.0, 1.5]", "center = [0.7, 0.7]"),
     "start.pose: the robot (radius 0.105 m) at (0.6, 0.6) is inside or touching "
     "obstacle[0] (cylinder)"),
    ("start overlaps goal", edit("position = [7.2, 5.2]", "position = [0.8, 0.7]"),
     "goal.position: the goal circle overlaps the start"),
    ("goal inside an obstacle", edit("position = [7.2, 5.2]", "position = [4.0, 3.0]"),
     "goal.position: (4, 3) is inside obstacle[1] (box)"),
    ("start outside the world", edit("pose = [0.6, 0.6, 0.0]", "pose = [-1.0, 0.6, 0.0]"),
     "start.pose: the robot (radius 0.105 m) at (-1, 0.6) does not fit inside the world"),
    ("waypoint inside an obstacle", edit("[3.0, 2.5]]", "[2.0, 1.5]]"),
     "route.waypoints[1]: (2, 1.5) is inside obstacle[0] (cylinder)"),
    ("bad waypoint", edit("[3.0, 2.5]]", "[3.0]]"),
     "route.waypoints[1]: expected [x, y], got [3.0]"),
    ("unknown key in an obstacle", edit("yaw = 0.3", "yaw = 0.3\ncolor = 'red'"),
     "obstacle[1].color: unknown key (known keys here: center, size, type, yaw)"),
    ("unknown top-level key", edit('name = "w"', 'name = "w"\ngravity = 9.8'),
     "gravity: unknown key"),
    ("missing goal", edit("[goal]\nposition = [7.2, 5.2]\nradius = 0.3\n", ""),
     "goal: missing (required)"),
    ("pose of two numbers", edit("pose = [0.6, 0.6, 0.0]", "pose = [0.6, 0.6]"),
     "start.pose: expected 3 numbers, got 2"),
    ("text for a number", edit("radius = 0.25", 'radius = "big"'),
     "obstacle[0].radius: expected a number, got a string 'big'"),
    ("obstacle outside", edit("center = [2.0, 1.5]", "center = [20.0, 1.5]"),
     "obstacle[0]: lies entirely outside the world"),
    ("bad TOML", GOOD + "\n[[obstacle]\n", "not valid TOML"),
]


@pytest.mark.parametrize("what, text, message", CASES, ids=[c[0] for c in CASES])
def test_each_invalid_world_gives_its_message(tmp_path, what, text, message):
    path = write(tmp_path, text)
    with pytest.raises(InputError) as info:
        load_world(path)
    text = str(info.value)
    assert text.startswith(f"{path}: "), text
    assert message in text, text
    assert "\n" not in text


def test_unknown_world_name_lists_the_shipped_ones():
    with pytest.raises(InputError, match=re.escape("shipped: ") + ".*thesis-course"):
        load_world("no-such-world")
    with pytest.raises(InputError, match="file not found"):
        load_world("missing/world.toml")
