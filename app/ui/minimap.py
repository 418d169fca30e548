"""A top-down minimap of the world for the panel: obstacles, goal, path, robot and scan.

`render_minimap(background, spec, snap)` is pure numpy (an (H, W, 3) uint8 image,
north up); `Minimap` shows it as a panel image and redraws it at most `rate_hz`
times a second of wall time (8 Hz: above the lidar's 5 Hz, whatever the frame rate
above that).
"""

from __future__ import annotations

import math
import time

import numpy as np

from app.scene.view import scan_points
from sim.world import Box, Cylinder, Wall, WorldSpec

WIDTH_PX = 240
FLOOR, OBSTACLE, WALL = (232, 232, 222), (120, 110, 160), (90, 90, 90)
GOAL, ROUTE, PATH = (60, 190, 90), (175, 175, 215), (30, 60, 200)
ROBOT, HEADING, SCAN = (30, 30, 30), (250, 250, 250), (230, 30, 30)
ROBOT_RADIUS_PX = 4


def _pixel_centres(spec: WorldSpec, width_px: int) -> tuple[np.ndarray, np.ndarray, float]:
    w, h = spec.size
    scale = width_px / w                                   # px per metre
    height_px = max(1, int(round(h * scale)))
    xs = (np.arange(width_px) + 0.5) / scale
    ys = h - (np.arange(height_px) + 0.5) / scale          # row 0 is the north edge
    X, Y = np.meshgrid(xs, ys)
    return X, Y, scale


def world_background(spec: WorldSpec, width_px: int = WIDTH_PX) -> np.ndarray:
    """The static layer: floor, obstacles, route and goal (H, W, 3) uint8."""
    X, Y, scale = _pixel_centres(spec, width_px)
    img = np.empty((*X.shape, 3), np.uint8)
    img[:] = FLOOR
    for ob in spec.obstacles:
        if isinstance(ob, Cylinder):
            mask, colour = np.hypot(X - ob.center[0], Y - ob.center[1]) <= ob.radius, OBSTACLE
        elif isinstance(ob, Box):
            c, s = math.cos(ob.yaw), math.sin(ob.yaw)
            dx, dy = X - ob.center[0], Y - ob.center[1]
            mask = ((np.abs(c * dx + s * dy) <= ob.size[0] / 2)
                    & (np.abs(-s * dx + c * dy) <= ob.size[1] / 2))
            colour = (170, 120, 70)
        elif isinstance(ob, Wall):
            mask, colour = _near_segment(X, Y, ob.start, ob.end, ob.thickness / 2), WALL
        else:
            continue
        img[mask] = colour
    route = np.array([spec.start_pose[:2], *spec.route()], float)
    _polyline(img, route, scale, spec.size[1], ROUTE)
    gx, gy = spec.goal_position
    img[np.hypot(X - gx, Y - gy) <= spec.goal_radius] = GOAL     # over the route's end
    return img


def render_minimap(background: np.ndarray, spec: WorldSpec, snap) -> np.ndarray:
    """`background` with the robot's path, the scan's returns and the robot on top."""
    img = background.copy()
    scale = img.shape[1] / spec.size[0]
    h = spec.size[1]
    if len(snap.path) >= 2:
        _polyline(img, np.asarray(snap.path, float), scale, h, PATH)
    pts = scan_points(snap)
    if len(pts):
        _dots(img, pts, scale, h, SCAN)
    x, y, yaw = snap.robot_pose
    r = ROBOT_RADIUS_PX
    oy, ox = np.mgrid[-r:r + 1, -r:r + 1]
    disc = np.hypot(ox, oy) <= r
    _put(img, (x * scale + ox[disc]), ((h - y) * scale + oy[disc]), ROBOT)
    k = np.linspace(0.0, r, 2 * r + 1)
    _put(img, x * scale + k * math.cos(yaw), (h - y) * scale - k * math.sin(yaw), HEADING)
    return img


class Minimap:
    """The panel image; `update(snap)` every frame redraws it when `1 / rate_hz` has passed."""

    def __init__(self, server, spec: WorldSpec, rate_hz: float = 8.0,
                 order: float | None = None) -> None:
        self.period_s = 1.0 / rate_hz
        self._last = -float("inf")
        self.set_world(spec)
        self.handle = server.gui.add_image(self.background, label="Map", format="png",
                                           order=order)
        self.updates = 0

    def set_world(self, spec: WorldSpec) -> None:
        self.spec = spec
        self.background = world_background(spec)

    def update(self, snap) -> None:
        now = time.monotonic()
        if now - self._last < self.period_s:
            return
        self._last = now
        self.handle.image = render_minimap(self.background, self.spec, snap)
        self.updates += 1


def _near_segment(X, Y, a, b, radius: float) -> np.ndarray:
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    t = np.clip(((X - a[0]) * d[0] + (Y - a[1]) * d[1]) / max(d @ d, 1e-12), 0.0, 1.0)
    return np.hypot(X - a[0] - t * d[0], Y - a[1] - t * d[1]) <= radius


def _polyline(img, xy: np.ndarray, scale: float, h: float, colour) -> None:
    for p, q in zip(xy[:-1], xy[1:]):
        n = max(2, int(math.dist(p, q) * scale * 2) + 1)
        t = np.linspace(0.0, 1.0, n)[:, None]
        s = p + t * (q - p)
        _put(img, s[:, 0] * scale, (h - s[:, 1]) * scale, colour)


def _dots(img, xy: np.ndarray, scale: float, h: float, colour) -> None:
    for dx in (0, 1):
        for dy in (0, 1):
            _put(img, xy[:, 0] * scale + dx - 0.5, (h - xy[:, 1]) * scale + dy - 0.5, colour)


def _put(img, col, row, colour) -> None:
    c, r = np.floor(col).astype(int), np.floor(row).astype(int)
    ok = (c >= 0) & (c < img.shape[1]) & (r >= 0) & (r < img.shape[0])
    img[r[ok], c[ok]] = colour
