"""The contract every `HapticDevice` backend keeps. Later backends join BACKENDS."""

import numpy as np
import pytest

from app.devices.haptic_device import HapticDevice, WrenchReading
from app.devices.ideal import IdealDevice
from app.devices.simulated import SimulatedDevice


def _simulated(desc):
    return SimulatedDevice(desc, seed=3)


def _ideal(desc):
    return IdealDevice(desc)


def _emulated_hardware(desc):
    """The hardware backend (real drivers, 1 ms wall-clock steps) against the pty emulators."""
    from app.devices.emulated import EmulatedHardwareDevice

    return EmulatedHardwareDevice(desc, seed=3)


def _emulated_hardware_echo(desc):
    """The same behind an echoing RS-485 adapter, the driver reading back each request."""
    from app.devices.emulated import EmulatedHardwareDevice
    from app.devices.hardware_config import HardwareConfig

    return EmulatedHardwareDevice(desc, seed=3, config=HardwareConfig(echo="on"))


BACKENDS = {"mujoco": _simulated, "ideal-mock": _ideal, "emulated-hardware": _emulated_hardware,
            "emulated-hardware-echo": _emulated_hardware_echo}


@pytest.fixture(params=sorted(BACKENDS))
def device(request, desc) -> HapticDevice:
    dev = BACKENDS[request.param](desc)
    yield dev
    dev.close()


def test_reset_rests_at_home_with_a_consistent_reading(device, geometry, desc):
    device.reset()
    assert device.time == 0.0
    lengths = device.read_leg_lengths()
    assert lengths.shape == (6,)
    step = desc.actuator.stroke / (desc.actuator.position_counts - 1)
    np.testing.assert_allclose(lengths, geometry.leg_lengths(geometry.home), atol=step)
    reading = device.read_wrench()
    assert isinstance(reading, WrenchReading) and reading.wrench_sensor.shape == (6,)
    assert len(reading.overload) == 6 and not reading.any_overload


def test_reset_to_another_reachable_pose(device, geometry):
    pose = geometry.home + np.array([0.01, -0.005, 0.008, 0.03, -0.02, 0.05])
    device.reset(pose)
    # one encoder count (22 um) is up to ~0.3 mrad of tilt
    np.testing.assert_allclose(geometry.forward(device.read_leg_lengths()), pose, atol=1e-3)


def test_step_advances_time_by_one_period(device):
    device.reset()
    assert 0 < device.period <= 0.01
    for _ in range(5):
        device.command_leg_forces(np.full(6, 1.0))
        device.step()
    assert device.time == pytest.approx(5 * device.period)


def test_extending_legs_lift_the_platform(device, geometry):
    """+ leg force extends: equal large forces raise the platform."""
    device.reset()
    z0 = geometry.forward(device.read_leg_lengths())[2]
    for _ in range(15):
        device.command_leg_forces(np.full(6, 4.0))
        device.step()
    assert geometry.forward(device.read_leg_lengths())[2] > z0 + 1e-4


def test_forces_off_lets_gravity_act(device, geometry):
    device.reset()
    z0 = geometry.forward(device.read_leg_lengths())[2]
    device.command_leg_forces(np.full(6, 12.0))
    device.forces_off()
    for _ in range(30):
        device.step()
    assert geometry.forward(device.read_leg_lengths())[2] < z0 - 1e-4


def test_virtual_hand_push_reads_on_the_sensor(device):
    if not device.supports_virtual_hand:
        pytest.skip("a real hand pushes this device's handle")
    device.reset()
    # A streaming sensor's reading is up to `sensor_latency_s` old: wait that much longer.
    n = 3 + int(np.ceil(getattr(device, "sensor_latency_s", 0.0) / device.period))
    for _ in range(n):
        device.step()
    before = device.read_wrench().wrench_sensor.copy()
    device.apply_handle_wrench(np.array([2.0, 0, 0, 0, 0, 0]))
    for _ in range(n):
        device.step()
    after = device.read_wrench().wrench_sensor
    assert after[0] - before[0] > 1.0  # +x push reads +fx at home (sensor frame = base frame)
