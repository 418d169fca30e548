"""A latest-wins shared-memory slot for one pickled object: the engine's snapshots to the UI.

A seqlock over `multiprocessing.shared_memory`: the writer bumps the sequence
number to odd, writes, and bumps it to even; a reader copies the payload and
keeps it only if the sequence number did not move meanwhile (a torn read is
retried). The writer never blocks on a slow reader, and a reader sees only the
newest object, never a queue of stale ones.
"""

from __future__ import annotations

import pickle
import struct
import time
from multiprocessing import shared_memory
from typing import Any

HEADER = struct.Struct("<QQ")      # sequence number (odd while writing), payload length [B]
CHANNEL_BYTES = 4 << 20


class SnapshotChannel:
    """Latest-wins shared-memory slot for one pickled object (a seqlock)."""

    def __init__(self, name: str | None = None, size: int = CHANNEL_BYTES) -> None:
        self.shm = shared_memory.SharedMemory(name=name, create=name is None, size=size)
        self.owner = name is None
        self.name = self.shm.name
        self._seq = 0
        self._last_read = 0
        if self.owner:
            HEADER.pack_into(self._buf, 0, 0, 0)

    @property
    def _buf(self) -> memoryview:
        buf = self.shm.buf
        if buf is None:   # only after close()
            raise RuntimeError("snapshot channel used after close()")
        return buf

    def write(self, obj: object) -> None:
        data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
        if len(data) > self.shm.size - HEADER.size:
            return   # never expected: a path of 60 000 points; skip rather than corrupt
        buf = self._buf
        self._seq += 1
        HEADER.pack_into(buf, 0, self._seq, 0)                     # odd: writing
        buf[HEADER.size:HEADER.size + len(data)] = data
        self._seq += 1
        HEADER.pack_into(buf, 0, self._seq, len(data))

    def read(self) -> Any:
        """The newest object not read yet, or None."""
        buf = self._buf
        for _ in range(100):
            seq, n = HEADER.unpack_from(buf, 0)
            if seq == self._last_read or seq == 0:
                return None
            if seq % 2:
                time.sleep(0.0001)
                continue
            data = bytes(buf[HEADER.size:HEADER.size + n])
            if HEADER.unpack_from(buf, 0)[0] == seq:
                self._last_read = seq
                return pickle.loads(data)
        return None

    def close(self) -> None:
        self.shm.close()
        if self.owner:
            self.shm.unlink()
