"""World geometry, the pymunk space built from it, and the drivability checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.errors import InputError
from sim.world import (
    BOUNDARY,
    CATEGORY_OBSTACLE,
    Box,
    Cylinder,
    Wall,
    WorldSpec,
    build_space,
    clearance,
    obstacle_polygon,
    validate_world,
    world_geometry,
)


def spec(*obstacles, start=(0.6, 0.6, 0.0), goal=(7.2, 5.2), radius=0.3, waypoints=()):
    return WorldSpec("t", (8.0, 6.0), start, goal, radius, obstacles=obstacles,
                     waypoints=waypoints, source="t.toml")


def test_polygons_are_counter_clockwise_rectangles():
    for ob in (Box((1.0, 2.0), (0.6, 0.4), 0.3), Wall((5.5, 0.0), (5.5, 3.5), 0.1)):
        p = obstacle_polygon(ob)
        area = 0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])
        assert area > 0
    wall = obstacle_polygon(Wall((5.5, 0.0), (5.5, 3.5), 0.1))
    np.testing.assert_allclose(wall.min(axis=0), [5.45, 0.0], atol=1e-12)
    np.testing.assert_allclose(wall.max(axis=0), [5.55, 3.5], atol=1e-12)


def test_clearance_is_the_signed_distance_to_the_nearest_surface():
    g = world_geometry(spec(Cylinder((2.0, 1.5), 0.25), Box((4.0, 3.0), (0.6, 0.4), 0.0)))
    assert clearance(g, (2.0, 2.0)) == pytest.approx(0.25)
    assert clearance(g, (2.0, 1.5)) == pytest.approx(-0.25)
    assert clearance(g, (4.0, 3.5)) == pytest.approx(0.3)
    assert clearance(g, (4.0, 3.0)) == pytest.approx(-0.2)
    assert clearance(g, (0.1, 3.0)) == pytest.approx(0.1)         # the boundary


def test_space_holds_every_primitive_as_an_obstacle():
    s = spec(Cylinder((2.0, 1.5), 0.25), Box((4.0, 3.0), (0.6, 0.4), 0.3),
             Wall((5.5, 0.0), (5.5, 3.5), 0.1))
    g = world_geometry(s)
    assert g.polygon_owner.count(BOUNDARY) == 4
    space = build_space(g)
    assert len(space.shapes) == 3 + 4
    assert all(sh.filter.categories == CATEGORY_OBSTACLE for sh in space.shapes)
    assert space.collision_slop < 0.001


@pytest.mark.parametrize("world, message", [
    (spec(start=(0.05, 0.6, 0.0)),
     "start.pose: the robot \\(radius 0.105 m\\) at \\(0.05, 0.6\\) does not fit"),
    (spec(Cylinder((0.7, 0.6), 0.2)),
     "start.pose: .* inside or touching obstacle\\[0\\] \\(cylinder\\)"),
    (spec(Box((4.0, 4.0), (1.0, 1.0)), Box((0.8, 0.8), (0.3, 0.3))),
     "start.pose: .* obstacle\\[1\\] \\(box\\)"),
    (spec(goal=(0.8, 0.8)), "goal.position: the goal circle overlaps the start"),
    (spec(goal=(9.0, 5.0)), "goal.position: \\(9, 5\\) is outside the world"),
    (spec(Wall((7.0, 5.2), (7.5, 5.2), 0.2)),
     "goal.position: .* inside obstacle\\[0\\] \\(wall\\)"),
    (spec(goal=(7.2, 5.2), radius=-0.1), "goal.radius: must be > 0"),
    (spec(Cylinder((3.0, 3.0), -1.0)), "obstacle\\[0\\].radius: must be > 0, got -1"),
    (spec(Box((3.0, 3.0), (0.0, 1.0))), "obstacle\\[0\\].size\\[0\\]: must be > 0"),
    (spec(Wall((3.0, 3.0), (3.0, 3.0), 0.1)), "obstacle\\[0\\].end: must differ from start"),
    (spec(Wall((3.0, 3.0), (4.0, 3.0), 0.0)), "obstacle\\[0\\].thickness: must be > 0"),
    (spec(Cylinder((30.0, 3.0), 1.0)), "obstacle\\[0\\]: lies entirely outside the world"),
    (spec(Cylinder((3.0, 3.0), 0.5), waypoints=((3.1, 3.0),)),
     "route.waypoints\\[0\\]: \\(3.1, 3\\) is inside obstacle\\[0\\] \\(cylinder\\)"),
])
def test_undrivable_worlds_are_rejected_with_the_field_named(world, message):
    with pytest.raises(InputError, match="^t.toml: " + message):
        validate_world(world, 0.105)


def test_route_ends_at_the_goal():
    assert spec(waypoints=((2.0, 0.6),)).route() == ((2.0, 0.6), (7.2, 5.2))
    assert spec(waypoints=((2.0, 0.6), (7.2, 5.2))).route() == ((2.0, 0.6), (7.2, 5.2))
    assert spec().route() == ((7.2, 5.2),)
    assert math.isclose(spec().goal_radius, 0.3)
