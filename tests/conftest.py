"""Shared fixtures. MuJoCo warnings fail a test: `MujocoDevice.step` raises on any.

Hypothesis has no deadline here: the first example of a test that reaches the
compiled control core may compile it (seconds, once per clean checkout), and a
wall-clock deadline would fail it by luck.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from hypothesis import settings

from app.devices.description import DeviceDescription
from app.model.kinematics import StewartGeometry

settings.register_profile("no-deadline", deadline=None)
settings.load_profile("no-deadline")


@pytest.fixture(scope="session")
def desc() -> DeviceDescription:
    return DeviceDescription.default()


@pytest.fixture(scope="session")
def geometry(desc) -> StewartGeometry:
    return desc.geometry()


def wait_for(predicate, timeout: float = 5.0, poll: float = 0.02) -> bool:
    """Poll `predicate` until it is true (True) or `timeout` [s] passes (False)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(poll)
    return False


def thesis_trajectory(t: float) -> np.ndarray:
    """X_d(t) of eq. 38."""
    s = np.sin(0.2 * np.pi * t)
    return np.array([0.02 * s, 0.02 * np.cos(0.2 * np.pi * t), 0.26 + 0.02 * s,
                     np.pi / 36 * s, np.pi / 60 * s, np.pi / 45 * s])
