"""A serial device emulated on a pseudo-terminal, with injectable faults.

`PtyEmulator` opens a pty pair (raw mode), serves the master end in a
background thread and publishes the slave path (`path`) for a driver to open
with pyserial. Subclasses implement `on_bytes` (what arrived) and may
implement `on_tick` (periodic output, e.g. a sensor stream); they answer with
`reply`, which applies the faults:

- `faults.drop_next(n, device_id)`: the next n replies are not sent;
- `faults.corrupt_next(n, device_id)`: the next n replies get a wrong checksum;
- `faults.delay_s`: every reply goes out this much later;
- `vanish()`: the pty closes under the driver, like an unplugged adapter.

A pty has no wire, but it keeps the termios speed the driver opened it at:
bytes sent at a speed other than the emulator's `baud` are dropped (counted
in `misframed`), as a UART at the wrong baud rate sees only framing errors.
"""

from __future__ import annotations

import contextlib
import os
import select
import termios
import threading
import time
import tty


class FaultInjector:
    """Pending faults of one emulator, safe to change from another thread."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._drop: list[int | None] = []
        self._corrupt: list[int | None] = []
        self.delay_s = 0.0
        self.dropped = 0
        self.corrupted = 0

    def drop_next(self, n: int = 1, device_id: int | None = None) -> None:
        """Drop the next `n` replies (of `device_id` only, if given)."""
        with self._lock:
            self._drop += [device_id] * n

    def corrupt_next(self, n: int = 1, device_id: int | None = None) -> None:
        """Corrupt the checksum of the next `n` replies (of `device_id` only, if given)."""
        with self._lock:
            self._corrupt += [device_id] * n

    def clear(self) -> None:
        with self._lock:
            self._drop.clear()
            self._corrupt.clear()
            self.delay_s = 0.0

    def take(self, device_id: int | None) -> str | None:
        """The fault for this reply: 'drop', 'corrupt' or None."""
        with self._lock:
            for queue, name in ((self._drop, "drop"), (self._corrupt, "corrupt")):
                for i, target in enumerate(queue):
                    if target is None or target == device_id:
                        del queue[i]
                        if name == "drop":
                            self.dropped += 1
                        else:
                            self.corrupted += 1
                        return name
        return None


_SPEEDS = {getattr(termios, f"B{bps}"): bps for bps in (
    9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600) if hasattr(termios, f"B{bps}")}


class PtyEmulator:
    """Base of the emulators: a pty served by a thread. Use as a context manager."""

    name = "device"
    tick_s = 0.005  # longest wait for input before `on_tick` runs again

    def __init__(self, baud: int, wire_time: bool = False) -> None:
        self.baud = baud
        self.wire_time = wire_time  # sleep for the bytes' time on a real wire
        self.faults = FaultInjector()
        self.misframed = 0  # reads dropped: sent at another baud rate
        self.error: BaseException | None = None
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)  # no echo, no line editing before the driver opens it
        self.path = os.ttyname(self._slave)
        self._stop = threading.Event()
        self._closed = False
        self._thread = threading.Thread(target=self._run, name=f"emulator-{self.name}",
                                        daemon=True)

    # -- lifecycle -------------------------------------------------------------------
    def start(self) -> PtyEmulator:
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop serving and close the pty."""
        self._stop.set()
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)
        self._close_fds()

    def vanish(self) -> None:
        """The port disappears: the driver's next read or write fails."""
        self.stop()

    def __enter__(self) -> PtyEmulator:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    @property
    def running(self) -> bool:
        return self._thread.is_alive()

    # -- for subclasses --------------------------------------------------------------------
    def on_bytes(self, data: bytes) -> None:
        raise NotImplementedError

    def on_tick(self, now: float) -> None:
        """Called at least every `tick_s` seconds (monotonic time `now`)."""

    def next_tick_s(self, now: float) -> float:
        return self.tick_s

    def corrupt(self, packet: bytes) -> bytes:
        """The packet with a wrong checksum (subclasses know where it is)."""
        return packet[:-1] + bytes(((packet[-1] + 1) & 0xFF,))

    def reply(self, packet: bytes, device_id: int | None = None) -> None:
        fault = self.faults.take(device_id)
        if fault == "drop":
            return
        if fault == "corrupt":
            packet = self.corrupt(packet)
        delay = self.faults.delay_s + (len(packet) * 10 / self.baud if self.wire_time else 0.0)
        if delay > 0:
            time.sleep(delay)
        self.write(packet)

    def write(self, data: bytes) -> None:
        view = memoryview(data)
        while view and not self._stop.is_set():
            try:
                n = os.write(self._master, view)
            except BlockingIOError:
                time.sleep(0.001)
                continue
            except OSError:
                return  # closed under us (vanish): nothing to deliver to
            view = view[n:]

    # -- thread ------------------------------------------------------------------------
    def _run(self) -> None:
        try:
            while not self._stop.is_set():
                now = time.monotonic()
                self.on_tick(now)
                timeout = max(0.0, min(self.tick_s, self.next_tick_s(now)))
                ready, _, _ = select.select([self._master], [], [], timeout)
                if ready:
                    data = os.read(self._master, 4096)
                    if self.wire_time:
                        time.sleep(len(data) * 10 / self.baud)
                    if self._driver_bps() not in (None, self.baud):
                        self.misframed += 1
                        continue
                    self.on_bytes(data)
        except OSError as exc:
            if not self._stop.is_set():
                self.error = exc
        except Exception as exc:  # noqa: BLE001 - kept for the tests and `hw emulate`
            self.error = exc

    def _driver_bps(self) -> int | None:
        """The speed the driver set on its end [bps], None if not a standard one."""
        return _SPEEDS.get(termios.tcgetattr(self._master)[5])

    def _close_fds(self) -> None:
        if self._closed:
            return
        self._closed = True
        for fd in (self._master, self._slave):
            with contextlib.suppress(OSError):  # already closed
                os.close(fd)
