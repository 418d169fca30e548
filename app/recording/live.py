"""The UI's recording of a live session: the scene as `.viser`, the time series, the MCAP.

`LiveRecorder.frame(snap)` is called after every UI frame (about 30 Hz) while
recording: the `.viser` file comes from viser's scene serializer (scene messages
and the wall-clock sleeps between frames, played back by viser's client with
`?playbackPath=`); the time series is the headless runs' format
(`app.recording.timeseries.COLUMNS`, `t` = the loop time of the snapshot's tick),
one row a frame; the MCAP holds the Foxglove topics (`app.recording.mcap_file.McapBuffer`).
Nothing here knows the UI: it is handed the viser server whose scene it records.
"""

from __future__ import annotations

import io
import threading
import time
from typing import Protocol

from viser.infra import StateSerializer

from app.recording.mcap_file import McapBuffer
from app.recording.snapshot import Snapshot
from app.recording.timeseries import TimeseriesRecorder


class SceneSource(Protocol):
    """A viser server (what `get_scene_serializer` is asked of)."""

    def get_scene_serializer(self) -> StateSerializer: ...


class LiveRecorder:
    """start() / frame(snap) / stop(); then `viser_bytes`, `csv_text()` and `mcap_bytes`
    hold the session. handle_height: the device's sensing site above its platform [m]
    (the MCAP's handle frame)."""

    def __init__(self, server: SceneSource, handle_height: float) -> None:
        self.server = server
        self.handle_height = handle_height
        self.serializer: StateSerializer | None = None
        self.viser_bytes: bytes | None = None
        self.mcap: McapBuffer | None = None
        self.mcap_bytes: bytes | None = None
        self._csv = io.StringIO()
        self._series = TimeseriesRecorder(self._csv)
        self._lock = threading.Lock()   # frames (UI thread) against stop (a callback)
        self._last_wall = 0.0

    @property
    def recording(self) -> bool:
        return self.serializer is not None

    def start(self) -> None:
        with self._lock:
            self.serializer = self.server.get_scene_serializer()
            self.viser_bytes = None
            self._csv = io.StringIO()
            self._series = TimeseriesRecorder(self._csv)
            self.mcap, self.mcap_bytes = McapBuffer(self.handle_height), None
        self._last_wall = time.perf_counter()

    def frame(self, snap: Snapshot) -> None:
        """After the scene update of a frame: advance the recording's clock, keep the row."""
        with self._lock:
            if self.serializer is None or self.mcap is None:
                return
            now = time.perf_counter()
            self.serializer.insert_sleep(now - self._last_wall)
            self._last_wall = now
            self._series.add(snap)
            self.mcap.log(snap)

    def stop(self) -> None:
        with self._lock:
            if self.serializer is not None and self.mcap is not None:
                self.viser_bytes = self.serializer.serialize()
                self.serializer = None
                self.mcap_bytes, self.mcap = self.mcap.close(), None

    def csv_text(self) -> str:
        """The time series so far (the header alone before any frame)."""
        with self._lock:
            self._series.flush()
            return self._csv.getvalue()
