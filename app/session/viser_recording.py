"""A `.viser` recording of a headless run: the UI's scene replayed from the run's snapshots.

A viser server bound to a free loopback port (no client needed) draws the
scene with the UI's own `SceneView`; the scene serializer records every update
and the sleeps between snapshots. Play it with `haptic-teleop playback DIR`.
"""

from __future__ import annotations

import contextlib
import io
import socket
from pathlib import Path


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def write_viser_recording(path: Path, desc, world_spec, snapshots: list, interval_s: float
                          ) -> Path:
    import viser

    from app.ui.scene import SceneView

    with contextlib.redirect_stdout(io.StringIO()):  # no banner: nobody connects to it
        server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        scene = SceneView(server, desc, world_spec)
        serializer = server.get_scene_serializer()
        for snap in snapshots:
            scene.update(snap)
            serializer.insert_sleep(interval_s)
        path.write_bytes(serializer.serialize())
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()
    return path
