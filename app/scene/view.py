"""The 3D scene: the Stewart device at true size and the 2D world laid on the ground beside it.

Scene frame: z up [m]. The device's base frame is the scene origin. The world
is drawn at `WORLD_SCALE` with its x axis along the scene's x axis, so a push
of the handle forward (+x) drives the robot (starting at yaw 0) to the right
on screen in both views. `SceneView.update(snapshot)` writes only what
changed, in one `server.atomic()` block; it is used live by the UI and by the
headless recorder (`app.recording.viser_file`).

The parts are the GLB meshes of `web_assets/` (made by `web_assets/make_meshes.py`
from the device description; frames in `app.devices.parts`): each leg is a
housing at its universal joint and a rod at its spherical joint, both along the
leg, so the rod slides in and out of the housing as the leg length changes.
A coloured bead on each housing shows the leg's force (blue none, red at the limit).
"""

from __future__ import annotations

import math

import numpy as np
import viser
import viser.transforms as vtf

from app.devices.parts import (
    BASE_THICKNESS_M,
    HANDLE_LENGTH_M,
    LASER_HEIGHT_M,
    PLATFORM_THICKNESS_M,
    DeviceParts,
)
from app.scene.assets import mesh_bytes, mesh_device_name
from sim.rotation import rotation
from sim.world import Box, Cylinder, Wall, WorldSpec

WORLD_SCALE = 0.1                  # scene metres per world metre
WORLD_GAP_M = 0.25                 # from the device's base centre to the world's left edge
OBSTACLE_HEIGHT_M = 0.3            # drawn height of obstacles (world metres)
FORCE_SCALE_M_PER_N = 0.01         # arrow length per newton
MIN_ARROW_N = 0.05                 # hide smaller forces (a zero arrow still shows its head)
FORCE_BEAD_M = 0.02                # force bead: this far down the housing from its far end
DEVICE_HEIGHT_M = 0.40             # base to above the handle, for framing
VIEWER_FOV_RAD = 1.3089969389957472  # viser's default vertical field of view (75 deg)
VIEWER_ASPECT = 1.6                # 1280 x 800, a common laptop browser window
OVERVIEW_DIR = (-0.5, 1.0, -1.0)   # from the front right, above: the device at the back
PANEL_FRACTION = 0.32              # of a 1280 px wide view, the panel covers the right 410 px
DRIVER_BACK_UP_AHEAD_M = (1.2, 1.0, 1.5)   # driver camera behind, above, look ahead [world m]

LEG_COLD = np.array([70, 130, 220], float)
LEG_HOT = np.array([230, 40, 40], float)
FAULT_COLOUR = (255, 150, 0)


def leg_colours(tau: np.ndarray, limit: float) -> np.ndarray:
    """(6, 3) uint8 colours, blue at no force to red at the leg-force limit [N]."""
    u = np.clip(np.abs(np.asarray(tau, float)) / max(limit, 1e-9), 0.0, 1.0)[:, None]
    return (LEG_COLD + u * (LEG_HOT - LEG_COLD)).astype(np.uint8)


def world_origin(spec: WorldSpec) -> np.ndarray:
    """Scene position of the world frame's origin (its lower-left corner) [m]."""
    return np.array([WORLD_GAP_M, -0.5 * spec.size[1] * WORLD_SCALE, 0.0])


def scene_points(spec: WorldSpec, desc=None) -> np.ndarray:
    """(n, 3) scene points [m] that outline what is drawn: the device (base, platform at home,
    handle tip) and the world's floor and walls; the cameras frame them. desc: the
    `DeviceDescription` (None: a 0.3 m box, `DEVICE_HEIGHT_M` high)."""
    if desc is None:
        device = np.array([[x, y, z] for x in (-0.15, 0.15) for y in (-0.15, 0.15)
                           for z in (0.0, DEVICE_HEIGHT_M)])
    else:
        geometry = desc.geometry()
        top = geometry.home[2] + desc.sensor.height + HANDLE_LENGTH_M
        plat = np.column_stack([geometry.platform_joints[:, :2] + geometry.home[:2],
                                np.full(6, geometry.home[2])])
        device = np.vstack([geometry.base_joints, plat, [[*geometry.home[:2], top]]])
    o = world_origin(spec)
    w, h = np.array(spec.size) * WORLD_SCALE
    world = np.array([o + (x, y, z) for x in (0.0, w) for y in (0.0, h)
                      for z in (0.0, OBSTACLE_HEIGHT_M * WORLD_SCALE)])
    return np.vstack([device, world])


def fit_camera(points: np.ndarray, view_dir, fov: float = VIEWER_FOV_RAD,
               aspect: float = VIEWER_ASPECT, fill: float = 0.94,
               panel: float = PANEL_FRACTION) -> tuple[tuple, tuple]:
    """(position, look-at) looking along `view_dir` so that `points` fill `fill` of the part
    of the view left of the control panel (`panel`: its share of the view's width).
    A few fixed-point steps on the perspective projection: scale the distance by the
    size error, shift the look-at by the centre error."""
    f = np.asarray(view_dir, float) / np.linalg.norm(view_dir)
    r = np.cross(f, (0.0, 0.0, 1.0))
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    ty = math.tan(fov / 2)
    tx = ty * aspect
    pts = np.asarray(points, float)
    look = (pts.min(axis=0) + pts.max(axis=0)) / 2
    d = float(np.max(np.linalg.norm(pts - look, axis=1))) / ty
    want_cx, want_hx, want_hy = -panel, (1.0 - panel) * fill, fill   # view coordinates
    for _ in range(60):
        rel = pts - (look - d * f)
        depth = rel @ f
        nx, ny = (rel @ r) / (depth * tx), (rel @ u) / (depth * ty)
        scale = max((nx.max() - nx.min()) / (2 * want_hx), (ny.max() - ny.min()) / (2 * want_hy))
        cx, cy = (nx.max() + nx.min()) / 2, (ny.max() + ny.min()) / 2
        look = look + (cx - want_cx) * tx * d * r + cy * ty * d * u
        d *= math.sqrt(scale)     # damped: near points grow faster than far ones
    return tuple(look - d * f), tuple(look)


def camera_presets(spec: WorldSpec, desc=None) -> dict[str, tuple[tuple, tuple]]:
    """name -> (camera position, look-at) in the scene frame [m]; "Driver" follows the robot
    (`driver_camera`), so it is not among these fixed views."""
    pts = scene_points(spec, desc)
    return {
        "Overview": fit_camera(pts, OVERVIEW_DIR),
        "Device": ((0.45, -0.45, 0.5), (0.0, 0.0, 0.22)),
        "World": fit_camera(pts[-8:], (0.0, 0.3, -1.0)),
    }


def driver_camera(spec: WorldSpec, robot_pose) -> tuple[tuple, tuple]:
    """Behind and above the robot, looking ahead along its heading (the lidar's range)."""
    x, y, yaw = robot_pose
    p = world_origin(spec) + WORLD_SCALE * np.array([x, y, 0.0])
    h = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    back, up, ahead = (WORLD_SCALE * v for v in DRIVER_BACK_UP_AHEAD_M)
    return tuple(p - back * h + (0.0, 0.0, up)), tuple(p + ahead * h)


def _yaw_wxyz(yaw: float) -> np.ndarray:
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


class SceneView:
    """Handles for everything drawn; `update(snapshot)` moves them."""

    def __init__(self, server: viser.ViserServer, desc, world_spec: WorldSpec) -> None:
        self.server, self.desc = server, desc
        self.geometry = desc.geometry()
        sc = server.scene
        sc.set_up_direction("+z")
        self._add_device(sc)
        self.world_nodes: list = []
        self.set_world(world_spec)
        self._last: dict = {}

    # -- the device -------------------------------------------------------------------
    def _add_device(self, sc) -> None:
        a = self.geometry.base_joints
        self.parts = DeviceParts.of(self.desc)
        sc.add_grid("/device/grid", width=0.4, height=0.4, cell_size=0.05, section_size=0.2,
                    position=(0.0, 0.0, -BASE_THICKNESS_M - 0.001))
        own = mesh_device_name() == self.desc.name   # meshes made for this description
        if own:
            sc.add_glb("/device/base", mesh_bytes("base_plate"))
        else:   # another device: plates from its own joints (the leg meshes still fit)
            sc.add_mesh_simple("/device/base", *_plate(self.parts.base_outline,
                                                       BASE_THICKNESS_M),
                               color=(95, 95, 105), position=(0.0, 0.0, -BASE_THICKNESS_M))
        home = self.geometry.home
        self.platform = sc.add_frame("/device/platform", show_axes=False, position=home[:3])
        if own:
            sc.add_glb("/device/platform/plate", mesh_bytes("platform"))
        else:
            sc.add_mesh_simple("/device/platform/plate",
                               *_plate(self.parts.platform_outline, PLATFORM_THICKNESS_M),
                               color=(160, 160, 170))
        sc.add_glb("/device/platform/sensor", mesh_bytes("sensor"),
                   position=(0.0, 0.0, PLATFORM_THICKNESS_M))
        self.handle_base_z = self.desc.sensor.height     # the sensing site
        sc.add_glb("/device/platform/handle", mesh_bytes("handle"),
                   position=(0.0, 0.0, self.handle_base_z))
        housing, rod = self._leg_poses(home)
        self.housings = sc.add_batched_glb("/device/housings", mesh_bytes("housing"),
                                           batched_wxyzs=housing[1], batched_positions=housing[0])
        self.rods = sc.add_batched_glb("/device/rods", mesh_bytes("rod"),
                                       batched_wxyzs=rod[1], batched_positions=rod[0])
        self.force_beads = sc.add_point_cloud(
            "/device/leg_force", points=self._bead_points(home),
            colors=np.tile(LEG_COLD.astype(np.uint8), (6, 1)), point_size=0.014,
            point_shape="circle")
        self.fault_marks = sc.add_point_cloud("/device/faulty", points=np.zeros((1, 3)),
                                              colors=FAULT_COLOUR, point_size=0.03,
                                              point_shape="circle", visible=False)
        self.leg_labels = [sc.add_label(f"/device/leg{i + 1}", f"{i + 1}",
                                        position=a[i] + (0.0, 0.0, -0.02), font_screen_scale=0.8)
                           for i in range(6)]
        self.hand_arrow = sc.add_arrows("/device/hand_force", np.zeros((1, 2, 3), np.float32),
                                        colors=(30, 180, 60), shaft_radius=0.004,
                                        head_radius=0.01, head_length=0.02, visible=False)
        self.feedback_arrow = sc.add_arrows("/device/feedback_force",
                                            np.zeros((1, 2, 3), np.float32),
                                            colors=(240, 120, 0), shaft_radius=0.004,
                                            head_radius=0.01, head_length=0.02, visible=False)

    def _leg_points(self, pose: np.ndarray) -> np.ndarray:
        """(6, 2, 3): each leg's universal joint a_i and spherical joint b_i [m]."""
        b = np.asarray(pose[:3]) + self.geometry.platform_joints @ rotation(pose[3:6]).T
        return np.stack([self.geometry.base_joints, b], axis=1)

    def _leg_poses(self, pose: np.ndarray):
        """((housing positions, wxyzs), (rod positions, wxyzs)) for platform `pose`."""
        legs = self._leg_points(pose)
        q = _z_to(legs[:, 1] - legs[:, 0])
        return (legs[:, 0], q), (legs[:, 1], q)

    def _bead_points(self, pose: np.ndarray) -> np.ndarray:
        legs = self._leg_points(pose)
        u = legs[:, 1] - legs[:, 0]
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        return (legs[:, 0] + (self.parts.housing_length - FORCE_BEAD_M) * u).astype(np.float32)

    def handle_top(self, pose: np.ndarray) -> np.ndarray:
        """Scene position of the handle's tip for platform `pose` [m]."""
        up = rotation(pose[3:6])[:, 2]
        return np.asarray(pose[:3]) + (self.handle_base_z + HANDLE_LENGTH_M) * up

    # -- the world --------------------------------------------------------------------
    def set_world(self, spec: WorldSpec) -> None:
        """(Re)draw the static world; the robot, lidar and path follow in `update`."""
        for node in self.world_nodes:
            node.remove()
        self.spec = spec
        s, sc = WORLD_SCALE, self.server.scene
        o = world_origin(spec)
        w, h = spec.size
        add = self.world_nodes.append
        root = sc.add_frame("/world", show_axes=False, position=o)
        add(root)
        add(sc.add_box("/world/floor", dimensions=(w * s, h * s, 0.002), color=(225, 225, 215),
                       position=(w * s / 2, h * s / 2, -0.001)))
        z = OBSTACLE_HEIGHT_M * s
        for i, ob in enumerate(spec.obstacles):
            name = f"/world/obstacle{i}"
            if isinstance(ob, Cylinder):
                add(sc.add_cylinder(name, radius=ob.radius * s, height=z, color=(120, 110, 160),
                                    position=(ob.center[0] * s, ob.center[1] * s, z / 2)))
            elif isinstance(ob, Box):
                add(sc.add_box(name, dimensions=(ob.size[0] * s, ob.size[1] * s, z),
                               color=(170, 120, 70), wxyz=_yaw_wxyz(ob.yaw),
                               position=(ob.center[0] * s, ob.center[1] * s, z / 2)))
            elif isinstance(ob, Wall):
                (x0, y0), (x1, y1) = ob.start, ob.end
                length = math.hypot(x1 - x0, y1 - y0)
                add(sc.add_box(name, dimensions=(length * s, ob.thickness * s, z),
                               color=(110, 110, 110),
                               wxyz=_yaw_wxyz(math.atan2(y1 - y0, x1 - x0)),
                               position=((x0 + x1) / 2 * s, (y0 + y1) / 2 * s, z / 2)))
        for i, (cx, cy, bw, bh) in enumerate(((w / 2, -0.05, w + 0.2, 0.1),
                                              (w / 2, h + 0.05, w + 0.2, 0.1),
                                              (-0.05, h / 2, 0.1, h), (w + 0.05, h / 2, 0.1, h))):
            add(sc.add_box(f"/world/boundary{i}", dimensions=(bw * s, bh * s, z / 2),
                           color=(80, 80, 80), position=(cx * s, cy * s, z / 4)))
        route = np.array([spec.start_pose[:2], *spec.route()]) * s
        add(sc.add_line_segments("/world/route", _segments(route, 0.0005),
                                 colors=(160, 160, 200), thickness=1.5,
                                 thickness_units="screen"))
        add(sc.add_cylinder("/world/goal", radius=spec.goal_radius * s, height=0.001,
                            color=(40, 200, 90), opacity=0.6,
                            position=(*np.array(spec.goal_position) * s, 0.0005)))
        add(sc.add_label("/world/goal/label", "goal", position=(0.0, 0.0, 0.02)))
        x, y, yaw = spec.start_pose
        add(sc.add_frame("/world/start", axes_length=0.03, axes_radius=0.002,
                         position=(x * s, y * s, 0.0), wxyz=_yaw_wxyz(yaw)))
        self.robot = sc.add_frame("/world/robot", show_axes=False, position=(x * s, y * s, 0.0),
                                  wxyz=_yaw_wxyz(yaw))
        add(self.robot)
        add(sc.add_glb("/world/robot/body", mesh_bytes("robot"), scale=s))
        self.lidar = sc.add_point_cloud("/world/lidar", points=np.zeros((1, 3), np.float32),
                                        colors=(230, 30, 30), point_size=0.004, visible=False)
        self.path = sc.add_line_segments("/world/path", np.zeros((1, 2, 3), np.float32),
                                         colors=(30, 60, 200), thickness=3.0,
                                         thickness_units="screen", visible=False)
        add(self.lidar)
        add(self.path)
        self._last = {}

    # -- per frame --------------------------------------------------------------------
    def update(self, snap) -> None:
        """Move everything to `snap` (a `Snapshot`); unchanged parts are not re-sent."""
        with self.server.atomic():
            self._update_device(snap)
            self._update_world(snap)

    def _update_device(self, snap) -> None:
        pose = np.asarray(snap.pose, float)
        self.platform.position = pose[:3]
        self.platform.wxyz = vtf.SO3.from_matrix(rotation(pose[3:6])).wxyz
        (hp, hq), (rp, rq) = self._leg_poses(pose)
        self.housings.batched_positions, self.housings.batched_wxyzs = hp, hq
        self.rods.batched_positions, self.rods.batched_wxyzs = rp, rq
        self.force_beads.points = self._bead_points(pose)
        self.force_beads.colors = leg_colours(snap.tau_applied, snap.leg_limit)
        faulty = tuple(bool(f) for f in snap.faulty)
        legs = self._leg_points(pose)
        if faulty != self._last.get("faulty"):
            self._last["faulty"] = faulty
            for i, label in enumerate(self.leg_labels):
                label.text = f"{i + 1} FAULT" if faulty[i] else f"{i + 1}"
        if any(faulty):
            self.fault_marks.points = legs[list(faulty)].mean(axis=1).astype(np.float32)
        self.fault_marks.visible = any(faulty)
        top = self.handle_top(pose)
        _arrow(self.hand_arrow, top, np.asarray(snap.wrench_hand[:3], float))
        fb = np.asarray(snap.feedback_force, float)
        _arrow(self.feedback_arrow, top, np.array([fb[0], fb[1], 0.0]))

    def _update_world(self, snap) -> None:
        s = WORLD_SCALE
        x, y, yaw = snap.robot_pose
        self.robot.position = (x * s, y * s, 0.0)
        self.robot.wxyz = _yaw_wxyz(yaw)
        key = snap.scan_pose
        if snap.scan_ranges is not None and key != self._last.get("scan"):
            self._last["scan"] = key
            xy = scan_points(snap)
            self.lidar.visible = len(xy) > 0
            if len(xy):
                self.lidar.points = (np.column_stack([xy, np.full(len(xy), LASER_HEIGHT_M)])
                                     * s).astype(np.float32)
        n = len(snap.path)
        if n != self._last.get("path"):
            self._last["path"] = n
            self.path.visible = n >= 2
            if n >= 2:
                self.path.points = _segments(np.asarray(snap.path) * s, 0.001)


def scan_points(snap) -> np.ndarray:
    """(n, 2) world positions [m] of the snapshot's lidar returns (no-return beams left out)."""
    if snap.scan_ranges is None or snap.scan_pose is None:
        return np.zeros((0, 2))
    r = np.asarray(snap.scan_ranges, float)
    ok = np.isfinite(r)
    sx, sy, syaw = snap.scan_pose
    ang = syaw + snap.scan_angle_min + snap.scan_angle_increment * np.flatnonzero(ok)
    return np.column_stack([sx + r[ok] * np.cos(ang), sy + r[ok] * np.sin(ang)])


def _z_to(u: np.ndarray) -> np.ndarray:
    """(n, 4) wxyz quaternions turning +z onto the directions `u` (n, 3)."""
    u = u / np.linalg.norm(u, axis=1, keepdims=True)
    q = np.column_stack([1.0 + u[:, 2], -u[:, 1], u[:, 0], np.zeros(len(u))])
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _arrow(handle, start: np.ndarray, force: np.ndarray) -> None:
    big = float(np.linalg.norm(force)) >= MIN_ARROW_N
    if big:
        handle.points = np.array([[start, start + FORCE_SCALE_M_PER_N * force]], np.float32)
    handle.visible = big


def _segments(xy: np.ndarray, z: float) -> np.ndarray:
    """(n, 2) polyline -> (n - 1, 2, 3) segments at height z [m]."""
    p = np.column_stack([xy, np.full(len(xy), z)]).astype(np.float32)
    return np.stack([p[:-1], p[1:]], axis=1)


def _plate(joints: np.ndarray, thickness: float) -> tuple[np.ndarray, np.ndarray]:
    """A prism over a convex outline (n, 2+) [m], sorted by angle, `thickness` [m] thick."""
    xy = joints[np.argsort(np.arctan2(joints[:, 1], joints[:, 0])), :2]
    n = len(xy)
    v = np.vstack([np.column_stack([xy, np.zeros(n)]), np.column_stack([xy, np.full(n, thickness)]),
                   np.array([[0.0, 0.0, 0.0], [0.0, 0.0, thickness]])]).astype(np.float32)
    faces = []
    for i in range(n):
        j = (i + 1) % n
        faces += [(2 * n, j, i), (2 * n + 1, n + i, n + j), (i, j, n + j), (i, n + j, n + i)]
    return v, np.array(faces, np.uint32)
