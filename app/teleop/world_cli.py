"""`haptic-teleop world check|scan|show|list`: tools for world authors.

FILE is a world file path or a shipped world's name (`thesis-course`).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from app.errors import InputError
from app.output_paths import check_output_file
from sim.lidar import Lidar, LidarConfig
from sim.raycast import RayCaster
from sim.robot import RobotConfig
from sim.table import MAX_SEED
from sim.world import BOUNDARY, WorldSpec, clearance, signed_distances, world_geometry
from sim.world_file import load_world, shipped_worlds

IMAGE_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg")  # what `world show` can write


def register(sub) -> None:
    p = sub.add_parser("world", help="world file tools: check, scan, show, list")
    w = p.add_subparsers(dest="world_command", metavar="ACTION", required=True)

    c = w.add_parser("check", help="validate a world file and print a summary")
    c.add_argument("file", help="world file or shipped world name")
    c.set_defaults(func=_check)

    s = w.add_parser("scan", help="print one lidar scan taken from a robot pose")
    s.add_argument("file", help="world file or shipped world name")
    s.add_argument("--pose", nargs=3, type=float, required=True, metavar=("X", "Y", "YAW"),
                   help="robot pose: x [m], y [m], yaw [rad]")
    s.add_argument("--noise-free", action="store_true", help="no range noise (still 1 mm steps)")
    s.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    s.add_argument("--json", action="store_true",
                   help="print JSON (ranges with null for no return or too close)")
    s.set_defaults(func=_scan)

    d = w.add_parser("show", help="draw a world (and optionally a scan) to a PNG")
    d.add_argument("file", help="world file or shipped world name")
    d.add_argument("--out", required=True, help="output image: .png (added when there is no "
                   "suffix), .pdf, .svg or .jpg")
    d.add_argument("--pose", nargs=3, type=float, metavar=("X", "Y", "YAW"),
                   help="also draw the robot and its noise-free scan at this pose")
    d.set_defaults(func=_show)

    li = w.add_parser("list", help="list the shipped worlds")
    li.set_defaults(func=_list)


def _route_length(spec: WorldSpec) -> float:
    points = [spec.start_pose[:2], *spec.route()]
    return sum(math.dist(a, b) for a, b in zip(points[:-1], points[1:]))


def _check(args) -> int:
    spec = load_world(args.file)
    kinds = [ob.kind for ob in spec.obstacles]
    plural = {"cylinder": "cylinders", "box": "boxes", "wall": "walls"}
    counts = ", ".join(f"{kinds.count(k)} {plural[k]}" for k in plural)
    geometry = world_geometry(spec)
    x, y, yaw = spec.start_pose
    start_clear = clearance(geometry, (x, y)) - RobotConfig().radius_m
    print(f"{spec.source}: world {spec.name!r} OK")
    print(f"  size {spec.size[0]:g} x {spec.size[1]:g} m, walled; obstacles: {counts}")
    print(f"  start ({x:g}, {y:g}) yaw {yaw:g} rad, clearance {start_clear:.3f} m")
    print(f"  goal ({spec.goal_position[0]:g}, {spec.goal_position[1]:g}) radius "
          f"{spec.goal_radius:g} m")
    print(f"  route: {len(spec.waypoints)} waypoints, {_route_length(spec):.2f} m via the "
          f"waypoints from start to goal")
    return 0


def _pose(spec: WorldSpec, pose) -> tuple[float, float, float]:
    x, y, yaw = pose
    if not all(math.isfinite(v) for v in pose):
        raise InputError(f"--pose: expected finite numbers, got {pose}")
    w, h = spec.size
    if not (0 <= x <= w and 0 <= y <= h):
        raise InputError(f"--pose: ({x:g}, {y:g}) is outside the world [0, {w:g}] x [0, {h:g}]")
    for d, owner in signed_distances(world_geometry(spec), (x, y)):
        if d < 0 and owner != BOUNDARY:
            raise InputError(f"--pose: ({x:g}, {y:g}) is inside obstacle[{owner}] "
                             f"({spec.obstacles[owner].kind})")
    return (x, y, yaw)


def _scan(args) -> int:
    if not 0 <= args.seed <= MAX_SEED:
        raise InputError(f"--seed: must be an integer in [0, {MAX_SEED}], got {args.seed}")
    spec = load_world(args.file)
    pose = _pose(spec, args.pose)
    cfg = LidarConfig()
    lidar = Lidar(RayCaster(world_geometry(spec), cfg.range_max), cfg, args.seed)
    scan = lidar.scan(pose, noise=not args.noise_free)
    if args.json:
        print(json.dumps(scan.to_json_dict()))
        return 0
    print(f"{spec.source}: scan from ({pose[0]:g}, {pose[1]:g}) yaw {pose[2]:g} rad"
          f"{' (noise free)' if args.noise_free else f' (noise seed {args.seed})'}")
    print(f"  {len(scan.ranges)} beams from {math.degrees(scan.angle_min):g} deg, every "
          f"{math.degrees(scan.angle_increment):g} deg counter-clockwise; range "
          f"{scan.range_min:g}-{scan.range_max:g} m; '-' no return, '<' too close")
    for start in range(0, len(scan.ranges), 10):
        row = scan.ranges[start:start + 10]
        cells = " ".join(f"{r:6.3f}" if math.isfinite(r) else ("     <" if r < 0 else "     -")
                         for r in row)
        print(f"  {start:3d} deg: {cells}")
    return 0


def _show(args) -> int:
    import matplotlib

    matplotlib.use("Agg")
    from app.teleop.world_plot import draw_world

    out = args.out
    if out.strip() and not Path(out).suffix:
        out += ".png"  # what matplotlib would write; reported as written
    out = check_output_file(out, "--out", IMAGE_SUFFIXES)
    spec = load_world(args.file)
    pose = _pose(spec, args.pose) if args.pose else None
    fig = draw_world(spec, pose)
    try:
        fig.savefig(out, dpi=120)
    except OSError as exc:
        raise InputError(f"{out}: cannot write ({exc.strerror})") from None
    print(f"wrote {out} (world {spec.name!r})")
    return 0


def _list(args) -> int:
    for name in shipped_worlds():
        spec = load_world(name)
        print(f"{name:20s} {spec.size[0]:g} x {spec.size[1]:g} m, "
              f"{len(spec.obstacles)} obstacles, {len(spec.waypoints)} waypoints")
    return 0
