"""`ui --foxglove [PORT]`: the session's Foxglove topics live, over foxglove-sdk's WebSocket server.

The same topics as `session.mcap` (`app.recording.foxglove_topics`), one frame per
UI frame (about 30 Hz) and each new scan, in a foxglove context of its own.
Bound to the UI's host (127.0.0.1 by default). Open Foxglove, "Open connection",
`ws://127.0.0.1:PORT`.
"""

from __future__ import annotations

import foxglove

from app.errors import InputError
from app.recording.foxglove_topics import FoxgloveTopics

DEFAULT_PORT = 8765     # Foxglove's usual WebSocket port


class FoxgloveLive:
    """A running Foxglove WebSocket server; `log(snap)` per frame; `stop()`."""

    def __init__(self, host: str, port: int, handle_height: float) -> None:
        self.context = foxglove.Context()
        try:
            self.server = foxglove.start_server(name="haptic-teleop", host=host, port=port,
                                                context=self.context)
        except (OSError, RuntimeError) as exc:
            raise InputError(f"--foxglove {port}: cannot serve there ({exc})") from None
        self.topics = FoxgloveTopics(self.context, handle_height)

    @property
    def port(self) -> int:
        return self.server.port

    def log(self, snap) -> None:
        self.topics.log(snap)

    def stop(self) -> None:
        self.server.stop()
