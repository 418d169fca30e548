"""World files (TOML) -> `sim.world.WorldSpec`, with errors that name file, key and reason.

Format: `sim/worlds/README.md`. Shipped worlds live in `sim/worlds/*.toml` and
are loaded by name (`load_world("thesis-course")`); anything else is a path.
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

from sim.errors import InputError
from sim.robot import RobotConfig
from sim.table import Table, load_toml
from sim.world import Box, Cylinder, Obstacle, Wall, WorldSpec, validate_world

OBSTACLE_TYPES = ("cylinder", "box", "wall")
MAX_SIZE_M = 1000.0   # a world's side, an obstacle's size [m]
MAX_COORD_M = 1e4     # any coordinate [m] (validate_world then checks it is inside)


def shipped_worlds() -> list[str]:
    """Names of the worlds shipped in `sim/worlds/`, sorted."""
    folder = resources.files("sim") / "worlds"
    return sorted(p.name[: -len(".toml")] for p in folder.iterdir() if p.name.endswith(".toml"))


def world_path(name_or_path: str | Path) -> Path:
    """The file of a shipped world name, or `name_or_path` itself when it is a path."""
    text = str(name_or_path)
    path = Path(text)
    if path.suffix == ".toml" or path.exists() or "/" in text or "\\" in text:
        return path
    if text not in shipped_worlds():
        raise InputError(f"{text}: no such world file or shipped world "
                         f"(shipped: {', '.join(shipped_worlds())})")
    ref = resources.files("sim") / "worlds" / f"{text}.toml"
    with resources.as_file(ref) as p:
        return Path(p)


def load_world(name_or_path: str | Path, robot: RobotConfig | None = None) -> WorldSpec:
    """Read and validate a world: a shipped name (`thesis-course`) or a TOML path.

    robot: the robot the world must fit (start clearance); the Burger by default.
    Raises `InputError` naming the file, key and reason.
    """
    path = world_path(name_or_path)
    table = load_toml(path)
    spec = parse_world(table, source=table.source)
    validate_world(spec, (robot or RobotConfig()).radius_m)
    return spec


def parse_world(t: Table, source: str) -> WorldSpec:
    """The world described by a parsed TOML table (types and signs checked, geometry not)."""
    name = t.string("name")
    if not 1 <= len(name) <= 64 or not name.isprintable():
        raise t.error("name", f"must be 1 to 64 printable characters, got {name!r}")
    size = _pair(t, "size", positive=True)

    start = t.table("start")
    pose = start.vector("pose", 3, min=-MAX_COORD_M, max=MAX_COORD_M, unit="m (x, y), rad (yaw)")
    start.finish()

    goal = t.table("goal")
    goal_position = _pair(goal, "position")
    goal_radius = goal.number("radius", positive=True, max=MAX_SIZE_M, unit="m")
    goal.finish()

    waypoints: tuple[tuple[float, float], ...] = ()
    if "route" in t:
        route = t.table("route")
        raw = route.raw("waypoints")
        if not isinstance(raw, list):
            raise route.error("waypoints", "expected a list of [x, y] points")
        points: list[tuple[float, float]] = []
        for i, p in enumerate(raw):
            if not isinstance(p, list) or len(p) != 2:
                raise route.error(f"waypoints[{i}]", f"expected [x, y], got {p!r}")
            x, y = (route.check_number(f"waypoints[{i}][{j}]", v, min=-MAX_COORD_M,
                                       max=MAX_COORD_M, unit="m") for j, v in enumerate(p))
            points.append((x, y))
        route.finish()
        waypoints = tuple(points)

    obstacles = tuple(_obstacle(ob) for ob in t.tables("obstacle"))
    t.finish()
    return WorldSpec(name=name, size=size, start_pose=(pose[0], pose[1], pose[2]),
                     goal_position=goal_position, goal_radius=goal_radius,
                     obstacles=obstacles, waypoints=waypoints, source=source)


def _pair(t: Table, key: str, positive: bool = False) -> tuple[float, float]:
    """[x, y] in metres: a point (within +-MAX_COORD_M) or, positive, a size (0, MAX_SIZE_M]."""
    if positive:
        x, y = t.vector(key, 2)
        for i, v in enumerate((x, y)):
            t.check_number(f"{key}[{i}]", v, positive=True, max=MAX_SIZE_M, unit="m")
        return (x, y)
    x, y = t.vector(key, 2, min=-MAX_COORD_M, max=MAX_COORD_M, unit="m")
    return (x, y)


def _obstacle(ob: Table) -> Obstacle:
    kind = ob.string("type", choices=OBSTACLE_TYPES)
    if kind == "cylinder":
        result: Obstacle = Cylinder(center=_pair(ob, "center"),
                                    radius=ob.number("radius", positive=True, max=MAX_SIZE_M,
                                                     unit="m"))
    elif kind == "box":
        result = Box(center=_pair(ob, "center"), size=_pair(ob, "size", positive=True),
                     yaw=ob.number("yaw", 0.0, min=-2 * math.pi, max=2 * math.pi, unit="rad"))
    else:
        start, end = _pair(ob, "start"), _pair(ob, "end")
        if start == end:
            raise ob.error("end", "must differ from start (zero-length wall)")
        result = Wall(start=start, end=end,
                      thickness=ob.number("thickness", positive=True, max=MAX_SIZE_M, unit="m"))
    ob.finish()
    return result
