"""The hardware backend's start on real-bus conditions: an echoing adapter detected at
open, and a reset that returns only once every actuator and the sensor have reported
(a silent one is named). In-process emulators on a servo plant: no MuJoCo, no wall-clock
assertions."""

from __future__ import annotations

import time

import pytest

from app.devices.hardware import HardwareConfig, HardwareDevice
from app.errors import DeviceError
from drivers.emulators.hardware import EmulatedHardware
from drivers.emulators.plant import ServoPlant

# A lenient emulator needs no gaps; a generous reply timeout keeps a loaded machine from
# turning a late reply into a fault (only the tests' deliberate drops wait it out).
FAST = dict(write_gap_s=0.0, read_gap_s=0.0, bus_timeout_s=0.3)


def emulated(desc, echo):
    act = desc.actuator
    plant = ServoPlant(6, act.min_length, act.max_length, tau_s=0.005)
    return EmulatedHardware(plant, echo=echo, clock_period_s=0.002)


@pytest.fixture(params=[False, True], ids=["plain", "echo"])
def any_hw(request, desc):
    with emulated(desc, request.param) as hw:
        yield hw


@pytest.fixture
def hw(desc):
    with emulated(desc, False) as hw:
        yield hw


def open_device(desc, hw, **config):
    return HardwareDevice(desc, hw.actuator_port, hw.sensor_port,
                          HardwareConfig(**{**FAST, **config}))


def test_auto_echo_detects_the_adapter_and_the_device_runs(desc, any_hw):
    hw = any_hw
    device = open_device(desc, hw)
    try:
        assert device.bus.echo_on is hw.bus.echo
        device.reset()
        for _ in range(20):
            device.read_leg_lengths()
            device.read_wrench()
            device.command_leg_forces(device.legs.gravity_n)
            device.step()
        assert device.fault is None
    finally:
        device.close()


def test_reset_returns_with_fresh_data_from_every_actuator_and_the_sensor(desc, hw):
    device = open_device(desc, hw)
    try:
        before = time.monotonic()
        device.reset()
        # Every ID reported after the reset began (the open's reads are older).
        assert sorted(device._reported) == device.ids
        assert min(device._reported.values()) > before
        reading = device.read_wrench()      # fresh: no stale-frame timeout at t = 0
        assert reading.wrench_sensor.shape == (6,) and device.fault is None
    finally:
        device.close()


def test_a_silent_sensor_at_reset_is_named(desc, hw):
    device = open_device(desc, hw, first_data_timeout_s=0.3)
    try:
        hw.sensor.faults.drop_next(100000)  # the sensor stops talking
        with pytest.raises(DeviceError, match=r"no data within 0.3 s .*F/T sensor on /dev/"):
            device.reset()
    finally:
        device.close()


def test_a_silent_actuator_at_reset_is_named(desc, hw):
    device = open_device(desc, hw, reset_timeout_s=1.5)
    try:
        hw.bus.faults.drop_next(100000, device_id=4)
        with pytest.raises(DeviceError, match=r"within 1.5 s: MightyZap ID 4 on /dev/.*did not "
                                              "answer"):
            device.reset()
        assert device.fault is None  # before the reset armed it, a silent ID is no fault
    finally:
        device.close()


def test_a_reply_lost_before_the_reset_completes_is_asked_again_not_a_fault(desc, hw):
    device = open_device(desc, hw, bus_retries=0)
    try:
        hw.bus.faults.drop_next(3, device_id=2)  # late replies while the reset waits
        device.reset()
        assert device.fault is None and hw.bus.faults.dropped == 3
        hw.bus.faults.drop_next(1, device_id=2)  # armed now: one lost reply is tolerated
        time.sleep(0.5)
        assert device.fault is None and hw.bus.faults.dropped == 4
        hw.bus.faults.drop_next(100000, device_id=2)  # silent for actuator_timeout_s: fault
        for _ in range(400):
            if device.fault:
                break
            time.sleep(0.005)
        assert "MightyZap ID 2" in device.fault and "no position for" in device.fault
    finally:
        device.close()
