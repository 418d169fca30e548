"""Physical meaning of the MightyZap 12Lf-17F-90's register values.

Shared by the emulator (registers -> plant) and the hardware backend (leg
force -> goal current). From the 12Lf manual and datasheet
(docs/hardware.md §1.5); the linear speed scale and the
interpolation between the three stall-force points are assumptions.
"""

from __future__ import annotations

import numpy as np

POSITION_COUNTS = 4096                 # 12-bit potentiometer over the stroke
MAX_POSITION = POSITION_COUNTS - 1
MAX_SPEED_RAW = 1023                   # Goal Speed 0..1023, 0 = no motion
NO_LOAD_SPEED_MPS = 0.084              # datasheet no-load speed at 12 V [m/s]
MAX_CURRENT_MA = 1600                  # Goal Current ceiling [mA]
DEFAULT_CURRENT_MA = 800               # Current Limit default, copied to Goal Current
IDLE_CURRENT_MA = 25                   # datasheet idle draw 20-30 mA

# Stall force vs Goal Current, 17 N model (EM-M §2.2.1, ±15 %).
_STALL_CURRENT_MA = np.array([0.0, 100.0, 800.0, 1600.0])
_STALL_FORCE_N = np.array([0.0, 8.0, 60.0, 100.0])


def speed_mps(goal_speed_raw: int) -> float:
    """Rod speed limit [m/s] for a Goal Speed register value (linear in the register)."""
    raw = min(max(int(goal_speed_raw), 0), MAX_SPEED_RAW)
    return NO_LOAD_SPEED_MPS * raw / MAX_SPEED_RAW


def speed_raw(speed: float) -> int:
    """Goal Speed register value for a rod speed [m/s], clipped to 0..1023."""
    return int(round(min(max(speed / NO_LOAD_SPEED_MPS, 0.0), 1.0) * MAX_SPEED_RAW))


def stall_force_n(current_ma: float) -> float:
    """Stall force [N] the actuator can push against at Goal Current `current_ma`."""
    return float(np.interp(current_ma, _STALL_CURRENT_MA, _STALL_FORCE_N))


def current_for_force_ma(force_n: float) -> int:
    """Smallest Goal Current [mA] whose stall force reaches |force_n|, clipped to 0..1600."""
    return int(round(np.interp(abs(force_n), _STALL_FORCE_N, _STALL_CURRENT_MA)))


def present_current_ma(force_n: float) -> int:
    """Present Current [mA] while holding |force_n|: the stall curve plus idle draw."""
    return min(MAX_CURRENT_MA, IDLE_CURRENT_MA + current_for_force_ma(force_n))
