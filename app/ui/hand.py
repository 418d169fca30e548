"""The operator's hand in the browser: a gizmo on the handle, or a constant push.

The gizmo is the virtual hand. Its displacement from the handle tip at home,
times `HAND_GAIN`, is the hand target offset sent to the engine
(`SetHandTarget`); the simulated hand's spring pulls the handle towards it,
so the F/T sensor measures the wrench and the admittance loop moves the
handle. Drag end (and the controller's disconnect) releases the hand: the
handle re-centres and the robot stops. While nobody drags, the gizmo rides
on the handle tip. The gain is below 1 so that the ±10 mm handle travel maps
onto a comfortable ±4 cm drag.

The constant push (Hand folder) holds a fixed target offset in x and y [mm]
from home while its checkbox is ticked: the same virtual hand, held still.

Only the controlling client moves the hand: the push widgets are held by the
`WidgetGate`, and a gizmo drag from anyone else is put back where the
controller left it as it arrives (the target sent is always the controller's
own last gizmo pose, never one another client wrote into the shared handle).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import viser

from app.recording.snapshot import Snapshot
from app.scene.view import SceneView
from app.session.commands import Command, ReleaseHand, SetHandTarget
from app.ui.control_lock import WidgetGate

HAND_GAIN = 0.25          # target offset [m] per metre of gizmo drag
MAX_TARGET_M = 0.03       # clamp of the target offset per axis [m]
GIZMO_SCALE_M = 0.12


def target_from_drag(displacement: np.ndarray) -> tuple[float, float]:
    """Hand target offset (x, y) [m] for a gizmo displacement (x, y, ...) [m]."""
    d = np.clip(np.asarray(displacement[:2], float) * HAND_GAIN, -MAX_TARGET_M, MAX_TARGET_M)
    return float(d[0]), float(d[1])


class HandInput:
    """The gizmo and the push sliders; `send(command)` goes to the engine; `gate` is the
    UI's `WidgetGate` (and its lock)."""

    def __init__(self, server: viser.ViserServer, scene: SceneView,
                 send: Callable[[Command], None], gate: WidgetGate) -> None:
        from viser._messages import TransformControlsUpdateMessage

        self.server, self.scene, self.send = server, scene, send
        self.gate, self.lock = gate, gate.lock
        self.rest = scene.handle_top(scene.geometry.home)
        self.dragging: int | None = None
        self._pose = np.asarray(self.rest, float)   # the controller's last gizmo position
        self.gizmo = server.scene.add_transform_controls(
            "/hand", scale=GIZMO_SCALE_M, position=self.rest, active_axes=(True, True, False),
            disable_rotations=True, depth_test=False)
        self.gizmo.on_update(self._on_gizmo)
        gui = server.gui
        with gui.add_folder("Hand", expand_by_default=False):
            gui.add_markdown("Drag the gizmo on the handle, or hold a constant push "
                             "(hand target offset from home):")
            self.push_x = gui.add_slider("Push x [mm]", min=-20.0, max=20.0, step=0.5,
                                         initial_value=8.0)
            self.push_y = gui.add_slider("Push y [mm]", min=-20.0, max=20.0, step=0.5,
                                         initial_value=0.0)
            self.push = gui.add_checkbox("Hold push", False)
        gate.guard(self.push_x, self._push_moved)
        gate.guard(self.push_y, self._push_moved)
        gate.guard(self.push, self._push_toggled)
        # viser has no public hook on the raw gizmo stream (it sees every websocket)
        server._websock_server.register_handler(  # noqa: SLF001
            TransformControlsUpdateMessage, self._incoming_pose)

    def _incoming_pose(self, client_id: int, message) -> None:
        """A drag update, on viser's event loop right after viser wrote it into the gizmo:
        the controller's is sent in arrival order; anyone else's is put back at once."""
        if message.name != self.gizmo.name:
            return
        if self.lock.allowed(client_id):
            self._pose = np.asarray(message.position, float)
            self.dragging = client_id
            self.send(SetHandTarget(target_from_drag(self._pose - self.rest)))
        else:
            self.gizmo.position = self._pose if self.dragging is not None else self.rest

    def _on_gizmo(self, event: viser.TransformControlsEvent) -> None:
        """Drag start and end (the updates go through `_incoming_pose`)."""
        if not self.lock.allowed(event.client_id):
            return
        if event.phase == "end":
            self.dragging = None
            self.send(ReleaseHand())

    def _push_target(self) -> None:
        v = self.gate.value
        self.send(SetHandTarget((v(self.push_x) / 1e3, v(self.push_y) / 1e3)))

    def _push_moved(self) -> None:
        if self.gate.value(self.push):
            self._push_target()

    def _push_toggled(self) -> None:
        if self.gate.value(self.push):
            self._push_target()
        else:
            self.send(ReleaseHand())

    def release(self) -> None:
        """Deadman: let go (controller left, or control changed hands)."""
        self.dragging = None
        self.gate.show(self.push, False)
        self.send(ReleaseHand())

    def update(self, snap: Snapshot) -> None:
        """The gizmo rides on the handle tip while nobody drags it."""
        if self.dragging is None:
            self.gizmo.position = self.scene.handle_top(np.asarray(snap.pose, float))
