"""Drawing a world (and a robot with its scan) with matplotlib, for `world show` and reports."""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon, Rectangle

from sim.lidar import Lidar, LidarConfig
from sim.raycast import RayCaster
from sim.robot import RobotConfig
from sim.world import Cylinder, WorldSpec, obstacle_polygon, world_geometry


def draw_world(spec: WorldSpec, pose=None, path=None) -> Figure:
    """A figure of the world: obstacles numbered as in the file, start, goal, route.

    pose: (x, y, yaw) to draw the robot and its noise-free scan; path: (n, 2)
    robot positions [m] to draw as a trace.
    """
    w, h = spec.size
    fig = Figure(figsize=(2.0 + 1.0 * w, 1.0 + 1.0 * h))
    ax = fig.add_subplot(1, 1, 1)
    t = 0.1
    ax.add_patch(Rectangle((-t, -t), w + 2 * t, h + 2 * t, fill=False, lw=6, ec="0.3"))
    for i, ob in enumerate(spec.obstacles):
        if isinstance(ob, Cylinder):
            ax.add_patch(Circle(ob.center, ob.radius, fc="tab:blue", ec="k"))
            c = ob.center
        else:
            poly = obstacle_polygon(ob)
            ax.add_patch(Polygon(poly, closed=True,
                                 fc="tab:orange" if ob.kind == "box" else "0.45", ec="k"))
            c = poly.mean(axis=0)
        ax.annotate(str(i), c, ha="center", va="center", fontsize=8, color="w")

    route = np.array([spec.start_pose[:2], *spec.route()])
    ax.plot(route[:, 0], route[:, 1], "--", color="tab:green", lw=1, label="route")
    ax.plot(route[1:-1, 0], route[1:-1, 1], "o", color="tab:green", ms=3)
    ax.add_patch(Circle(spec.goal_position, spec.goal_radius, fc="none", ec="tab:red", lw=2))
    ax.annotate("goal", spec.goal_position, ha="center", va="center", color="tab:red")
    _robot(ax, spec.start_pose, "tab:green")
    if path is not None and len(path):
        p = np.asarray(path)
        ax.plot(p[:, 0], p[:, 1], "-", color="tab:purple", lw=1.2, label="robot path")
    if pose is not None:
        cfg = LidarConfig()
        lidar = Lidar(RayCaster(world_geometry(spec), cfg.range_max), cfg, 0)
        scan = lidar.scan(pose, noise=False)
        sx, sy, syaw = cfg.sensor_pose(pose)
        ok = np.isfinite(scan.ranges)
        a = scan.angles[ok] + syaw
        r = scan.ranges[ok]
        ax.plot(sx + r * np.cos(a), sy + r * np.sin(a), ".", color="tab:red", ms=2,
                label="scan")
        _robot(ax, pose, "tab:purple")
    ax.set_xlim(-0.3, w + 0.3)
    ax.set_ylim(-0.3, h + 0.3)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"world {spec.name!r}")
    ax.legend(loc="upper left", fontsize=8, framealpha=0.8)
    fig.tight_layout()
    return fig


def _robot(ax, pose, color: str) -> None:
    x, y, yaw = pose
    r = RobotConfig().radius_m
    ax.add_patch(Circle((x, y), r, fc="none", ec=color, lw=1.5))
    ax.plot([x, x + 1.5 * r * math.cos(yaw)], [y, y + 1.5 * r * math.sin(yaw)], "-", color=color)
