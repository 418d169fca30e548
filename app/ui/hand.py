"""The operator's hand in the browser: a gizmo on the handle, or a constant push.

The gizmo is the virtual hand. Its displacement from the handle tip at home,
times `HAND_GAIN`, is the hand target offset sent to the engine
(`set_hand_target`); the simulated hand's spring pulls the handle towards it,
so the F/T sensor measures the wrench and the admittance loop moves the
handle. Drag end (and the controller's disconnect) releases the hand: the
handle re-centres and the robot stops. While nobody drags, the gizmo rides
on the handle tip. The gain is below 1 so that the ±10 mm handle travel maps
onto a comfortable ±4 cm drag.

The constant push (Hand folder) holds a fixed target offset in x and y [mm]
from home while its checkbox is ticked: the same virtual hand, held still.
"""

from __future__ import annotations

import numpy as np
import viser

HAND_GAIN = 0.25          # target offset [m] per metre of gizmo drag
MAX_TARGET_M = 0.03       # clamp of the target offset per axis [m]
GIZMO_SCALE_M = 0.12


def target_from_drag(displacement) -> tuple[float, float]:
    """Hand target offset (x, y) [m] for a gizmo displacement (x, y, ...) [m]."""
    d = np.clip(np.asarray(displacement[:2], float) * HAND_GAIN, -MAX_TARGET_M, MAX_TARGET_M)
    return float(d[0]), float(d[1])


class HandInput:
    """The gizmo and the push sliders; `send(cmd, **args)` goes to the engine."""

    def __init__(self, server: viser.ViserServer, scene, send, lock) -> None:
        self.server, self.scene, self.send, self.lock = server, scene, send, lock
        self.rest = scene.handle_top(scene.geometry.home)
        self.dragging: int | None = None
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
        for h in (self.push_x, self.push_y, self.push):
            h.on_update(self._on_push)

    def _on_gizmo(self, event: viser.TransformControlsEvent) -> None:
        if not self.lock.allowed(event.client_id):
            return   # the frame loop puts the gizmo back on the handle
        if event.phase == "end":
            self.dragging = None
            self.send("release_hand")
            return
        self.dragging = event.client_id
        self.send("set_hand_target", offset=target_from_drag(event.target.position - self.rest))

    def _on_push(self, event) -> None:
        if event.client_id is not None and not self.lock.allowed(event.client_id):
            return
        if self.push.value:
            self.send("set_hand_target", offset=(self.push_x.value / 1e3,
                                                 self.push_y.value / 1e3))
        elif event.target is self.push:
            self.send("release_hand")

    def release(self) -> None:
        """Deadman: let go (controller left, or control changed hands)."""
        self.dragging = None
        if self.push.value:
            self.push.value = False
        self.send("release_hand")

    def update(self, snap) -> None:
        """The gizmo rides on the handle tip while nobody drags it."""
        if self.dragging is None:
            self.gizmo.position = self.scene.handle_top(np.asarray(snap.pose, float))
