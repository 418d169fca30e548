"""A run's operator.npz: the hand's wrench of every haptic tick, for `replay`.

Streamed as the run goes (memory flat in its length): the wrenches are buffered
in blocks, appended to a temporary raw file, and packed into the archive by
`close()`.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np

BLOCK_WRENCHES = 4000   # hand wrenches buffered per write
RAW_NAME = ".operator.hand_wrench.tmp"


class OperatorRecorder:
    """`add(wrench)` every tick (base frame (6,) [N, N m]); `close(period)` writes
    `out/operator.npz`; `discard()` drops it after a failure."""

    def __init__(self, out: Path) -> None:
        self.path = out / "operator.npz"
        self._raw_path = out / RAW_NAME
        self._raw = self._raw_path.open("wb")
        self._hand = np.empty((BLOCK_WRENCHES, 6))
        self._n = 0

    def add(self, wrench: np.ndarray) -> None:
        self._hand[self._n] = wrench
        self._n += 1
        if self._n == len(self._hand):
            self._flush()

    def _flush(self) -> None:
        self._raw.write(self._hand[:self._n].astype("<f8").tobytes())
        self._n = 0

    def close(self, period: float) -> Path:
        """Pack operator.npz with the tick `period` [s]; the file written."""
        self._flush()
        self._raw.close()
        pack_operator(self.path, self._raw_path, period)
        self._raw_path.unlink()
        return self.path

    def discard(self) -> None:
        self._raw.close()
        self._raw_path.unlink(missing_ok=True)


def pack_operator(npz: Path, raw: Path, period: float) -> None:
    """operator.npz (hand_wrench (n, 6) [N, N m], period [s]) from the raw rows, in chunks
    (np.load reads it like `np.savez_compressed`'s)."""
    n = raw.stat().st_size // 48
    with zipfile.ZipFile(npz, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        with zf.open("hand_wrench.npy", "w", force_zip64=True) as f, raw.open("rb") as src:
            np.lib.format.write_array_header_1_0(
                f, {"descr": "<f8", "fortran_order": False, "shape": (n, 6)})
            while chunk := src.read(1 << 20):
                f.write(chunk)
        with zf.open("period.npy", "w") as f:
            np.lib.format.write_array(f, np.array(period))
