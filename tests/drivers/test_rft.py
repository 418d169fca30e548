"""The RFT driver against the RFT80 emulator on a pty: every command round trip, streaming
with a corrupt frame skipped and counted, no reads for unanswered commands, and faults."""

from __future__ import annotations

import numpy as np
import pytest

from drivers.errors import (
    DeviceRejected,
    DriverInputError,
    DriverPortError,
    DriverStateError,
    DriverTimeout,
)
from drivers.rft import BaudSetting, RftSensor

WRENCH = np.array([10.0, -5.0, 100.0, 0.5, -0.25, 0.0])


@pytest.fixture
def sensor(rft_emulator, plant):
    plant.inner.wrench = WRENCH.copy()
    sensor = RftSensor(rft_emulator.path, timeout_s=0.1, retries=1)
    yield sensor
    sensor.close()


def test_identity(sensor):
    assert sensor.read_model_name() == "RFT80-6A01"
    assert sensor.read_serial_number() == "EMU0000000001"
    assert sensor.read_firmware_version() == "V1.8"


def test_settings_round_trip(sensor):
    assert sensor.read_baud() == BaudSetting(115200, 115200)
    sensor.set_baud(921600)
    assert sensor.read_baud() == BaudSetting(115200, 921600)  # after a reboot
    assert sensor.read_filter() is None
    sensor.set_filter(100)
    assert sensor.read_filter() == 100
    sensor.set_filter(None)
    assert sensor.read_filter() is None
    assert sensor.read_output_rate() == 200
    sensor.set_output_rate(333)
    assert sensor.read_output_rate() == 333


def test_a_rate_the_baud_cannot_carry_is_rejected(sensor):
    with pytest.raises(DeviceRejected, match="set output rate failed: parameter out of range"):
        sensor.set_output_rate(1000)  # needs 921600 bps
    with pytest.raises(DriverInputError, match="123 Hz"):
        sensor.set_output_rate(123)


def test_read_once_decodes_with_the_rft80_dividers(sensor):
    sample = sensor.read_once()
    np.testing.assert_allclose(sample.wrench, WRENCH)
    assert sample.raw == (500, -250, 5000, 500, -250, 0)
    assert not any(sample.overload)


def test_streaming_bias_and_stop(sensor, rft_emulator, plant):
    sensor.start_streaming()
    np.testing.assert_allclose(sensor.next_sample(0.5).wrench, WRENCH)
    with pytest.raises(DriverStateError, match="while streaming"):
        sensor.read_model_name()
    reads = sensor.port.reads
    sensor.set_bias(True)
    assert sensor.port.reads == reads  # Set Bias is never answered
    for _ in range(3):
        sample = sensor.next_sample(0.5)
    np.testing.assert_allclose(sample.wrench, 0.0, atol=1e-9)
    sensor.stop_streaming()
    assert sensor.port.reads == reads + 3
    # Frames still in flight after Stop are skipped by the next command.
    np.testing.assert_allclose(sensor.read_once().wrench, 0.0, atol=1e-9)
    assert rft_emulator.streaming is False


def test_latest_returns_the_newest_frame(sensor, plant):
    sensor.start_streaming()
    sensor.next_sample(0.5)
    plant.inner.wrench = np.array([1.0, 2.0, 3.0, 0.0, 0.0, 0.0])
    for _ in range(50):
        sample = sensor.latest(0.5)
        if sample.wrench[0] == 1.0:
            break
    np.testing.assert_allclose(sample.wrench[:3], [1.0, 2.0, 3.0])


def test_a_corrupt_stream_frame_is_skipped_and_counted(sensor, rft_emulator):
    sensor.start_streaming()
    sensor.next_sample(0.5)
    rft_emulator.faults.corrupt_next(1)
    samples = []
    while len(samples) < 3:
        samples.append(sensor.next_sample(0.5))
    assert sensor.bad_frames == 1
    assert rft_emulator.faults.corrupted == 1
    for sample in samples:
        np.testing.assert_allclose(sample.wrench, WRENCH)


def test_overload_flags_and_counts(sensor, plant):
    plant.inner.wrench = np.array([0.0, 0.0, 600.0, 0.0, 0.0, -30.0])  # > 120 % of 400 N, 20 N m
    sample = sensor.read_once()
    assert sample.overload == (False, False, True, False, False, True)
    plant.inner.wrench = np.zeros(6)
    sensor.read_once()
    assert sensor.read_overload_count() == (0, 0, 1, 0, 0, 1)


def test_dropped_reply_times_out_naming_the_command(sensor, rft_emulator):
    rft_emulator.faults.drop_next(2)
    with pytest.raises(DriverTimeout, match=r"read model name: no reply.*2 attempts"):
        sensor.read_model_name()


def test_no_frames_times_out(sensor):
    with pytest.raises(DriverTimeout, match="no F/T frame"):
        sensor.next_sample(0.05)


def test_vanished_port_raises_a_port_error(sensor, rft_emulator):
    sensor.start_streaming()
    sensor.next_sample(0.5)
    rft_emulator.vanish()
    with pytest.raises(DriverPortError, match=sensor.port.path):
        for _ in range(100):
            sensor.latest(0.05)


def test_bad_dividers_and_port_are_bad_input():
    with pytest.raises(DriverInputError, match="/dev/nope"):
        RftSensor("/dev/nope")
    with pytest.raises(DriverInputError, match="DT 0"):
        RftSensor("/dev/nope", torque_divider=0)
