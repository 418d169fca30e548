"""Control-loop figures: one controller step, one closed-loop tracking tick.

controller_step_us: ESO2 + Proposed FTC + tau = J^-T F (kinematics excluded), replaying
the inputs of a recorded closed-loop run on the simulated device (so the observer and
surface see realistic values, not a saturated start).
tracking_tick_us: FK + Jacobian + controller + faults + f_d + plant step, as `run_tracking`.
"""

from __future__ import annotations

import time

import numpy as np

from app.control.controllers import Controller, ControlOutput, make_controller
from app.control.faults import FAULT_PRESETS as FAULTS
from app.control.faults import Disturbance
from app.control.gains import GAIN_PRESETS
from app.devices.description import DeviceDescription
from app.devices.simulated import SimulatedDevice
from app.haptics.tracking import eq38, run_tracking
from app.model.kinematics import StewartGeometry
from app.reproduce.tables import nominal_model
from bench.timing import median_us


def _setup() -> tuple[DeviceDescription, StewartGeometry, SimulatedDevice, Controller]:
    desc = DeviceDescription.default()
    geo = desc.geometry()
    device = SimulatedDevice(desc, ft_noise=False)
    ctrl = make_controller("proposed", GAIN_PRESETS["simulation"], nominal_model(desc, "rigid-top"),
                           device.period, leg_force_limit=desc.actuator.max_force)
    return desc, geo, device, ctrl


class _Recorder:
    """A `Controller` that keeps the inputs of each of `c`'s steps (to replay them)."""

    def __init__(self, c: Controller) -> None:
        self.c, self.name, self.display_name = c, c.name, c.display_name
        self.inputs: list[tuple] = []   # (dt, pose_measured, X_d, Xd_dot, Xd_ddot, J) each

    @property
    def acceleration_command(self) -> np.ndarray:
        return self.c.acceleration_command

    def reset(self, pose: np.ndarray) -> None:
        self.c.reset(pose)

    def step(self, dt: float, pose_measured: np.ndarray, X_d: np.ndarray, Xd_dot: np.ndarray,
             Xd_ddot: np.ndarray, J: np.ndarray) -> ControlOutput:
        args = (dt, pose_measured, X_d, Xd_dot, Xd_ddot, J)
        self.inputs.append(args)
        return self.c.step(*args)


def controller_step_us() -> float:
    _, geo, device, ctrl = _setup()
    rec = _Recorder(ctrl)
    run_tracking(device, rec, geo, 3.0, faults=FAULTS["simulation"], disturbance=Disturbance(),
                 start_pose=eq38(0.0)[0])
    inputs = rec.inputs[1000:3000]
    ctrl.reset(inputs[0][1])
    state = {"i": 0}

    def one() -> None:
        i = state["i"]
        if i == len(inputs):
            i = 0
            ctrl.reset(inputs[0][1])
        ctrl.step(*inputs[i])
        state["i"] = i + 1

    return median_us(one, repeat=4000, warmup=200)


def tracking_tick_us() -> float:
    _, geo, device, ctrl = _setup()
    duration = 2.0
    t0 = time.perf_counter()
    run_tracking(device, ctrl, geo, duration, faults=FAULTS["simulation"],
                 disturbance=Disturbance(), start_pose=eq38(0.0)[0])
    return (time.perf_counter() - t0) / (duration / device.period) * 1e6


BENCHMARKS = {"controller_step_us": controller_step_us, "tracking_tick_us": tracking_tick_us}

if __name__ == "__main__":
    for name, fn in BENCHMARKS.items():
        print(name, f"{fn():.1f}")
