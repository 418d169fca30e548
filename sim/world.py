"""The 2D world: obstacles, start, goal and route, and the pymunk space built from them.

Frame: world frame, x right, y up, origin at the world rectangle's lower-left
corner; lengths [m], angles [rad] counter-clockwise. The rectangle
[0, size_x] x [0, size_y] is walled on all four sides by boxes lying just
outside it.

Every obstacle becomes convex primitives (`Geometry`): cylinders are circles,
boxes and walls are convex polygons (walls as thin rectangles, not pymunk
segments with a radius, whose ray queries miss end caps; see
docs/world.md). The pymunk space and the numpy ray
caster are both built from the same `Geometry`, so they see the same world.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pymunk

from sim.errors import InputError

# Collision categories and types shared by the robot, the lidar and the world.
CATEGORY_ROBOT = 0b01
CATEGORY_OBSTACLE = 0b10
COLLISION_TYPE_ROBOT = 1
COLLISION_TYPE_OBSTACLE = 2
OBSTACLE_FILTER = pymunk.ShapeFilter(categories=CATEGORY_OBSTACLE)
# Queries that see obstacles only (never the robot itself).
QUERY_FILTER = pymunk.ShapeFilter(mask=CATEGORY_OBSTACLE)

# Chipmunk's default slop (0.1) is in "pixels": 10 cm in metres.
COLLISION_SLOP_M = 0.0005
BOUNDARY_THICKNESS_M = 0.2
# Primitive owner index used for the four boundary walls.
BOUNDARY = -1


@dataclass(frozen=True)
class Cylinder:
    """A cylinder seen from above: a disc. center [m] world frame, radius [m]."""

    center: tuple[float, float]
    radius: float
    kind = "cylinder"


@dataclass(frozen=True)
class Box:
    """A box (the thesis's cubes) seen from above: a rectangle.

    center [m] world frame; size = (length along its own x, width) [m];
    yaw [rad] of its own x axis from the world x axis.
    """

    center: tuple[float, float]
    size: tuple[float, float]
    yaw: float = 0.0
    kind = "box"


@dataclass(frozen=True)
class Wall:
    """A straight wall from `start` to `end` [m] world frame, `thickness` [m] across.

    The wall is the rectangle centred on the segment; its ends are flat and
    stop exactly at `start` and `end`.
    """

    start: tuple[float, float]
    end: tuple[float, float]
    thickness: float
    kind = "wall"


Obstacle = Cylinder | Box | Wall


@dataclass(frozen=True)
class WorldSpec:
    """A world: rectangle, obstacles, start pose, goal circle and optional route.

    size [m]; start_pose (x [m], y [m], yaw [rad]) world frame; goal_position
    [m] and goal_radius [m]: the mission succeeds when the robot's centre is
    inside that circle; waypoints [m]: the way a pilot should take (the goal
    is implied after them). source names the file, for messages.
    """

    name: str
    size: tuple[float, float]
    start_pose: tuple[float, float, float]
    goal_position: tuple[float, float]
    goal_radius: float
    obstacles: tuple[Obstacle, ...] = ()
    waypoints: tuple[tuple[float, float], ...] = ()
    source: str = "<world>"

    def route(self) -> tuple[tuple[float, float], ...]:
        """Waypoints a pilot follows, ending at the goal position [m]."""
        points = list(self.waypoints)
        if not points or math.dist(points[-1], self.goal_position) > 1e-9:
            points.append(self.goal_position)
        return tuple(points)


@dataclass(frozen=True, eq=False)
class Geometry:
    """The world as convex primitives, world frame [m].

    circles: (K, 3) rows (cx, cy, r); polygons: tuple of (n, 2) vertex arrays,
    counter-clockwise; *_owner: the obstacle index each primitive came from,
    `BOUNDARY` for the outer walls.
    """

    circles: np.ndarray
    circle_owner: tuple[int, ...]
    polygons: tuple[np.ndarray, ...]
    polygon_owner: tuple[int, ...]
    size: tuple[float, float] = field(default=(0.0, 0.0))


def rectangle(center: tuple[float, float], size: tuple[float, float], yaw: float) -> np.ndarray:
    """Corners (4, 2) [m] of a rectangle, counter-clockwise."""
    hx, hy = size[0] / 2.0, size[1] / 2.0
    local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s], [s, c]])
    return local @ rot.T + np.asarray(center, dtype=float)


def obstacle_polygon(obstacle: Box | Wall) -> np.ndarray:
    """Corners (4, 2) [m] of a box or wall, counter-clockwise."""
    if isinstance(obstacle, Box):
        return rectangle(obstacle.center, obstacle.size, obstacle.yaw)
    (x0, y0), (x1, y1) = obstacle.start, obstacle.end
    length = math.hypot(x1 - x0, y1 - y0)
    yaw = math.atan2(y1 - y0, x1 - x0)
    return rectangle(((x0 + x1) / 2, (y0 + y1) / 2), (length, obstacle.thickness), yaw)


def boundary_polygons(size: tuple[float, float], t: float = BOUNDARY_THICKNESS_M) -> list:
    """The four outer walls, just outside [0, W] x [0, H], overlapping at the corners."""
    w, h = size
    return [
        rectangle((-t / 2, h / 2), (t, h + 2 * t), 0.0),
        rectangle((w + t / 2, h / 2), (t, h + 2 * t), 0.0),
        rectangle((w / 2, -t / 2), (w + 2 * t, t), 0.0),
        rectangle((w / 2, h + t / 2), (w + 2 * t, t), 0.0),
    ]


def world_geometry(spec: WorldSpec, boundary: bool = True) -> Geometry:
    """Convex primitives of the world's obstacles (and boundary walls)."""
    circles, circle_owner, polygons, polygon_owner = [], [], [], []
    for i, ob in enumerate(spec.obstacles):
        if isinstance(ob, Cylinder):
            circles.append((ob.center[0], ob.center[1], ob.radius))
            circle_owner.append(i)
        else:
            polygons.append(obstacle_polygon(ob))
            polygon_owner.append(i)
    if boundary:
        for poly in boundary_polygons(spec.size):
            polygons.append(poly)
            polygon_owner.append(BOUNDARY)
    return Geometry(
        circles=np.array(circles, dtype=float).reshape(-1, 3),
        circle_owner=tuple(circle_owner),
        polygons=tuple(polygons),
        polygon_owner=tuple(polygon_owner),
        size=spec.size,
    )


def polygon_signed_distance(poly: np.ndarray, point: np.ndarray) -> float:
    """Signed distance [m] from `point` to a convex CCW polygon, negative inside."""
    a = poly
    b = np.roll(poly, -1, axis=0)
    e = b - a
    w = point - a
    s = np.clip(np.einsum("ij,ij->i", w, e) / np.einsum("ij,ij->i", e, e), 0.0, 1.0)
    nearest = float(np.min(np.hypot(*(w - s[:, None] * e).T)))
    # Outward normal of a CCW edge e is (ey, -ex); inside when behind every edge.
    outward = w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]
    return -nearest if np.all(outward <= 0.0) else nearest


def signed_distances(geometry: Geometry, point) -> list[tuple[float, int]]:
    """(signed distance [m], owner index) from `point` to every primitive."""
    p = np.asarray(point, dtype=float)
    out = [(float(math.hypot(p[0] - cx, p[1] - cy) - r), owner)
           for (cx, cy, r), owner in zip(geometry.circles, geometry.circle_owner)]
    out += [(polygon_signed_distance(poly, p), owner)
            for poly, owner in zip(geometry.polygons, geometry.polygon_owner)]
    return out


def clearance(geometry: Geometry, point) -> float:
    """Distance [m] from `point` to the nearest obstacle surface, negative inside one."""
    return min((d for d, _ in signed_distances(geometry, point)), default=math.inf)


def build_space(geometry: Geometry) -> pymunk.Space:
    """A pymunk space holding the world's static obstacles (no gravity, no damping)."""
    space = pymunk.Space()
    space.gravity = (0.0, 0.0)
    space.damping = 1.0
    space.collision_slop = COLLISION_SLOP_M
    sb = space.static_body
    shapes: list[pymunk.Shape] = [
        pymunk.Circle(sb, float(r), offset=(float(cx), float(cy)))
        for cx, cy, r in geometry.circles
    ]
    shapes += [pymunk.Poly(sb, [(float(x), float(y)) for x, y in poly])
               for poly in geometry.polygons]
    for shape in shapes:
        shape.filter = OBSTACLE_FILTER
        shape.collision_type = COLLISION_TYPE_OBSTACLE
        shape.friction = 0.0
        shape.elasticity = 0.0
    space.add(*shapes)
    return space


def _describe(spec: WorldSpec, owner: int) -> str:
    if owner == BOUNDARY:
        return "the world boundary"
    return f"obstacle[{owner}] ({spec.obstacles[owner].kind})"


def validate_world(spec: WorldSpec, robot_radius: float) -> None:
    """Check that the world can be driven: raise `InputError` naming the field.

    Checks: positive sizes, the start disc (robot_radius [m]) inside the world
    and clear of every obstacle, the goal inside the world and not inside an
    obstacle, start and goal not overlapping, waypoints inside the world and
    not inside an obstacle, obstacles touching the world.
    """
    src = spec.source
    w, h = spec.size
    if w <= 0 or h <= 0:
        raise InputError(f"{src}: size: must be > 0, got [{w:g}, {h:g}]")
    for i, ob in enumerate(spec.obstacles):
        _validate_obstacle(src, i, ob, spec.size)
    geometry = world_geometry(spec)

    x, y, _ = spec.start_pose
    if not (robot_radius <= x <= w - robot_radius and robot_radius <= y <= h - robot_radius):
        raise InputError(
            f"{src}: start.pose: the robot (radius {robot_radius:g} m) at ({x:g}, {y:g}) "
            f"does not fit inside the world [0, {w:g}] x [0, {h:g}]")
    for d, owner in signed_distances(geometry, (x, y)):
        if d < robot_radius and owner != BOUNDARY:
            raise InputError(
                f"{src}: start.pose: the robot (radius {robot_radius:g} m) at ({x:g}, {y:g}) "
                f"is inside or touching {_describe(spec, owner)} "
                f"(clearance {d - robot_radius:.3f} m)")

    gx, gy = spec.goal_position
    if spec.goal_radius <= 0:
        raise InputError(f"{src}: goal.radius: must be > 0, got {spec.goal_radius:g}")
    _check_free_point(f"{src}: goal.position", (gx, gy), spec, geometry)
    gap = math.dist((x, y), (gx, gy))
    if gap < spec.goal_radius + robot_radius:
        raise InputError(
            f"{src}: goal.position: the goal circle overlaps the start (distance {gap:.3f} m < "
            f"goal radius + robot radius {spec.goal_radius + robot_radius:.3f} m)")

    for k, point in enumerate(spec.waypoints):
        _check_free_point(f"{src}: route.waypoints[{k}]", point, spec, geometry)


def _check_free_point(where: str, point, spec: WorldSpec, geometry) -> None:
    """`point` [m] must lie inside the world and outside every obstacle."""
    (px, py), (w, h) = point, spec.size
    if not (0 < px < w and 0 < py < h):
        raise InputError(f"{where}: ({px:g}, {py:g}) is outside the world "
                            f"[0, {w:g}] x [0, {h:g}]")
    for d, owner in signed_distances(geometry, (px, py)):
        if d <= 0:
            raise InputError(f"{where}: ({px:g}, {py:g}) is inside {_describe(spec, owner)}")


def _validate_obstacle(src: str, i: int, ob: Obstacle, size: tuple[float, float]) -> None:
    where = f"{src}: obstacle[{i}]"
    if isinstance(ob, Cylinder):
        if not ob.radius > 0:
            raise InputError(f"{where}.radius: must be > 0, got {ob.radius:g}")
        lo = np.subtract(ob.center, ob.radius)
        hi = np.add(ob.center, ob.radius)
    elif isinstance(ob, Box):
        for k, v in enumerate(ob.size):
            if not v > 0:
                raise InputError(f"{where}.size[{k}]: must be > 0, got {v:g}")
        poly = obstacle_polygon(ob)
        lo, hi = poly.min(axis=0), poly.max(axis=0)
    elif isinstance(ob, Wall):
        if not ob.thickness > 0:
            raise InputError(f"{where}.thickness: must be > 0, got {ob.thickness:g}")
        if math.dist(ob.start, ob.end) < 1e-6:
            raise InputError(f"{where}.end: must differ from start (zero-length wall)")
        poly = obstacle_polygon(ob)
        lo, hi = poly.min(axis=0), poly.max(axis=0)
    else:
        raise InputError(f"{where}: unknown obstacle {type(ob).__name__}")
    if hi[0] <= 0 or hi[1] <= 0 or lo[0] >= size[0] or lo[1] >= size[1]:
        raise InputError(f"{where}: lies entirely outside the world [0, {size[0]:g}] x "
                            f"[0, {size[1]:g}]")
