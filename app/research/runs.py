"""One campaign run: a `RunConfig` in, one row of factors and metrics out.

The run is the eq. 38 tracking of `reproduce table2` on a fresh MuJoCo device,
with the run's controller, gains, faults and plant variation. The nominal model
is built from the *unmodified* description: a payload change is what the
controller does not know. A watchdog checks the true pose every 10 ms of
simulated time and stops the run like the safety supervisor would (pose out of
the workspace band, overspeed, not finite): outcome "safe-stop: ...", metrics
of the part that ran.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from app.control.faults import Disturbance, FaultSet, LegFault, Signal, resolve_faults
from app.haptics.safety import SafetyConfig
from app.haptics.tracking import AXES, Trajectory, eq38
from app.research.run_config import FaultDraw, RunConfig

if TYPE_CHECKING:
    from app.control.gains import Gains
    from app.devices.description import DeviceDescription
    from app.model.dynamics import NominalModel
    from app.model.kinematics import StewartGeometry

CHECK_EVERY_S = 0.01          # watchdog period [s of simulated time]
MAX_POSITION_ERROR_M = 0.05   # |X_d - X| beyond which a run is stopped [m]
MAX_ANGLE_ERROR_RAD = 0.35    # [rad]
METRIC_NAMES = tuple(f"mae_{a}" for a in AXES) + (
    "chattering_n_per_s", "rms_tau_n", "max_tau_n", "reaching_time_s", "eso_peak")


class SafeStop(Exception):
    """The watchdog stopped the run (not an error of the tool: a result)."""

    def __init__(self, reason: str, t: float) -> None:
        super().__init__(f"{reason} at {t:.2f} s")
        self.t = t


def fault_set(faults: str | FaultDraw) -> FaultSet:
    if isinstance(faults, FaultDraw):
        return FaultSet(tuple(sorted(
            (LegFault(leg, Signal(rho), Signal(bias), faults.onset)
             for leg, rho, bias in zip(faults.legs, faults.rho, faults.bias)),
            key=lambda f: f.leg)), "draw")
    return resolve_faults(faults)


def plant_description(desc: DeviceDescription, payload_pct: float,
                      com_offset_mm: float) -> DeviceDescription:
    """The description with the handle (the payload) heavier by payload_pct [%] and its COM
    higher by com_offset_mm [mm]."""
    if payload_pct == 0.0 and com_offset_mm == 0.0:
        return desc
    handle = dataclasses.replace(desc.handle, mass=desc.handle.mass * (1 + payload_pct / 100),
                                 com_height=desc.handle.com_height + com_offset_mm / 1000)
    return dataclasses.replace(desc, handle=handle)


def gains_of(config: RunConfig) -> Gains:
    from app.control.gains import GAIN_PRESETS

    return GAIN_PRESETS[config.preset].replace(**dict(config.overrides))


def watchdog(pose_fn: Callable[[], np.ndarray], geometry: StewartGeometry,
             stroke: tuple[float, float], reference: Trajectory = eq38,
             safety: SafetyConfig | None = None) -> Callable[[float], None]:
    """progress(t) callback raising `SafeStop` when the pose pose_fn() (6,) leaves the band
    around reference(t), a leg leaves its stroke [m], the platform overspeeds or NaNs."""
    safety = safety or SafetyConfig()
    state: dict[str, tuple[float, np.ndarray] | None] = {"last": None}  # (t [s], pose)

    def check(t: float) -> None:
        pose = pose_fn()
        if not np.all(np.isfinite(pose)):
            raise SafeStop("pose not finite", t)
        err = np.abs(reference(t)[0] - pose)
        if err[:3].max() > MAX_POSITION_ERROR_M or err[3:].max() > MAX_ANGLE_ERROR_RAD:
            raise SafeStop("pose left the workspace band", t)
        lengths = geometry.leg_lengths(pose)
        if lengths.min() < stroke[0] or lengths.max() > stroke[1]:
            raise SafeStop("leg out of stroke", t)
        last = state["last"]
        if last is not None and t > last[0]:
            v = (pose - last[1]) / (t - last[0])
            if (np.abs(v[:3]).max() > safety.max_linear_speed
                    or np.abs(v[3:]).max() > safety.max_angular_speed):
                raise SafeStop("overspeed", t)
        state["last"] = (t, pose.copy())
    return check


def stroke_of(desc: DeviceDescription) -> tuple[float, float]:
    return (desc.actuator.min_length, desc.actuator.max_length)


def nominal_for(config: RunConfig, desc: DeviceDescription) -> NominalModel:
    from app.model.dynamics import nominal_model

    return nominal_model(desc, config.nominal, model_file=config.nominal_file)


def run(config: RunConfig, desc: DeviceDescription | None = None) -> dict:
    """Run `config`; return its row: factor columns, metrics, outcome, simulated time [s]."""
    from app.control.controllers import make_controller
    from app.control.metrics import onsets_of
    from app.devices.description import DeviceDescription
    from app.devices.simulated import SimulatedDevice
    from app.haptics.tracking import run_tracking

    desc = desc or DeviceDescription.default()
    plant = plant_description(desc, config.payload_pct, config.com_offset_mm)
    geometry = desc.geometry()
    device = SimulatedDevice(plant, seed=config.seed, ft_noise=False,
                             leg_noise_counts=config.leg_noise_counts)
    controller = make_controller(config.controller, gains_of(config), nominal_for(config, desc),
                                 device.period, leg_force_limit=desc.actuator.max_force)
    faults = fault_set(config.faults)
    start = eq38(0.0)[0] if config.start == "on-trajectory" else None
    check = watchdog(device.true_pose, geometry, stroke_of(desc))
    row = config.factor_columns()
    try:
        result = run_tracking(device, controller, geometry, config.duration, faults=faults,
                              disturbance=Disturbance(enabled=config.disturbance),
                              start_pose=start, progress=check, progress_every=CHECK_EVERY_S)
    except SafeStop as stop:
        row.update({k: math.nan for k in METRIC_NAMES})
        row.update(outcome=f"safe-stop: {stop}", simulated_s=stop.t)
        return row
    finally:
        device.close()
    onsets = tuple(t for t in onsets_of(faults) if t < config.duration)
    mae = result.mae()
    row.update({f"mae_{a}": mae[a] for a in AXES})
    row.update({k: float(v) for k, v in result.metrics(onsets).items()})
    row.update(outcome="ok", simulated_s=config.duration)
    return row
