"""World benchmarks: lidar scan, world step, feedback force (medians, µs).

- lidar_scan_us: one 360-beam noisy scan on `thesis-course` (vectorized caster),
  from a fixed set of free poses along the route, cycled.
- world_step_us: one 10 ms `WorldSim.step` (robot physics, clearance tracking;
  the 5 Hz scan falls on one step in 20, so the median excludes it) while
  driving the thesis course near obstacles.
- feedback_us: `FeedbackRenderer.force` from a held scan at 0.2 m from a
  cylinder, the robot moving (the 1 kHz haptic-tick cost).
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.teleop.feedback import FeedbackRenderer  # noqa: E402
from bench.timing import median_us  # noqa: E402
from sim.world import WorldSpec  # noqa: E402
from sim.world_file import load_world  # noqa: E402
from sim.world_sim import WorldSim  # noqa: E402


def _route_poses(spec: WorldSpec, n: int = 40) -> list[tuple[float, float, float]]:
    """About `n` poses (x, y [m], yaw [rad]) along the world's route, facing along it."""
    import math

    pts = [spec.start_pose[:2], *spec.route()]
    poses = []
    for (x0, y0), (x1, y1) in zip(pts[:-1], pts[1:]):
        yaw = math.atan2(y1 - y0, x1 - x0)
        for k in range(n // (len(pts) - 1) + 1):
            t = k / (n // (len(pts) - 1) + 1)
            poses.append((x0 + t * (x1 - x0), y0 + t * (y1 - y0), yaw))
    return poses


def lidar_scan_us() -> float:
    sim = WorldSim(load_world("thesis-course"), seed=0)
    poses = itertools.cycle(_route_poses(sim.spec))
    return median_us(lambda: sim.lidar.scan(next(poses)), repeat=2000)


def world_step_us() -> float:
    sim = WorldSim(load_world("thesis-course"), seed=0)
    sim.set_command(0.22, 0.5)

    def step() -> None:
        sim.step(0.01)
        if sim.time > 20.0:          # keep it near the start area's obstacles
            sim.reset()
            sim.set_command(0.22, 0.5)

    return median_us(step, repeat=5000)


def feedback_us() -> float:
    sim = WorldSim(load_world("thesis-course"), seed=0)
    pose = (4.15, 3.0, -1.6)         # 0.2 m beside cylinder 5, facing down the fourth leg
    fb = FeedbackRenderer()
    fb.update_scan(sim.lidar.scan(pose), pose)
    poses = itertools.cycle([(4.15 + 0.0002 * k, 3.0 - 0.0002 * k, -1.6) for k in range(200)])
    return median_us(lambda: fb.force(next(poses), (0.2, 0.3)), repeat=5000)


BENCHMARKS = {
    "lidar_scan_us": lidar_scan_us,
    "world_step_us": world_step_us,
    "feedback_us": feedback_us,
}
