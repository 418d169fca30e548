"""Shared fixtures of the driver tests: a scripted fake port and emulator pairs."""

from __future__ import annotations

import pytest

from drivers.emulators.mightyzap_bus import MightyZapBusEmulator
from drivers.emulators.plant import LockedPlant, ServoPlant
from drivers.emulators.rft80 import Rft80Emulator

TIMEOUT_S = 0.05  # short: every expected timeout in these tests costs this much


class FakePort:
    """Records what a driver writes and serves scripted replies, byte for byte."""

    path = "fake"

    def __init__(self, replies: list[bytes] | None = None) -> None:
        self.written: list[bytes] = []
        self.replies = list(replies or [])
        self.reads = 0
        self._pending = b""

    def write(self, data: bytes) -> None:
        self.written.append(bytes(data))
        if self.replies:
            self._pending += self.replies.pop(0)

    def read_until_deadline(self, n: int, deadline: float) -> bytes:
        self.reads += 1
        out, self._pending = self._pending[:n], self._pending[n:]
        return out

    def read_available(self) -> bytes:
        self.reads += 1
        out, self._pending = self._pending, b""
        return out

    def discard_input(self) -> None:
        pass

    def close(self) -> None:
        pass


@pytest.fixture
def plant():
    return LockedPlant(ServoPlant())


@pytest.fixture
def zap_emulator(plant):
    with MightyZapBusEmulator(plant, ids=(1, 2, 3, 4, 5, 6)) as emu:
        yield emu


@pytest.fixture
def rft_emulator(plant):
    with Rft80Emulator(plant) as emu:
        yield emu


@pytest.fixture
def fake_port():
    """A factory: fake_port(replies) -> FakePort."""
    return FakePort
