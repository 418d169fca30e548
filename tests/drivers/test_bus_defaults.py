"""The bus defaults are the devices' factory settings, and every driver and emulator starts
from them (drivers/bus_defaults.py, docs/hardware.md)."""

from __future__ import annotations

import inspect

from drivers import bus_defaults as bd
from drivers.emulators.hardware import EmulatedHardware
from drivers.emulators.mightyzap_bus import MightyZapBusEmulator
from drivers.emulators.process import EmulatorProcess
from drivers.emulators.rft80 import Rft80Emulator
from drivers.mightyzap import MightyZapBus
from drivers.rft import RftSensor
from drivers.rft_protocol import MAX_RATE_FOR_BAUD


def _default(fn, name: str):
    return inspect.signature(fn).parameters[name].default


def test_the_defaults_are_the_factory_settings():
    assert bd.ACTUATOR_BAUD == 57600 and bd.SENSOR_BAUD == 115200
    assert bd.ACTUATOR_IDS == (1, 2, 3, 4, 5, 6)
    lo, hi = (int(x) for x in bd.ACTUATOR_IDS_TEXT.split("-"))
    assert tuple(range(lo, hi + 1)) == bd.ACTUATOR_IDS
    assert MAX_RATE_FOR_BAUD[bd.SENSOR_BAUD] == 333


def test_drivers_and_emulators_start_from_them():
    assert _default(MightyZapBus, "baud") == bd.ACTUATOR_BAUD
    assert _default(MightyZapBus, "timeout_s") == bd.ACTUATOR_TIMEOUT_S
    assert _default(RftSensor, "baud") == bd.SENSOR_BAUD
    assert _default(RftSensor, "timeout_s") == bd.SENSOR_TIMEOUT_S
    assert _default(MightyZapBusEmulator, "baud") == bd.ACTUATOR_BAUD
    assert _default(MightyZapBusEmulator, "ids") == bd.ACTUATOR_IDS
    assert _default(Rft80Emulator, "baud") == bd.SENSOR_BAUD
    for emulators in (EmulatedHardware, EmulatorProcess):
        assert _default(emulators, "ids") == bd.ACTUATOR_IDS
        assert _default(emulators, "bus_baud") == bd.ACTUATOR_BAUD
        assert _default(emulators, "sensor_baud") == bd.SENSOR_BAUD
