import time

import numpy as np
import pytest

from app.control.faults import FAULT_PRESETS
from app.devices.ideal import IdealDevice
from app.devices.simulated import SimulatedDevice
from app.haptics.build import HapticConfig, build_loop
from app.haptics.operators import HandConfig, VirtualHand
from app.haptics.safety import SafetyState
from app.haptics.signals import Channels, Constant, Step

RUNNING, HOLDING, OFF = SafetyState.RUNNING, SafetyState.HOLDING, SafetyState.OFF

HAND = HandConfig()
TARGET = Channels((Step(0.010, 0.5),) + (Constant(),) * 5)  # +10 mm in x from 0.5 s


def run_hand(desc, controller, seconds=13.0, seed=0):
    device = SimulatedDevice(desc, seed=seed)
    config = HapticConfig(controller=controller, faults=FAULT_PRESETS["haptic"])
    loop = build_loop(device, desc, config,
                      operator=VirtualHand(TARGET, HAND))
    loop.reset()
    samples = [loop.tick() for _ in range(int(seconds / loop.dt))]
    return loop, samples


@pytest.fixture(scope="module")
def proposed(desc):
    return run_hand(desc, "proposed")


@pytest.fixture(scope="module")
def nftsmc(desc):
    return run_hand(desc, "nftsmc")


def window(samples, t0, t1):
    return [s for s in samples if t0 <= s.t < t1]


def test_handle_settles_at_the_static_equilibrium_of_hand_and_admittance(proposed):
    loop, samples = proposed
    k = loop.admittance.config.stiffness[0]
    expected = HAND.equilibrium_fraction(k) * 0.010
    x = np.mean([s.handle_offset[0] for s in window(samples, 8.0, 10.0)])
    assert x == pytest.approx(expected, abs=0.15e-3)


def test_proposed_tracks_the_admittance_reference_within_half_a_millimetre_under_faults(proposed):
    loop, samples = proposed
    assert loop.safety.state == RUNNING, loop.safety.events
    after = window(samples, 10.0, 13.0)
    assert any(s.faults.faulty_legs for s in after)
    err = np.max([np.abs(s.tracking_error[:3]) for s in after], axis=0)
    assert np.all(err < 0.5e-3), err


def test_nftsmc_tracks_measurably_worse_after_the_fault(proposed, nftsmc):
    _, good = proposed
    loop, bad = nftsmc
    def mae(samples):
        return np.mean([np.abs(s.tracking_error[:2]) for s in window(samples, 10.0, 13.0)
                        if s.safety_state == RUNNING] or [np.inf])
    # NFTSMC either rides out the faults with a larger error or trips the safety.
    assert mae(bad) > 3 * mae(good) or loop.safety.state != RUNNING


def test_same_seed_same_run(desc):
    _, a = run_hand(desc, "proposed", seconds=1.0, seed=7)
    _, b = run_hand(desc, "proposed", seconds=1.0, seed=7)
    np.testing.assert_array_equal(a[-1].pose, b[-1].pose)
    np.testing.assert_array_equal(a[-1].wrench_sensor, b[-1].wrench_sensor)


class Corrupting(IdealDevice):
    """Ideal device whose readings go bad from `t_bad` [s] of device time."""

    def __init__(self, desc, mode, t_bad=0.45):
        super().__init__(desc)
        self.mode, self.t_bad = mode, t_bad

    def read_leg_lengths(self):
        lengths = super().read_leg_lengths()
        if self.time >= self.t_bad:
            if self.mode == "fk":  # inside the stroke, but no pose has these lengths
                lo, hi = self.desc.actuator.min_length + 1e-3, self.desc.actuator.max_length - 1e-3
                lengths = np.array([lo, lo, lo, hi, lo, hi])
            elif self.mode == "workspace":
                lengths = np.full(6, self.desc.actuator.max_length + 0.002)
        return lengths

    def read_wrench(self):
        reading = super().read_wrench()
        if self.mode == "nan" and self.time >= self.t_bad:
            reading.wrench_sensor[2] = np.nan
        return reading


@pytest.mark.parametrize("mode, reason", [
    ("fk", "forward kinematics did not converge"),
    ("nan", "non-finite leg length or F/T reading"),
    ("workspace", "platform left the workspace: leg 1 would be"),
])
def test_each_safety_trigger_holds_then_turns_forces_off(desc, mode, reason):
    device = Corrupting(desc, mode)
    loop = build_loop(device, desc, HapticConfig())
    loop.reset()
    states = []
    for _ in range(1000):
        sample = loop.tick()
        states.append(sample.safety_state)
    assert reason in loop.safety.events[0].reason
    assert HOLDING in states and states[-1] == OFF
    assert np.all(sample.tau_applied == 0)
    assert loop.safety.events[-1].reason == "hold time over: forces off"


def test_paced_run_keeps_to_the_clock(desc):
    """Paced, tick k never starts before k periods of wall time (bounds from below, which a
    busy machine cannot break); unpaced, the same 200 ticks of the ideal device take a few
    ms, so the test tells the two apart."""
    loop = build_loop(IdealDevice(desc), desc, HapticConfig())
    loop.reset()
    stamps: list[float] = []
    t0 = time.perf_counter()
    loop.run(0.2, pace=True, on_sample=lambda s: stamps.append(time.perf_counter() - t0))
    elapsed = time.perf_counter() - t0
    assert loop.ticks == len(stamps) == 200
    assert elapsed >= 0.2
    k = np.arange(200)
    assert np.all(np.array(stamps) >= k * loop.dt)
    loop.reset()
    t0 = time.perf_counter()
    loop.run(0.2)
    assert time.perf_counter() - t0 < elapsed    # unpaced it does not wait
