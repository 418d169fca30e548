"""Who may drive the session when several browsers are connected.

Every client sees the same state; only the controlling client's inputs reach
the engine. The first client to connect gets control; another takes it with
"Take control". E-stop is accepted from every client (a safety input). If the
controlling client disconnects, the hand is released (deadman) and control
is free until someone takes it.
"""

from __future__ import annotations

import threading
from collections.abc import Callable


class ControlLock:
    """owner: the controlling client's id, or None. `on_release` runs when the owner leaves."""

    def __init__(self, on_release: Callable[[], None]) -> None:
        self.owner: int | None = None
        self.on_release = on_release
        self._lock = threading.Lock()
        self.listeners: list[Callable[[], None]] = []

    def allowed(self, client_id: int | None) -> bool:
        """Inputs from the owner (or from Python itself, client_id None) pass."""
        return client_id is None or client_id == self.owner

    def connect(self, client_id: int) -> None:
        with self._lock:
            if self.owner is None:
                self.owner = client_id
        self._changed()

    def take(self, client_id: int) -> None:
        with self._lock:
            changed, self.owner = self.owner != client_id, client_id
        if changed:
            self.on_release()   # a new hand: the old one lets go
            self._changed()

    def disconnect(self, client_id: int) -> None:
        with self._lock:
            lost = self.owner == client_id
            if lost:
                self.owner = None
        if lost:
            self.on_release()
            self._changed()

    def _changed(self) -> None:
        for fn in self.listeners:
            fn()
