"""One fully resolved run of a campaign or a tuning study, and its hash.

A `RunConfig` holds every choice a run depends on (task, controller, gains,
faults, plant variation, seed), as plain values, so it pickles to a worker
process or a Ray task and hashes to the same key everywhere: the key under
which the run's result is stored, so a campaign resumes without rerunning it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass

TRACKING_TASKS = ("table2", "table4")   # eq. 38 tracking on the MuJoCo device
TASKS = TRACKING_TASKS


@dataclass(frozen=True)
class FaultDraw:
    """Constant faults of a run: legs (1..6), rho (lost fraction), bias [N], from onset [s]."""

    legs: tuple[int, ...]
    rho: tuple[float, ...]
    bias: tuple[float, ...]
    onset: float

    def label(self) -> str:
        return ";".join(f"L{leg}:rho={r:.3f},b={b:+.3f}"
                        for leg, r, b in zip(self.legs, self.rho, self.bias)) \
            + f"@{self.onset:.2f}s"


@dataclass(frozen=True)
class RunConfig:
    """Everything one run depends on.

    task: "table2"/"table4" (eq. 38 tracking); duration [s]; start: "rest" or
    "on-trajectory"; nominal: the controller's model kind, nominal_file its file
    for "estimated"; controller: registry name; preset: gain preset;
    overrides: sorted (gain, value) pairs; faults: a preset name or fault-file
    path, or a `FaultDraw`; payload_pct: handle mass change [%];
    com_offset_mm: handle COM height change [mm]; leg_noise_counts: encoder
    noise std [counts]; disturbance: f_d on; seed: device noise seed.
    """

    task: str
    duration: float
    controller: str
    preset: str = "simulation"
    overrides: tuple[tuple[str, float], ...] = ()
    faults: str | FaultDraw = "simulation"
    payload_pct: float = 0.0
    com_offset_mm: float = 0.0
    leg_noise_counts: float = 0.0
    disturbance: bool = True
    seed: int = 0
    start: str = "rest"
    nominal: str = "rigid-top"
    nominal_file: str | None = None

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @property
    def key(self) -> str:
        """Hash of the resolved configuration (16 hex digits)."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def factor_columns(self) -> dict:
        """The factors as flat columns of a results row."""
        f = self.faults
        if isinstance(f, FaultDraw):
            faults, legs = f.label(), ",".join(map(str, f.legs))
            rho_max = max(f.rho) if f.rho else 0.0
            bias_max = max((abs(b) for b in f.bias), default=0.0)
            onset = f.onset
            n_legs = len(f.legs)
        else:
            faults, legs, rho_max, bias_max, onset, n_legs = f, "", None, None, None, None
        return {"run_id": self.key, "task": self.task, "duration_s": self.duration,
                "controller": self.controller, "preset": self.preset,
                "overrides": json.dumps(dict(self.overrides), sort_keys=True),
                "faults": faults, "fault_legs": legs, "n_fault_legs": n_legs,
                "rho_max": rho_max, "bias_max_abs_n": bias_max, "onset_s": onset,
                "payload_pct": self.payload_pct, "com_offset_mm": self.com_offset_mm,
                "leg_noise_counts": self.leg_noise_counts, "disturbance": self.disturbance,
                "seed": self.seed, "start": self.start, "nominal": self.nominal}
