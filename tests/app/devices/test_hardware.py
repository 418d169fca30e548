"""The hardware backend against the emulators: open/check/configure, force -> position,
rates, faults through the haptic loop, and a closed-loop hold of home (short real-time runs)."""

import time

import numpy as np
import pytest
from scipy.linalg import expm

from app.devices.emulated import EmulatedHardwareDevice
from app.devices.factory import (
    add_device_options,
    calibration_warning,
    device_options,
    open_device,
)
from app.devices.hardware import HardwareConfig, HardwareDevice, nominal_calibration
from app.devices.virtual_legs import VirtualLegConfig, VirtualLegs
from app.errors import DeviceError, InputError
from app.haptics.build import HapticConfig, build_loop
from app.haptics.safety import SafetyState
from drivers import ir_protocol as ir
from drivers import mightyzap_model as mz
from drivers.bus_timing import BACK_TO_BACK, CycleSpec, cycle_timing
from drivers.emulators.hardware import EmulatedHardware


@pytest.fixture
def device(desc):
    dev = EmulatedHardwareDevice(desc, seed=1)
    yield dev
    dev.close()


def _steps(dev, n, tau=None):
    for _ in range(n):
        if tau is not None:
            dev.command_leg_forces(tau)
        dev.step()


def _wait(predicate, timeout_s=1.0):
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.005)
    return True


# -- open, check, configure -------------------------------------------------------------
def test_open_checks_both_ports_and_configures_actuators_and_sensor(device):
    emu = device.hardware                          # the emulator process
    assert device.model_name.startswith("RFT80-6A01")
    for i in device.ids:
        assert emu.peek(i, ir.FEEDBACK_RETURN_MODE) == ir.FEEDBACK_LOAD_ONLY
        assert emu.peek(i, ir.GOAL_SPEED) == mz.speed_raw(mz.NO_LOAD_SPEED_MPS)
        assert emu.peek(i, ir.GOAL_CURRENT) == mz.current_for_force_ma(8.0)
    sensor = emu.sensor_state()
    assert sensor["streaming"] and sensor["rate_hz"] == 333
    assert sensor["filter"] == (1, 5)              # first-order low-pass, 100 Hz
    assert _wait(lambda: np.any(emu.sensor_state()["bias"] != 0))  # tared (Set Bias: no reply)


def test_a_missing_actuator_or_a_wrong_sensor_fails_the_open_naming_it(desc):
    with EmulatedHardware.for_device(desc) as hw:
        legs = nominal_calibration(desc, ids=(1, 2, 3, 4, 5, 9))
        with pytest.raises(DeviceError, match="ID 9"):
            HardwareDevice(desc, hw.actuator_port, hw.sensor_port, calibration=legs)
        with pytest.raises(DeviceError, match="RFT80-6A01.*expected RFT40"):
            HardwareDevice(desc, hw.actuator_port, hw.sensor_port,
                           HardwareConfig(sensor_model="RFT40"))


def test_factory_kinds_and_bad_input(desc, tmp_path):
    with pytest.raises(InputError, match="--actuators"):
        open_device("real", desc, ft_port="/dev/null")
    with pytest.raises(InputError, match="--ft"):
        open_device("real", desc, actuators_port="/dev/null")
    with pytest.raises(InputError, match="no such device"):
        open_device("real", desc, actuators_port=str(tmp_path / "none"), ft_port="/dev/null")
    with pytest.raises(InputError, match="device 'robot'"):
        open_device("robot", desc)
    assert calibration_warning("emulated", None) and calibration_warning("sim", None) is None
    import argparse

    parser = argparse.ArgumentParser()
    add_device_options(parser)
    args = parser.parse_args(["--device", "emulated", "--baud", "115200"])
    assert (args.device, args.baud, args.actuators, args.calibration) == \
        ("emulated", 115200, None, None)
    args = parser.parse_args(["--device", "real", "--actuators", "A", "--ft", "F", "--echo",
                              "on", "--read-gap-ms", "2"])
    options = dict(device_options(args))
    assert options["echo"] == "on" and options["read_gap_ms"] == 2.0
    assert options["write_gap_ms"] is None and options["actuators_port"] == "A"
    assert device_options(parser.parse_args([])) == ()
    with pytest.raises(InputError, match="write_gap_ms 2000"):
        open_device("real", desc, actuators_port="A", ft_port="F", write_gap_ms=2000)


# -- force -> goal position ---------------------------------------------------------------
def test_a_constant_force_moves_the_virtual_legs_as_the_mass_damper_model_says(desc, geometry):
    cfg = VirtualLegConfig(damping_n_s_per_m=5.0)
    legs = VirtualLegs(desc, 0.001, cfg)
    l0 = geometry.leg_lengths(geometry.home)
    legs.reset(l0, geometry.home)
    np.testing.assert_allclose(legs.gravity_n, legs.gravity_n[0], rtol=1e-6)  # symmetric
    # tau = tau_g holds still ...
    for _ in range(100):
        legs.step(legs.gravity_n, None, True)
    np.testing.assert_allclose(legs.lengths, l0, atol=1e-12)
    # M_L l'' + b l' = f from rest: l(t) - l0 = f t / b - A^-1 (I - e^-At) f / b, A = b M_L^-1
    f = np.array([0.02, -0.01, 0.0, 0.01, 0.0, -0.02])
    b, t = cfg.damping_n_s_per_m, 0.010
    for _ in range(10):
        legs.step(legs.gravity_n + f, None, True)
    a = b * np.linalg.inv(legs.mass)
    expected = f * t / b - np.linalg.solve(a, (np.eye(6) - expm(-a * t)) @ f) / b
    np.testing.assert_allclose(legs.lengths - l0, expected, rtol=1e-6, atol=1e-12)
    # ... and settles at the terminal velocity f / b (whatever the coupling).
    for _ in range(6000):  # 14 time constants of the heaviest mode (2.1 kg / 5 N s/m)
        legs.step(legs.gravity_n + f, None, True)
    np.testing.assert_allclose(legs.velocities, f / cfg.damping_n_s_per_m, rtol=1e-3, atol=1e-7)
    # Zero force (forces off): the legs sag under the weight.
    legs.reset(l0, geometry.home)
    for _ in range(20):
        legs.step(np.full(6, 5.0), None, False)
    assert np.all(legs.lengths < l0)


def test_the_virtual_legs_are_pulled_toward_the_measured_lengths(desc, geometry):
    legs = VirtualLegs(desc, 0.001, VirtualLegConfig(correction_time_s=0.2))
    l0 = geometry.leg_lengths(geometry.home)
    legs.reset(l0, geometry.home)
    for _ in range(200):  # one time constant, forces holding the weight
        legs.step(legs.gravity_n, l0 + 0.001, True)
    gap = (l0 + 0.001 - legs.lengths)[0]
    assert 0.25e-3 < gap < 0.45e-3   # ~ e^-1 of 1 mm, less the small motion it induces


def test_commanded_forces_go_out_as_goal_positions_and_goal_currents(device, desc):
    device.reset()
    tau = device.legs.gravity_n + 6.0        # net +6 N on every leg: extend
    _steps(device, 40, tau)
    lengths = device.read_leg_lengths()
    assert np.all(lengths > device.geometry.leg_lengths(device.geometry.home) + 1e-4)
    want = [c.counts(x) for c, x in zip(device.calibration, lengths)]
    emu = device.hardware
    current = mz.current_for_force_ma(abs(tau[0]) + device.config.force_margin_n)
    # the bus thread writes positions and currents in separate packets: wait for both
    assert _wait(lambda: all(abs(emu.peek(i, ir.GOAL_POSITION) - w) <= 40
                             and emu.peek(i, ir.GOAL_CURRENT) == current
                             for i, w in zip(device.ids, want)))


# -- rates --------------------------------------------------------------------------------
@pytest.mark.realtime
def test_bus_rate_is_computed_from_baud_and_packets_and_enforced(device):
    expected = cycle_timing(57600, 115200, CycleSpec(write_goal_current=True)).max_rate_hz
    assert device.bus_rate_hz == pytest.approx(expected) == pytest.approx(9.6, abs=0.1)
    device.reset()
    packets0, t0 = device.hardware.bus_commands(), time.perf_counter()
    _steps(device, 600, device.legs.gravity_n)
    wall = time.perf_counter() - t0
    stats = device.stats()
    assert device.time == pytest.approx(0.6)
    assert wall >= 0.599                       # step() keeps the 1 ms wall-clock period
    assert stats.loop_hz > 500
    cycles = (device.hardware.bus_commands() - packets0) / 8  # 2 sync writes + 6 loads
    assert 0.7 * expected * wall <= cycles <= expected * wall + 2
    with pytest.raises(InputError, match="bus rate"):
        HardwareDevice(device.desc, "unused", "unused", HardwareConfig(bus_rate_hz=40.0))


def test_a_faster_bus_or_shorter_gaps_allow_a_faster_cycle(desc):
    spec = CycleSpec(write_goal_current=True, profile=BACK_TO_BACK)
    slow = cycle_timing(57600, 115200, spec).max_rate_hz
    fast = cycle_timing(115200, 115200, spec).max_rate_hz
    assert slow == pytest.approx(29.3, abs=0.1)
    assert fast == pytest.approx(49.8, abs=0.1) and fast > 1.5 * slow
    # The computed rate follows the profile (no port is opened: the rate check comes first).
    with pytest.raises(InputError, match=r"bus rate 20.0 Hz.*\(0, 9.6\]"):
        HardwareDevice(desc, "unused", "unused", HardwareConfig(bus_rate_hz=20.0))
    with pytest.raises(InputError, match=r"bus rate 40.0 Hz.*\(0, 29.3\]"):
        HardwareDevice(desc, "unused", "unused",
                       HardwareConfig(bus_rate_hz=40.0, write_gap_s=0.0, read_gap_s=0.0))
    with pytest.raises(InputError, match="echo 'maybe'"):
        HardwareConfig(echo="maybe")
    with pytest.raises(InputError, match="read_gap -1 ms"):
        HardwareConfig(read_gap_s=-0.001)


def test_a_missed_deadline_streak_faults_then_forces_off(device):
    device.reset()
    for _ in range(25):
        device.command_leg_forces(device.legs.gravity_n)
        device.step()
        time.sleep(0.004)                      # a loop 4 ms late every period
    assert "missed 20 control deadlines" in device.fault
    with pytest.raises(DeviceError, match="deadlines"):
        device.read_leg_lengths()
    emu = device.hardware
    assert _wait(lambda: all(emu.peek(i, ir.FORCE_ON_OFF) == 0 for i in device.ids), 2.0)
    assert device.forced_off_after_fault


# -- faults through the haptic loop --------------------------------------------------------
@pytest.mark.parametrize("port", ["bus", "sensor"])
def test_a_vanished_port_puts_the_loop_in_the_safe_state_with_the_reason(device, desc, port):
    loop = build_loop(device, desc, HapticConfig())
    loop.reset()
    samples = [loop.tick() for _ in range(100)]
    assert samples[-1].safety_state == SafetyState.RUNNING, loop.safety.events
    device.hardware.vanish(port)
    samples = [loop.tick() for _ in range(800)]      # hold 0.5 s, then off
    assert loop.safety.state == SafetyState.OFF
    reason = loop.safety.events[0].reason
    assert ("actuator bus" if port == "bus" else "F/T sensor") in reason
    assert "serial port" in reason or "no frame" in reason
    assert samples[-1].safety_state == SafetyState.OFF and not np.any(samples[-1].tau_command)


# -- closed loop ----------------------------------------------------------------------------
def test_closed_loop_hold_of_home_through_the_full_stack(device, desc):
    loop = build_loop(device, desc, HapticConfig())
    loop.reset()
    samples = [loop.tick() for _ in range(1500)]
    assert loop.safety.state == SafetyState.RUNNING, loop.safety.events
    offsets = np.array([s.handle_offset for s in samples])
    assert np.max(np.abs(offsets[:, :3])) < 0.5e-3     # the loop sees the handle at home
    true_offset = device.true_pose() - loop.geometry.home
    assert np.max(np.abs(true_offset[:3])) < 1e-3      # and the emulated platform is there
    assert np.max(np.abs(true_offset[3:])) < 0.01
    assert device.stats().loop_hz > 500


# -- the emulator process -------------------------------------------------------------------
def _gone(pid):
    import os

    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


def test_the_emulators_run_in_their_own_process_and_close_stops_it(desc):
    device = EmulatedHardwareDevice(desc, seed=1)
    pid = device.hardware.pid
    import os

    assert pid != os.getpid() and device.hardware.alive
    device.reset()
    device.apply_handle_wrench(np.array([0.0, 0.0, -5.0, 0, 0, 0]))  # side channel: a hand
    _steps(device, 200, device.legs.gravity_n)
    assert device.true_pose()[2] < device.geometry.home[2]            # pushed down
    device.close()
    assert _wait(lambda: _gone(pid), 3.0)


def test_a_dead_emulator_process_is_a_device_fault_and_a_failed_open_leaves_no_process(desc):
    device = EmulatedHardwareDevice(desc, seed=1)
    try:
        device.reset()
        device.hardware._process.kill()
        with pytest.raises(DeviceError):
            for _ in range(300):
                device.read_leg_lengths()
                device.read_wrench()
                device.step()
    finally:
        device.close()
    from drivers.emulators import process

    before = set(process.mp.active_children())
    with pytest.raises(DeviceError, match="RFT80-6A01.*expected RFT40"):
        EmulatedHardwareDevice(desc, config=HardwareConfig(sensor_model="RFT40"))
    assert not set(process.mp.active_children()) - before
