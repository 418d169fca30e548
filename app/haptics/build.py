"""Assemble a `HapticLoop` from a device and a validated configuration.

One place where controller, gains, nominal model, faults, admittance and safety
meet, so the CLI, the reproductions, the session engine and the UI build the
same loop.

The nominal model (`app.model.dynamics.nominal_model`): by default "identified",
the whole mechanism (legs, sensor and handle included) linearized at home from
the device description. The lighter models leave the observers a plant 2-4x
heavier than they assume; with the `haptic` faults taking up to half of three
legs' force on top, the roll/pitch loops of Proposed FTC then oscillate and
trip the safety (with "platform" always, with "rigid-top" under a strong hand).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from app.control.controllers import Controller, make_controller
from app.control.faults import NO_FAULTS, Disturbance, FaultSet
from app.control.gains import GAIN_PRESETS, Gains
from app.devices.description import DeviceDescription
from app.devices.haptic_device import HapticDevice
from app.haptics.admittance import Admittance, AdmittanceConfig
from app.haptics.loop import HapticLoop
from app.haptics.operators import Operator
from app.haptics.safety import SafetyConfig, SafetySupervisor
from app.model.dynamics import NOMINAL_MODELS, nominal_model
from app.model.wrench import HandleWrench


@dataclass(frozen=True)
class HapticConfig:
    controller: str = "proposed"
    gains: Gains = field(default_factory=lambda: GAIN_PRESETS["simulation"])
    faults: FaultSet = NO_FAULTS
    disturbance: bool = False
    nominal: str = "identified"
    nominal_file: str | None = None   # the model file of nominal = "estimated"
    admittance: AdmittanceConfig = AdmittanceConfig()
    safety: SafetyConfig = SafetyConfig()

    def __post_init__(self) -> None:
        if self.nominal not in NOMINAL_MODELS:
            raise ValueError(f"nominal model {self.nominal!r}; expected one of {NOMINAL_MODELS}")


def build_controller(desc: DeviceDescription, config: HapticConfig,
                     period: float) -> Controller:
    return make_controller(config.controller, config.gains,
                           nominal_model(desc, config.nominal, model_file=config.nominal_file),
                           period,
                           min(desc.actuator.max_force, config.safety.max_leg_force))


def build_loop(device: HapticDevice, desc: DeviceDescription, config: HapticConfig,
               operator: Operator | None = None) -> HapticLoop:
    geometry = desc.geometry()
    return HapticLoop(
        device, geometry, build_controller(desc, config, device.period),
        Admittance(config.admittance, geometry, device.period),
        HandleWrench.from_description(desc), faults=config.faults,
        disturbance=Disturbance(enabled=config.disturbance), operator=operator,
        safety=SafetySupervisor(config.safety))
