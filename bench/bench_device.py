"""Device-model figures: kinematics, forward kinematics, one plant step with sensor reads."""

from __future__ import annotations

import numpy as np

from app.devices.description import DeviceDescription
from bench.timing import median_us
from sim.mujoco_device import MujocoDevice

_POSE = np.array([0.01, -0.005, 0.27, 0.05, -0.03, 0.1])


def kinematics_us() -> float:
    """leg_lengths + jacobian at one pose."""
    g = DeviceDescription.default().geometry()
    return median_us(lambda: (g.leg_lengths(_POSE), g.jacobian(_POSE)))


def fk_warm_us() -> float:
    """forward() warm-started from a pose 20 um / 20 urad away (one 1 ms tick of motion)."""
    g = DeviceDescription.default().geometry()
    lengths = g.leg_lengths(_POSE)
    guess = _POSE + 2e-5
    return median_us(lambda: g.forward(lengths, guess))


def plant_step_us() -> float:
    """One 1 ms MuJoCo step with leg-length and F/T reads, holding home with a leg PD."""
    plant = MujocoDevice(DeviceDescription.default())
    tau = np.full(6, 2.5)

    def tick() -> None:
        plant.read_leg_lengths()
        plant.read_wrench()
        plant.set_leg_forces(tau)
        plant.step()
        plant.reset() if plant.time > 0.2 else None  # stay near home: no PD in the figure
    return median_us(tick, repeat=3000)


BENCHMARKS = {"kinematics_us": kinematics_us, "fk_warm_us": fk_warm_us,
              "plant_step_us": plant_step_us}
