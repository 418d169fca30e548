"""Sensor models of the simulated device: leg position encoders and the F/T sensor.

Pure value-in, value-out models with their own seeded random generators, so a
simulated run is deterministic given a seed. The per-sample arithmetic
(quantization, noise, bias, saturation) is compiled (`encoder_counts`,
`ft_measure`); the noise is drawn a block at a time by numpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.jit import kernel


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

    def _noise_row(self) -> np.ndarray:
        return self._noise.next() if self.noise_counts > 0 else _NO_NOISE

    def measure_joints(self, qpos: np.ndarray, index: np.ndarray, offset: np.ndarray,
                       out: np.ndarray) -> None:
        """The leg lengths [m] the actuators report for the true lengths qpos[index] +
        offset (a MuJoCo model's slide joints plus the home lengths), into out (6,)."""
        encoder_lengths(qpos, index, offset, self.min_length, self.step, self.counts - 1,
                        self._noise_row(), out)


_NO_NOISE = np.zeros(6)


@kernel
def encoder_lengths(qpos: np.ndarray, index: np.ndarray, offset: np.ndarray, lo: float,
                    step: float, top: int, noise: np.ndarray, out: np.ndarray) -> None:
    """Measured lengths (6,) [m] of the true lengths qpos[index] + offset."""
    lengths = np.empty(6)
    for i in range(6):
        lengths[i] = qpos[index[i]] + offset[i]
    encoder_counts(lengths, lo, step, top, noise, out)
    for i in range(6):
        out[i] = lo + out[i] * step


@kernel
def encoder_counts(lengths: np.ndarray, lo: float, step: float, top: int, noise: np.ndarray,
                   counts: np.ndarray) -> None:
    """Encoder counts (6,) of true lengths [m]: (length - lo) / step plus noise [counts],
    rounded half to even and held in [0, top]."""
    for i in range(6):
        raw = (lengths[i] - lo) / step + noise[i]
        counts[i] = min(max(np.rint(raw), 0.0), float(top))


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
    bias: np.ndarray | None = None         # (6,) [N, N m]; None = no bias
    rng: np.random.Generator | None = None

    def __post_init__(self) -> None:
        self.capacity = np.asarray(self.capacity, float)
        self.noise_std = np.asarray(self.noise_std, float)
        self._bias = np.zeros(6) if self.bias is None else np.asarray(self.bias, float)
        self.resolution = np.array([self.force_resolution] * 3 + [self.torque_resolution] * 3)
        self.rng = self.rng or np.random.default_rng(0)
        self._noisy = bool(np.any(self.noise_std > 0))
        self._noise = _NoiseBlock(self.rng, self.noise_std)

    def measure(self, wrench: np.ndarray, sign: float = 1.0) -> tuple[np.ndarray,
                                                                      tuple[bool, ...]]:
        """The reading of the true wrench sign * wrench (6,), and the overload flags."""
        out, overload = np.empty(6), np.empty(6)
        noise = self._noise.next() if self._noisy else _NO_NOISE
        if ft_measure(np.asarray(wrench, dtype=float), sign, self._bias, noise, self.capacity,
                      self.resolution, out, overload):
            return out, tuple(bool(x) for x in overload)
        return out, _NO_OVERLOAD


_NO_OVERLOAD = (False,) * 6


@kernel
def ft_measure(wrench: np.ndarray, sign: float, bias: np.ndarray, noise: np.ndarray,
               capacity: np.ndarray, resolution: np.ndarray, out: np.ndarray,
               overload: np.ndarray) -> bool:
    """The reading (6,) of the true wrench sign * wrench: + bias + noise, saturated at the
    capacity (1.0 in overload per saturated axis), quantized to the resolution; any
    overload?"""
    any_over = False
    for i in range(6):
        w = sign * wrench[i] + bias[i] + noise[i]
        over = abs(w) > capacity[i]
        overload[i] = 1.0 if over else 0.0
        if over:
            any_over = True
            w = min(max(w, -capacity[i]), capacity[i])
        out[i] = np.rint(w / resolution[i]) * resolution[i]
    return any_over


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
