"""Ray caster vs analytic distances and pymunk's own queries; the LDS-01-like scan."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.lidar import Lidar, LidarConfig
from sim.raycast import RayCaster
from sim.world import (
    QUERY_FILTER,
    Box,
    Cylinder,
    Wall,
    WorldSpec,
    build_space,
    world_geometry,
)
from sim.world_file import load_world, shipped_worlds

RNG_SEED = 20240501


def spec_with(*obstacles, size=(50.0, 50.0)) -> WorldSpec:
    return WorldSpec("t", size, (1.0, 1.0, 0.0), (49.0, 49.0), 0.3, obstacles=tuple(obstacles))


def caster_for(*obstacles, max_range=3.5, boundary=False) -> RayCaster:
    return RayCaster(world_geometry(spec_with(*obstacles), boundary=boundary), max_range)


def unit(angle: float) -> np.ndarray:
    return np.array([[math.cos(angle), math.sin(angle)]])


def test_circle_distances_are_analytic():
    rng = np.random.default_rng(RNG_SEED)
    worst = 0.0
    for _ in range(400):
        c = rng.uniform(10, 40, 2)
        r = rng.uniform(0.05, 1.0)
        dist = rng.uniform(r + 0.01, r + 3.0)                  # origin to centre
        theta = rng.uniform(-math.pi, math.pi)                 # ray direction
        phi = rng.uniform(-0.95, 0.95) * math.asin(r / dist)   # centre off the ray, still hit
        o = c - dist * np.array([math.cos(theta + phi), math.sin(theta + phi)])
        expected = dist * math.cos(phi) - math.sqrt(r * r - (dist * math.sin(phi)) ** 2)
        got = caster_for(Cylinder(tuple(c), r), max_range=10.0).cast(o, unit(theta))[0]
        worst = max(worst, abs(got - expected))
    assert worst < 1e-9


@pytest.mark.parametrize("kind", ["box", "wall"])
def test_box_and_wall_face_distances_are_analytic(kind):
    rng = np.random.default_rng(RNG_SEED + 1)
    worst = 0.0
    for _ in range(400):
        c = rng.uniform(10, 40, 2)
        yaw = rng.uniform(-math.pi, math.pi)
        a, b = rng.uniform(0.1, 2.0, 2)        # extent along / across the face's normal
        if kind == "box":
            ob = Box(tuple(c), (2 * a, 2 * b), yaw)
        else:                                  # a wall along its own y, thickness 2a
            ax = np.array([-math.sin(yaw), math.cos(yaw)])
            ob = Wall(tuple(c - b * ax), tuple(c + b * ax), 2 * a)
        normal = np.array([math.cos(yaw), math.sin(yaw)])     # the face at +a along yaw
        tangent = np.array([-math.sin(yaw), math.cos(yaw)])
        gap = rng.uniform(0.01, 2.5)
        s = rng.uniform(-0.9, 0.9) * b
        o = c + (a + gap) * normal + s * tangent
        # A ray tilted by alpha still hits this face where |s - gap tan(alpha)| < b.
        alpha = rng.uniform(-1.2, 1.2)
        if abs(s - gap * math.tan(alpha)) >= 0.99 * b:
            alpha = 0.0
        expected = gap / math.cos(alpha)
        got = caster_for(ob, max_range=10.0).cast(o, unit(yaw + math.pi + alpha))[0]
        worst = max(worst, abs(got - expected))
    assert worst < 1e-9


def test_boundary_walls_are_at_the_world_edges():
    spec = WorldSpec("t", (8.0, 6.0), (1.0, 1.0, 0.0), (7.0, 5.0), 0.3)
    caster = RayCaster(world_geometry(spec), 10.0)
    o = (2.5, 1.5)
    dirs = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    np.testing.assert_allclose(caster.cast(o, dirs), [5.5, 4.5, 2.5, 1.5], atol=1e-12)


def test_misses_are_inf_and_hits_beyond_range_are_misses():
    caster = caster_for(Cylinder((20.0, 20.0), 0.5), max_range=3.5)
    assert caster.cast((10.0, 20.0), unit(0.0))[0] == math.inf        # 9.5 m away
    assert caster.cast((16.5, 20.0), unit(math.pi))[0] == math.inf    # pointing away
    assert caster.cast((16.5, 20.0), unit(0.0))[0] == pytest.approx(3.0, abs=1e-12)


def _pymunk_ranges(space, origin, dirs, max_range):
    out = []
    for d in dirs:
        hit = space.segment_query_first(tuple(origin), tuple(origin + max_range * d), 0.0,
                                        QUERY_FILTER)
        out.append(hit.alpha * max_range if hit is not None else math.inf)
    return np.array(out)


@pytest.mark.parametrize("name", shipped_worlds())
def test_caster_equals_pymunk_segment_queries_on_shipped_worlds(name):
    spec = load_world(name)
    geometry = world_geometry(spec)
    space = build_space(geometry)
    caster = RayCaster(geometry, 3.5)
    rng = np.random.default_rng(RNG_SEED + 2)
    angles = np.arange(360) * (2 * math.pi / 360)
    for _ in range(40):       # free space and, sometimes, inside obstacles (both read 0)
        o = rng.uniform((0.05, 0.05), np.subtract(spec.size, 0.05))
        yaw = rng.uniform(-math.pi, math.pi)
        dirs = np.stack([np.cos(angles + yaw), np.sin(angles + yaw)], axis=1)
        ours = caster.cast(o, dirs)
        ref = _pymunk_ranges(space, o, dirs, 3.5)
        assert np.array_equal(np.isinf(ours), np.isinf(ref))
        finite = np.isfinite(ref)
        assert np.max(np.abs(ours[finite] - ref[finite]), initial=0.0) < 1e-9


def test_origin_inside_an_obstacle_reads_zero_like_pymunk():
    spec = spec_with(Box((5.0, 5.0), (1.0, 1.0), 0.3), Cylinder((8.0, 8.0), 0.5))
    geometry = world_geometry(spec)
    space, caster = build_space(geometry), RayCaster(geometry, 3.5)
    dirs = np.stack([np.cos(np.arange(8)), np.sin(np.arange(8))], axis=1)
    for o in (np.array([5.1, 4.9]), np.array([8.2, 8.1])):
        np.testing.assert_array_equal(caster.cast(o, dirs), 0.0)
        np.testing.assert_array_equal(_pymunk_ranges(space, o, dirs, 3.5), 0.0)


# -- the scan ---------------------------------------------------------------------
def room_lidar(config=None, seed=0, obstacles=()) -> Lidar:
    spec = WorldSpec("room", (4.0, 4.0), (2.0, 2.0, 0.0), (3.5, 3.5), 0.2, obstacles=obstacles)
    return Lidar(RayCaster(world_geometry(spec), 3.5), config or LidarConfig(), seed)


def test_scan_has_the_lds01_fields():
    scan = room_lidar().scan((2.0, 2.0, 0.0), stamp=1.2)
    assert len(scan.ranges) == 360
    assert scan.angle_min == 0.0
    assert scan.angle_increment == 2 * math.pi / 360
    assert math.degrees(scan.angle_increment) == pytest.approx(1.0, abs=1e-12)
    assert scan.angle_max == pytest.approx(math.radians(359.0), abs=1e-12)
    assert (scan.range_min, scan.range_max, scan.scan_time) == (0.12, 3.5, 0.2)
    assert scan.stamp == 1.2
    assert not scan.ranges.flags.writeable
    d = scan.to_json_dict()
    assert set(d) >= {"angle_min", "angle_increment", "range_min", "range_max", "ranges"}


def test_noise_free_scan_is_true_range_quantized_to_1mm_with_mount_offset():
    lidar = room_lidar()
    scan = lidar.scan((2.0, 2.0, 0.0), noise=False)
    # Sensor 32 mm behind the centre: forward wall at 2.0 + 0.032, rear at 2.0 - 0.032.
    assert scan.ranges[0] == pytest.approx(2.032, abs=1e-12)
    assert scan.ranges[180] == pytest.approx(1.968, abs=1e-12)
    assert scan.ranges[90] == pytest.approx(2.0, abs=1e-12)
    mm = scan.ranges * 1000.0
    np.testing.assert_allclose(mm, np.round(mm), atol=1e-6)
    np.testing.assert_allclose(scan.ranges, lidar.true_ranges((2.0, 2.0, 0.0)), atol=0.0005)


def test_mount_offset_and_yaw_are_configurable():
    cfg = LidarConfig(mount_x_m=0.1, mount_y_m=0.05, mount_yaw_rad=math.pi / 2)
    scan = room_lidar(cfg).scan((2.0, 2.0, 0.0), noise=False)
    # Beam 0 of a sensor turned 90 deg left looks along +y from y = 2.05.
    assert scan.ranges[0] == pytest.approx(1.95, abs=1e-12)
    assert scan.ranges[90] == pytest.approx(2.1, abs=1e-12)   # along -x from x = 2.1


def test_gaussian_noise_is_seeded_with_the_configured_sigma():
    pose = (2.0, 2.0, 0.3)
    a = room_lidar(seed=7).scan(pose)
    b = room_lidar(seed=7).scan(pose)
    c = room_lidar(seed=8).scan(pose)
    np.testing.assert_array_equal(a.ranges, b.ranges)
    assert not np.array_equal(a.ranges, c.ranges)
    lidar = room_lidar(seed=3)
    truth = lidar.true_ranges(pose)
    errors = np.concatenate([lidar.scan(pose).ranges - truth for _ in range(30)])
    assert abs(np.std(errors) - 0.01) < 0.0007
    assert abs(np.mean(errors)) < 0.001


def test_no_return_is_inf_and_too_close_is_minus_inf():
    big = WorldSpec("big", (20.0, 20.0), (10.0, 10.0, 0.0), (15.0, 15.0), 0.2)
    lidar = Lidar(RayCaster(world_geometry(big), 3.5), LidarConfig(), 0)
    assert np.all(lidar.scan((10.0, 10.0, 0.0)).ranges == math.inf)
    # Backed up to within 8 cm of the wall: the rear beams are closer than range_min.
    scan = room_lidar().scan((0.11, 2.0, 0.0), noise=False)
    assert scan.ranges[180] == -math.inf
    assert np.isfinite(scan.ranges[90])
    assert scan.to_json_dict()["ranges"][180] is None
