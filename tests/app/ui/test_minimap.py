"""The minimap: obstacles, goal, robot, path and scan land where the world has them."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from app.ui.minimap import GOAL, OBSTACLE, PATH, ROBOT, SCAN, render_minimap, world_background
from sim.world import Cylinder
from sim.world_file import load_world


def pixel(img, spec, x, y):
    scale = img.shape[1] / spec.size[0]
    return tuple(img[int((spec.size[1] - y) * scale), int(x * scale)])


def snap(pose, path, ranges=None, scan_pose=None):
    return SimpleNamespace(robot_pose=pose, path=np.array(path), scan_ranges=ranges,
                           scan_pose=scan_pose, scan_angle_min=0.0,
                           scan_angle_increment=2 * math.pi / 360)


def test_static_layer_has_obstacles_and_goal():
    spec = load_world("thesis-course")
    img = world_background(spec)
    assert img.shape[1] == 240 and img.shape[0] == round(240 * spec.size[1] / spec.size[0])
    cyl = next(o for o in spec.obstacles if isinstance(o, Cylinder))
    assert pixel(img, spec, *cyl.center) == OBSTACLE
    assert pixel(img, spec, *spec.goal_position) == GOAL


def test_robot_path_and_scan_are_drawn_where_they_are():
    spec = load_world("open")
    bg = world_background(spec)
    ranges = np.full(360, np.inf)
    ranges[0] = 1.0                                   # one return 1 m ahead (east)
    img = render_minimap(bg, spec, snap((1.0, 1.0, 0.0), [(3.0, 2.0), (4.0, 2.0)], ranges,
                                        (2.0, 4.0, 0.0)))
    assert pixel(img, spec, 0.95, 1.0) == ROBOT           # behind its (white) heading line
    assert pixel(img, spec, 3.5, 2.0) == PATH
    assert pixel(img, spec, 3.0, 4.0) == SCAN
    assert np.array_equal(bg, world_background(spec))   # the static layer is untouched
