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


class WidgetGate:
    """Holds every state-changing widget to the value the controller last gave it.

    viser writes a browser's change into the server-side handle before any
    callback runs, broadcasts it to the other browsers, and for a websocket that
    never sent a camera message runs no callback at all. So a check inside a
    widget's callback is too late (the value is already there for the next
    command to read) and sometimes never happens. The gate therefore listens to
    the raw widget-update stream, on viser's event loop right after viser's own
    handler: a change from the controller is accepted and `apply` runs; anyone
    else's is put back at once, for every browser. Commands read the accepted
    values (`value`), never a handle's live one.

    A change made from Python (client None: the UI following the engine, a test)
    counts as the controller's.
    """

    def __init__(self, server, lock: ControlLock, refuse: Callable[[int], None]) -> None:
        from viser._messages import GuiUpdateMessage

        self.lock = lock
        self._refuse = refuse
        self._accepted: dict[str, list] = {}          # uuid -> [handle, value, apply]
        self._mutex = threading.RLock()
        # viser has no public hook that sees updates from unregistered websockets
        server._websock_server.register_handler(GuiUpdateMessage, self._incoming)  # noqa: SLF001

    def guard(self, handle, apply: Callable[[], None] | None = None) -> None:
        """Gate `handle`; `apply()` runs after each accepted change."""
        entry = [handle, handle.value, apply]
        with self._mutex:
            self._accepted[handle._impl.uuid] = entry   # noqa: SLF001 - viser's widget id

        def programmatic(event) -> None:
            if event.client_id is None:
                self._accept(entry)
        handle.on_update(programmatic)

    def value(self, handle):
        """The accepted value of a gated widget."""
        with self._mutex:
            return self._accepted[handle._impl.uuid][1]   # noqa: SLF001

    def show(self, handle, value) -> None:
        """Set a gated widget from Python to what the engine already runs (no `apply`)."""
        with self._mutex:
            self._accepted[handle._impl.uuid][1] = value   # noqa: SLF001
            handle.value = value

    def handles(self) -> list:
        with self._mutex:
            return [entry[0] for entry in self._accepted.values()]

    def _accept(self, entry: list) -> None:
        with self._mutex:
            handle, old, apply = entry
            if handle.value == old:
                return
            entry[1] = handle.value
        if apply is not None:
            apply()

    def _incoming(self, client_id: int, message) -> None:
        with self._mutex:
            entry = self._accepted.get(message.uuid)
            if entry is None or "value" not in message.updates:
                return
            if not self.lock.allowed(client_id):
                handle, value, _ = entry
                if handle.value != value:
                    handle.value = value   # to every browser, the acting one included
                refused = True
            else:
                refused = False
        if refused:
            self._refuse(client_id)
        else:
            self._accept(entry)
