"""Build a `SessionEngine` from a validated `Scenario`."""

from __future__ import annotations

from app.devices.description import DeviceDescription
from app.devices.factory import open_device
from app.devices.haptic_device import HapticDevice
from app.session.engine import SessionEngine
from app.session.operators import ReplayOperator
from app.session.scenario import (
    DeviceChoice,
    PilotChoice,
    ProfileChoice,
    ReplayChoice,
    Scenario,
)
from app.teleop.mapping import HandleMapping
from app.teleop.pilot import Pilot
from app.teleop.pilot_operator import PilotOperator
from drivers.bus_defaults import ACTUATOR_BAUD
from sim.world import WorldSpec
from sim.world_file import load_world


def description_of(scenario: Scenario) -> DeviceDescription:
    file, payload = scenario.device.file, scenario.device.payload
    desc = DeviceDescription.from_file(file) if file else DeviceDescription.default()
    return desc.with_payload(payload) if payload else desc


def open_scenario_device(scenario: Scenario, desc: DeviceDescription) -> HapticDevice:
    d = scenario.device
    if d.backend == "sim" and d.leg_noise_counts:
        from app.devices.simulated import SimulatedDevice

        return SimulatedDevice(desc, seed=_seed(scenario), leg_noise_counts=d.leg_noise_counts)
    return open_device(d.backend, desc, seed=_seed(scenario), period=d.period,
                       actuators_port=d.actuators,
                       ft_port=d.ft, baud=d.baud or ACTUATOR_BAUD, calibration=d.calibration,
                       **_bus_settings(d))


def _bus_settings(d: DeviceChoice) -> dict:
    """open_device's bus keywords of a hardware device choice (none for the simulation)."""
    if d.backend == "sim":
        return {}
    return {"echo": d.echo, **dict(d.bus_gaps_ms)}


def _seed(scenario: Scenario) -> int:
    return scenario.seed if scenario.device.seed is None else scenario.device.seed


def make_operator(scenario: Scenario, world: WorldSpec, mapping: HandleMapping,
                  admittance_k: float):
    """The scenario's scripted operator; None for a live hand (`NoOperator`).
    admittance_k: the admittance stiffness [N/m] the pilot pushes against."""
    op = scenario.operator
    if isinstance(op, PilotChoice):
        return PilotOperator(Pilot(world, op.config, mapping), admittance_stiffness=admittance_k)
    if isinstance(op, ProfileChoice):
        from app.haptics.operators import ForceProfile

        return ForceProfile(op.wrench)
    if isinstance(op, ReplayChoice):
        return ReplayOperator.load(op.session)
    return None


def build_engine(scenario: Scenario, device: HapticDevice | None = None) -> SessionEngine:
    """The session a scenario describes (opening its device unless one is given)."""
    desc = description_of(scenario)
    world = load_world(scenario.world)
    owned = device is None
    device = device or open_scenario_device(scenario, desc)
    try:
        operator = make_operator(scenario, world, scenario.mapping,
                                 scenario.haptic.admittance.stiffness[0])
        engine = SessionEngine(device, desc, world, scenario.haptic, scenario.mapping,
                               scenario.feedback, operator, seed=scenario.seed,
                               feedback_gain=scenario.feedback_gain)
    except BaseException:
        if owned:  # ours to release: ports, emulator processes
            device.close()
        raise
    engine.gains_preset = scenario.gains_preset
    return engine
