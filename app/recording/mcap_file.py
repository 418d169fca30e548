"""A headless run's `session.mcap`: the Foxglove topics written as the run goes.

`McapRecorder.sample(engine)` is called every haptic tick (next to the time
series recorder); every `every` ticks (10: 100 Hz at 1 kHz) it writes one frame
of `app.recording.foxglove_topics`, and the scan whenever the world took a new one
(5 Hz). The file is streamed to disk as it goes; `close()` finishes it (its
summary and index), also after an interrupted run.
"""

from __future__ import annotations

import io
from pathlib import Path

import foxglove

from app.errors import InputError
from app.recording.foxglove_topics import FoxgloveTopics

FRAME_HZ = 100.0        # pose, wrench, feedback, /tf, leg forces
STATUS_HZ = 10.0        # faults and safety state


class McapRecorder:
    """Writes the engine's topics into `path`, in a foxglove context of its own (no other
    sink sees them). period: haptic tick [s]; handle_height: sensing site above the
    platform frame [m]."""

    def __init__(self, path: Path, period: float, handle_height: float) -> None:
        self.path = Path(path)
        self.every = max(1, int(round(1.0 / (FRAME_HZ * period))))
        self.context = foxglove.Context()
        try:
            self.writer = foxglove.open_mcap(self.path, allow_overwrite=True,
                                             context=self.context)
        except OSError as exc:
            raise InputError(f"{self.path}: cannot write the MCAP file ({exc})") from None
        self.topics = FoxgloveTopics(self.context, handle_height,
                                     status_every=int(round(FRAME_HZ / STATUS_HZ)))
        self._scan = None

    @staticmethod
    def in_dir(out: Path, engine) -> McapRecorder:
        """`out/session.mcap` for `engine`'s device (the directory is made if need be)."""
        try:
            Path(out).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"{out}: cannot create the output directory ({exc.strerror})"
                             ) from None
        return McapRecorder(Path(out) / "session.mcap", engine.device.period,
                            engine.desc.sensor.height)

    def sample(self, engine) -> None:
        scan = engine.world.latest_scan
        frame = (engine.ticks - 1) % self.every == 0
        new_scan = scan is not None and scan is not self._scan
        if not (frame or new_scan):
            return
        snap = engine.snapshot()
        if frame:
            self.topics.log_frame(snap)
        if new_scan:
            self._scan = scan
            self.topics.log_scan(snap)

    def close(self) -> Path:
        self.writer.close()
        return self.path


class McapBuffer:
    """The UI recorder's MCAP: `log(snap)` per UI frame into memory; `close()` -> the bytes.
    handle_height: sensing site above the platform frame [m]."""

    def __init__(self, handle_height: float) -> None:
        self._buffer = io.BytesIO()
        self.context = foxglove.Context()
        self.writer = foxglove.open_mcap(self._buffer, context=self.context)
        self.topics = FoxgloveTopics(self.context, handle_height)

    def log(self, snap) -> None:
        self.topics.log(snap)

    def close(self) -> bytes:
        self.writer.close()
        return self._buffer.getvalue()
