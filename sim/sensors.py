"""Sensor models of the simulated device: leg position encoders and the F/T sensor.

Pure value-in, value-out models with their own seeded random generators, so a
simulated run is deterministic given a seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class LegEncoder:
    """MightyZap-like position readout: `counts` steps over the stroke, optional noise.

    min_length: leg length at count 0 [m]; stroke: length span of the counts [m];
    noise_counts: std of additive noise [counts] (0: exact quantization only).
    """

    min_length: float
    stroke: float
    counts: int = 4096
    noise_counts: float = 0.0
    rng: np.random.Generator | None = None

    def __post_init__(self) -> None:
        self.step = self.stroke / (self.counts - 1)
        self.rng = self.rng or np.random.default_rng(0)
        self._noise = _NoiseBlock(self.rng, np.full(6, self.noise_counts))

    def to_counts(self, lengths) -> list[int]:
        lo, step, top = self.min_length, self.step, self.counts - 1
        # Plain Python: numpy's per-call overhead dominates on six values.
        raw = [(length - lo) / step for length in lengths]
        if self.noise_counts > 0:
            raw = [r + n for r, n in zip(raw, self._noise.next().tolist())]
        return [min(max(round(r), 0), top) for r in raw]

    def measure(self, lengths: np.ndarray) -> np.ndarray:
        """Leg lengths as the actuators report them [m]."""
        lo, step = self.min_length, self.step
        return np.array([lo + c * step for c in self.to_counts(lengths)])


@dataclass
class ForceTorqueSensor:
    """RFT80-6A01-like readout of a true wrench [fx, fy, fz (N), tx, ty, tz (N m)].

    Adds a constant bias and Gaussian noise, saturates at the rated capacity
    (flagging overload on that axis), and quantizes to the output resolution.
    """

    force_resolution: float                # [N per count]
    torque_resolution: float               # [N m per count]
    capacity: np.ndarray                   # (6,) [N, N m]
    noise_std: np.ndarray                  # (6,) [N, N m]
    bias: np.ndarray | None = None         # (6,) [N, N m]
    rng: np.random.Generator | None = None

    def __post_init__(self) -> None:
        self.capacity = np.asarray(self.capacity, float)
        self.noise_std = np.asarray(self.noise_std, float)
        self.bias = np.zeros(6) if self.bias is None else np.asarray(self.bias, float)
        self.resolution = np.array([self.force_resolution] * 3 + [self.torque_resolution] * 3)
        self.rng = self.rng or np.random.default_rng(0)
        self._noisy = bool(np.any(self.noise_std > 0))
        self._noise = _NoiseBlock(self.rng, self.noise_std)

    def measure(self, wrench: np.ndarray) -> tuple[np.ndarray, tuple[bool, ...]]:
        w = wrench + self.bias
        if self._noisy:
            w += self._noise.next()
        overload = np.abs(w) > self.capacity
        if overload.any():
            np.clip(w, -self.capacity, self.capacity, out=w)
        return np.rint(w / self.resolution) * self.resolution, tuple(overload.tolist())


class _NoiseBlock:
    """Gaussian noise drawn a thousand samples at a time (one draw per tick costs ~5 us)."""

    def __init__(self, rng: np.random.Generator, std: np.ndarray, block: int = 1000) -> None:
        self.rng, self.std, self.block = rng, np.asarray(std, float), block
        self.i = block

    def next(self) -> np.ndarray:
        if self.i == self.block:
            self.samples = self.rng.normal(0.0, 1.0, (self.block, self.std.size)) * self.std
            self.i = 0
        self.i += 1
        return self.samples[self.i - 1]
