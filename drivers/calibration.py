"""Counts <-> pin-to-pin leg length of one MightyZap actuator: a two-point linear map.

The potentiometer is linear over the stroke (12-bit, 0 = retracted), but its
ends differ by about ±0.5 mm from unit to unit, so each actuator gets its own
map from two measured points: the counts at the short and the long stroke end
and the leg lengths [m] they correspond to (`haptic-teleop hw calibrate`).
The emulator uses the same map as its ground truth.
"""

from __future__ import annotations

from dataclasses import dataclass

from drivers.errors import DriverInputError
from drivers.mightyzap_model import MAX_POSITION


@dataclass(frozen=True)
class LegCalibration:
    """Actuator `device_id` drives leg `leg` (0-based); counts_min <-> length_min_m etc."""

    leg: int
    device_id: int
    counts_min: int
    counts_max: int
    length_min_m: float
    length_max_m: float

    def __post_init__(self) -> None:
        if self.counts_max <= self.counts_min:
            raise DriverInputError(
                f"leg {self.leg + 1} (ID {self.device_id}): counts_max {self.counts_max} "
                f"must exceed counts_min {self.counts_min}")
        if self.length_max_m <= self.length_min_m:
            raise DriverInputError(
                f"leg {self.leg + 1} (ID {self.device_id}): length_max {self.length_max_m} m "
                f"must exceed length_min {self.length_min_m} m")

    @property
    def metres_per_count(self) -> float:
        return (self.length_max_m - self.length_min_m) / (self.counts_max - self.counts_min)

    def length_m(self, counts: float) -> float:
        """Leg length [m] at `counts` (extrapolated outside the two points)."""
        return self.length_min_m + (counts - self.counts_min) * self.metres_per_count

    def counts(self, length_m: float) -> int:
        """Nearest register value 0..4095 for a leg length [m]."""
        raw = self.counts_min + (length_m - self.length_min_m) / self.metres_per_count
        return min(max(int(round(raw)), 0), MAX_POSITION)

    @staticmethod
    def nominal(leg: int, device_id: int, min_length_m: float, max_length_m: float
                ) -> LegCalibration:
        """The datasheet map: count 0 at the short end, 4095 at the long end."""
        return LegCalibration(leg, device_id, 0, MAX_POSITION, min_length_m, max_length_m)
