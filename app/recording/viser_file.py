"""A `.viser` recording of a headless run: the UI's scene, drawn as the run goes.

A viser server bound to a free loopback port (no client needed) draws the
scene with the UI's own `SceneView`; the scene serializer records every update
and the sleeps between frames. Play it with `haptic-teleop playback DIR`.

Subsampling (so memory is flat in the run's length): frames are drawn every
`FRAME_TICKS` ticks (30 frames/s at 1 kHz) for runs up to `MAX_FRAMES` frames
(2 min); a longer run is drawn evenly at `MAX_FRAMES` frames over its duration
(a 10 min run at 6 frames/s). The robot's path in a frame is thinned to at most
`MAX_PATH_POINTS` points (every 2^k-th point, k as small as fits).
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import math
import socket
from pathlib import Path

import numpy as np

FRAME_TICKS = 33          # ticks between frames at most [ticks]
MAX_FRAMES = 3600         # frames in one recording at most
MAX_PATH_POINTS = 512     # points of the drawn path at most


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def frame_ticks(duration_s: float, period_s: float) -> int:
    """Ticks between frames for a run of `duration_s` at tick `period_s`."""
    return max(FRAME_TICKS, math.ceil(duration_s / period_s / MAX_FRAMES))


def thin_path(path: np.ndarray, max_points: int = MAX_PATH_POINTS) -> np.ndarray:
    """Every 2^k-th point of `path` (n, 2), k as small as gives <= max_points; the last kept."""
    stride = 1
    while len(path) > stride * max_points:
        stride *= 2
    if stride == 1:
        return path
    return np.concatenate([path[:-1:stride], path[-1:]])


class ViserRecording:
    """Draws a frame per `add(snapshot)`, with `interval_s` [s] between frames; `close()`
    writes the file (`discard()` drops it)."""

    def __init__(self, path: Path, desc, world_spec, interval_s: float) -> None:
        import viser

        from app.scene.view import SceneView

        self.path, self.interval_s = path, interval_s
        with contextlib.redirect_stdout(io.StringIO()):  # no banner: nobody connects to it
            self._server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
        try:
            self._scene = SceneView(self._server, desc, world_spec)
            self._serializer = self._server.get_scene_serializer()
        except BaseException:
            self._stop()
            raise
        self.frames = 0

    def add(self, snap) -> None:
        if self.frames:
            self._serializer.insert_sleep(self.interval_s)
        self._scene.update(dataclasses.replace(snap, path=thin_path(np.asarray(snap.path))))
        self.frames += 1

    def close(self) -> Path:
        try:
            self.path.write_bytes(self._serializer.serialize())
        finally:
            self._stop()
        return self.path

    def discard(self) -> None:
        self._stop()

    def _stop(self) -> None:
        with contextlib.redirect_stdout(io.StringIO()):
            self._server.stop()
