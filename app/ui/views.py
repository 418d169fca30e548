"""Camera views per browser: fixed views of the scene, and the Driver view that follows the robot.

"Overview" (the initial view, also each new browser's) frames the device and the
world together; "Device" and "World" frame one of them; "Driver" sits behind
and above the robot and follows it every frame, looking ahead along its heading
where the lidar returns are, until the browser picks another view.
"""

from __future__ import annotations

import threading

from app.scene.view import SceneView, camera_presets, driver_camera

DRIVER = "Driver"


class CameraViews:
    """The view buttons' targets for `scene` on `server`; `update(snap)` once per frame."""

    def __init__(self, server, scene: SceneView) -> None:
        self.server, self.scene = server, scene
        self._drivers: set[int] = set()      # client ids in the Driver view
        self._lock = threading.Lock()
        self._robot_pose = tuple(scene.spec.start_pose)

    def names(self) -> tuple[str, ...]:
        return (*camera_presets(self.scene.spec, self.scene.desc), DRIVER)

    def set_initial(self) -> None:
        """New browsers (and viser's Reset View) start in the Overview."""
        position, look_at = camera_presets(self.scene.spec, self.scene.desc)["Overview"]
        cam = self.server.initial_camera
        cam.up_direction = (0.0, 0.0, 1.0)
        cam.position, cam.look_at = position, look_at

    def set(self, client, name: str) -> None:
        """Put `client`'s camera in view `name` (Driver: and keep it following)."""
        with self._lock:
            if name == DRIVER:
                self._drivers.add(client.client_id)
            else:
                self._drivers.discard(client.client_id)
        if name == DRIVER:
            position, look_at = driver_camera(self.scene.spec, self._robot_pose)
        else:
            position, look_at = camera_presets(self.scene.spec, self.scene.desc)[name]
        _point(client, position, look_at)

    def update(self, snap) -> None:
        """Move the Driver views' cameras to the robot's pose in `snap`."""
        self._robot_pose = tuple(snap.robot_pose)
        with self._lock:
            drivers = set(self._drivers)
        if not drivers:
            return
        clients = self.server.get_clients()
        position, look_at = driver_camera(self.scene.spec, self._robot_pose)
        for cid in drivers:
            client = clients.get(cid)
            if client is None:
                with self._lock:
                    self._drivers.discard(cid)     # the browser went away
                continue
            _point(client, position, look_at)


def _point(client, position, look_at) -> None:
    with client.atomic():
        client.camera.up_direction = (0.0, 0.0, 1.0)
        client.camera.position = position
        client.camera.look_at = look_at   # last: setting position moves look_at
