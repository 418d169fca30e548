"""The hardware `HapticDevice`: six MightyZap 12Lf-17F-90 on RS-485 and an RFT80-6A01.

Open: both ports, every actuator ID pinged (an overload or voltage error
fails the open), the sensor's model name read and checked. Configure:
feedback return mode 1 (echo + load; written only if different, it is
EEPROM), goal speed, goal current, sensor output rate and low-pass filter,
streaming on, tare (sensor bias). Counts <-> leg length per actuator from a
`LegCalibration` each (`app.devices.hardware_calibration.read_calibration`; default the
nominal linear map over the description's stroke).

Force -> position. The MightyZap is a current-limited position servo, not a
force source, so the controllers' leg forces drive virtual legs
(`app.devices.virtual_legs`):

    M_L l'' + b l' = tau - tau_g,   M_L = J^-T M_o J^-1, tau_g = J^-T G_o (at the reset pose)

integrated exactly at the 1 ms control period (the controllers' gains are
for 1 kHz) and pulled toward the latest measured lengths with time constant
t_c (0.2 s; 0.02 s while forces are off). `read_leg_lengths` returns the
virtual lengths; the virtual lengths, in counts, are the goal positions; the
goal current is the smallest whose stall force reaches |tau| + 20 N (at
least 8 N): the servo cannot push much harder than the controller asked, yet
follows the virtual legs against a hand (with a 5 N margin the scripted pilot
outran it and the platform-speed check tripped).
Parameters: `HardwareConfig` and `VirtualLegConfig`.

Rates. The control loop runs at 1 kHz on the wall clock: `step` sleeps to
the next 1 ms deadline. The bus runs in its own thread, one cycle = sync
write of the six goal positions and of the six goal currents, then six
present-position loads, at `bus_rate_hz`, computed from the baud rate, the
packet sizes and the bus profile's gaps by `drivers.bus_timing` (162 bytes, 6
exchanges, 2 write and 6 read gaps a cycle: with the manual's 5/10 ms gaps
104 ms, 9.6 Hz at 57600 bps; back to back 34 ms, 29 Hz) and never exceeded; it
converts the latest goal lengths and forces to counts and currents itself, once
a cycle, so the 1 ms `step` does not. A reply is awaited for the exchange's wire
time, the turnaround and a scheduling margin (`bus_timing.reply_timeout_s`:
34 ms at 57600 bps); the thread runs at nice -10 where allowed. The F/T sensor
streams on its own UART (333 Hz at 115200 bps), read without waiting by `read_wrench`.

Start. `reset` returns only once every actuator and the sensor have reported
after the reset pose was reached (within `first_data_timeout_s`, else a
`DeviceError` naming what is silent), so the loop's safety checks never see
the stale data of before the reset. Until then a read that times out is not
a fault, only a missing report (a reply late under load is asked for again).

Safety. Any driver error (but a lost position reply: an actuator is faulted
only once silent for `actuator_timeout_s`), a sensor silent for
`sensor_timeout_s`, or
`max_late_streak` consecutive periods each overrunning by more than
`late_tolerance_s` is a fault: the bus stops sending goals (the servos hold
their last goal; later leg forces are ignored) for `hold_s` or until
`forces_off`, then broadcasts force off. The reads raise `DeviceError` with
the reason from then on, so the haptic loop's supervisor trips (its hold,
then its forces-off call), and the process lives on. A loop that stops
calling `step` for `watchdog_s` gets its forces turned off (the next command
turns them on again). A vanished bus cannot be told anything: the real servos
then hold their last goal until their power is cut.
"""

from __future__ import annotations

import contextlib
import os
import threading
import time
from collections.abc import Sequence

import numpy as np

from app.devices.description import DeviceDescription
from app.devices.haptic_device import HapticDevice, WrenchReading
from app.devices.hardware_config import HardwareConfig, HardwareStats, nominal_calibration
from app.devices.virtual_legs import VirtualLegs
from app.errors import DeviceError, InputError
from drivers import ir_protocol as ir
from drivers import mightyzap_model as mz
from drivers.bus_timing import (
    CycleSpec,
    CycleTiming,
    cycle_timing,
    load_exchange_bytes,
    reply_timeout_s,
)
from drivers.calibration import LegCalibration
from drivers.errors import DriverChecksumError, DriverError, DriverInputError, DriverTimeout
from drivers.mightyzap import MightyZapBus
from drivers.rft import RftSensor

PERIOD_S = 0.001
OPEN_TIMEOUT_S = 0.3   # reply timeout while opening and configuring [s]
BUS_THREAD_NICE = -10  # the bus thread's priority, where allowed (it waits for replies)


class HardwareDevice(HapticDevice):
    """The real device on `actuators_port` and `ft_port`; open, checked and configured here."""

    bus: MightyZapBus     # both open once the constructor returns
    sensor: RftSensor

    def __init__(self, desc: DeviceDescription, actuators_port: str, ft_port: str,
                 config: HardwareConfig | None = None,
                 calibration: Sequence[LegCalibration] | None = None) -> None:
        config = config or HardwareConfig()
        self.desc, self.config = desc, config
        self.period = PERIOD_S
        self.calibration = tuple(calibration or nominal_calibration(desc))
        if len(self.calibration) != 6:
            raise InputError(f"calibration has {len(self.calibration)} actuators; need 6")
        self.ids = [c.device_id for c in self.calibration]
        self.timing: CycleTiming = cycle_timing(
            config.bus_baud, config.sensor_baud,
            CycleSpec(write_goal_current=True, profile=config.profile))
        if config.bus_rate_hz is not None and not 0 < config.bus_rate_hz <= self.max_bus_rate_hz:
            raise InputError(f"bus rate {config.bus_rate_hz} Hz: must be in (0, "
                             f"{self.max_bus_rate_hz:.1f}] at {config.bus_baud} bps")
        self.geometry = desc.geometry()
        self.legs = VirtualLegs(desc, self.period, config.legs)
        self._lock = threading.Lock()        # state shared with the bus thread
        self._stop = threading.Event()
        self._off_now = threading.Event()    # cuts a fault's hold short
        self._fault: str | None = None
        self._tau = np.zeros(6)
        self._enabled = False
        self._off_pending = False
        # Goals as lengths [m] and stall forces [N]; the bus thread converts them to counts
        # and currents once per bus cycle (~29 Hz), not in every 1 ms period.
        self._goal_lengths: np.ndarray | None = None
        self._goal_force = np.full(6, config.min_force_n)
        self._measured: np.ndarray | None = None
        self._measured_counts: list[int] | None = None
        self._reported: dict[int, float] = {}  # ID -> monotonic time of its last position
        self._armed = True  # bus errors are faults (not while a reset waits for first data)
        self._bus_cycles = 0
        self._last_step = time.monotonic()
        self._ticks = 0
        self.missed_deadlines = 0
        self._late_streak = 0
        self._t0 = self._deadline = time.perf_counter()
        self._last_frame_t = time.monotonic()
        self._empty_polls = 0  # reads without a frame since the last one
        self._wrench = WrenchReading(np.zeros(6))
        self.forced_off_after_fault = False
        self._opened: list[MightyZapBus | RftSensor] = []  # closed by a failed open, close()
        try:
            self._open(actuators_port, ft_port)
        except DriverInputError as exc:
            self._close_ports()
            raise InputError(str(exc)) from None
        except DriverError as exc:
            self._close_ports()
            raise DeviceError(f"hardware check failed: {exc}") from None
        self._thread = threading.Thread(target=self._run_bus, name="mightyzap-bus", daemon=True)
        self._thread.start()

    # -- open, check, configure -------------------------------------------------------
    def _open(self, actuators_port: str, ft_port: str) -> None:
        cfg = self.config
        # The open is not real-time: generous timeouts (a late reply is no fault here),
        # the computed real-time one from the end of the open on.
        self.bus = MightyZapBus(actuators_port, cfg.bus_baud,
                                timeout_s=max(self.bus_timeout_s, OPEN_TIMEOUT_S),
                                retries=max(cfg.bus_retries, 2), echo=cfg.echo,
                                profile=cfg.profile)
        self._opened.append(self.bus)
        self.sensor = RftSensor(ft_port, cfg.sensor_baud, timeout_s=OPEN_TIMEOUT_S)
        self._opened.append(self.sensor)
        for device_id in self.ids:
            status = self.bus.ping(device_id)
            if status.overload or status.voltage_error:
                what = "overload shutdown" if status.overload else "input voltage out of range"
                raise DeviceError(f"MightyZap ID {device_id} on {actuators_port}: {what} "
                                  f"(error byte 0x{status.error:02X})")
        self.sensor.stop_streaming()  # it may still stream from an earlier session
        self.model_name = self.sensor.read_model_name()
        if cfg.sensor_model and not self.model_name.startswith(cfg.sensor_model):
            raise DeviceError(f"F/T sensor on {ft_port} is {self.model_name!r}, expected "
                              f"{cfg.sensor_model} (its force/torque dividers)")
        for device_id in self.ids:
            if self.bus.read_register(device_id, ir.FEEDBACK_RETURN_MODE) != ir.FEEDBACK_LOAD_ONLY:
                self.bus.configure_feedback_mode(device_id, ir.FEEDBACK_LOAD_ONLY)
            else:
                self.bus.feedback_mode[device_id] = ir.FEEDBACK_LOAD_ONLY
            self.bus.set_goal_speed(device_id, mz.speed_raw(cfg.goal_speed_mps))
        self.bus.sync_goal_currents(self._currents_for(self._goal_force))
        self._read_positions()
        self.sensor.set_output_rate(cfg.sensor_rate_hz)
        self.sensor.set_filter(cfg.sensor_filter_hz)
        self.sensor.start_streaming()
        self.sensor.next_sample(timeout_s=max(OPEN_TIMEOUT_S, 5.0 / cfg.sensor_rate_hz))
        self.tare()
        self.bus.timeout_s, self.bus.retries = self.bus_timeout_s, cfg.bus_retries

    def tare(self) -> None:
        """Sensor bias: the current reading becomes zero (handle untouched)."""
        self.sensor.set_bias(True)

    # -- rates ---------------------------------------------------------------------------
    @property
    def max_bus_rate_hz(self) -> float:
        """The most bus cycles per second the baud rate and packet sizes allow [Hz]."""
        return self.timing.max_rate_hz

    @property
    def bus_timeout_s(self) -> float:
        """Reply timeout per request [s]: configured, or the longest exchange's (a 2-byte
        load) wire time and turnaround plus the scheduling margin."""
        cfg = self.config
        if cfg.bus_timeout_s is not None:
            return cfg.bus_timeout_s
        return reply_timeout_s(cfg.bus_baud, load_exchange_bytes(2), cfg.turnaround_s,
                               cfg.scheduling_margin_s)

    @property
    def bus_rate_hz(self) -> float:
        """Bus cycles per second this device runs [Hz] (<= `max_bus_rate_hz`)."""
        return self.config.bus_rate_hz or self.max_bus_rate_hz

    @property
    def sensor_latency_s(self) -> float:
        """Worst-case age of a wrench reading [s]: two frame periods."""
        return 2.0 / self.config.sensor_rate_hz

    @property
    def fault(self) -> str | None:
        return self._fault

    def stats(self) -> HardwareStats:
        return HardwareStats(self._ticks, time.perf_counter() - self._t0, self._bus_cycles,
                             self.missed_deadlines)

    # -- HapticDevice --------------------------------------------------------------------
    @property
    def time(self) -> float:
        return self._ticks * self.period

    def reset(self, pose: np.ndarray | None = None) -> None:
        """Servo to `pose` (default home), wait until it is reached; the virtual legs rest there."""
        self._check()
        pose = self.geometry.home if pose is None else np.asarray(pose, float)
        target = self.geometry.leg_lengths(pose)
        goals = self._counts_for(target)
        reset_force = self.desc.actuator.max_force
        self._armed = False
        with self._lock:
            self._tau = np.zeros(6)
            self._goal_lengths = target
            self._goal_force = np.full(6, reset_force)
            self._enabled, self._measured_counts = True, None
            self._last_step = time.monotonic() + self.config.reset_timeout_s  # no watchdog now
        tol = self.config.reset_tolerance_counts
        began = time.monotonic()
        deadline = began + self.config.reset_timeout_s
        reached = 0
        while reached < 2:  # two bus cycles in a row within tolerance
            cycles = self._bus_cycles
            while self._bus_cycles == cycles:
                self._check()
                if time.monotonic() > deadline:
                    silent = [i for i in self.ids if self._reported.get(i, -1.0) < began]
                    why = (f"MightyZap ID {', '.join(map(str, silent))} on {self.bus.port.path} "
                           "did not answer" if silent else
                           f"counts {self._measured_counts}, goals {list(goals.values())}")
                    raise DeviceError(f"actuators did not reach the reset pose within "
                                      f"{self.config.reset_timeout_s:g} s: {why}")
                time.sleep(0.002)
            counts = self._measured_counts  # set with every bus cycle counted
            ok = counts is not None and all(abs(c - g) <= tol
                                            for c, g in zip(counts, goals.values()))
            reached = reached + 1 if ok else 0
        self._await_first_data(time.monotonic())
        self._armed = True
        with self._lock:
            measured = self._measured  # never None here: each bus cycle counted measured
            if measured is not None:
                self.legs.reset(measured, pose)
                self._ticks, self.missed_deadlines, self._late_streak = 0, 0, 0
                self._bus_cycles = 0
                self._last_step = time.monotonic()
        if measured is None:
            raise self._failed("no leg lengths measured at the reset pose")
        self._t0 = self._deadline = time.perf_counter()

    def _await_first_data(self, since: float) -> None:
        """Block until every actuator reported its position and the sensor sent a frame
        after `since` [monotonic s]; a `DeviceError` naming the silent ones otherwise."""
        timeout = self.config.first_data_timeout_s
        deadline = time.monotonic() + timeout
        self.sensor.poll()  # frames buffered before `since`: stale
        frame = None
        while True:
            self._check()
            try:
                frame = frame or next(iter(self.sensor.poll()[-1:]), None)
            except DriverError as exc:
                raise self._failed(f"F/T sensor: {exc}") from None
            with self._lock:
                missing = [i for i in self.ids if self._reported.get(i, -1.0) < since]
            if not missing and frame is not None:
                break
            if time.monotonic() > deadline:
                silent = [f"MightyZap ID {', '.join(map(str, missing))} on {self.bus.port.path}"
                          ] if missing else []
                silent += [] if frame else [f"the F/T sensor on {self.sensor.port.path}"]
                raise DeviceError(f"no data within {timeout:g} s after the reset from "
                                  f"{' and '.join(silent)}: check its cable and power")
            time.sleep(0.002)
        self._last_frame_t, self._empty_polls = time.monotonic(), 0
        self._wrench = WrenchReading(frame.wrench, tuple(frame.overload))

    def read_leg_lengths(self) -> np.ndarray:
        """The virtual legs' lengths [m] (corrected toward the measured ones every period)."""
        self._check()
        return self.legs.lengths.copy()

    def read_wrench(self) -> WrenchReading:
        self._check()
        try:
            samples = self.sensor.poll()
        except DriverError as exc:
            raise self._failed(f"F/T sensor: {exc}") from None
        now = time.monotonic()
        if samples:
            self._last_frame_t, self._empty_polls = now, 0
            self._wrench = WrenchReading(samples[-1].wrench, tuple(samples[-1].overload))
        elif now - self._last_frame_t > self.config.sensor_timeout_s:
            # The empty polls tell a silent sensor (~1 a period) from a stalled loop (few).
            raise self._failed(f"F/T sensor on {self.sensor.port.path}: no frame for "
                               f"{(now - self._last_frame_t) * 1e3:.0f} ms "
                               f"({self._empty_polls + 1} empty polls)")
        else:
            self._empty_polls += 1
        return self._wrench

    def command_leg_forces(self, tau: np.ndarray) -> None:
        """Leg forces [N] for the virtual legs; ignored after a fault (the servos hold)."""
        if self._fault is not None:
            return
        tau = np.asarray(tau, float)
        if tau.shape != (6,) or not np.all(np.isfinite(tau)):
            raise self._failed(f"leg forces {tau!r} are not six finite numbers")
        limit = self.desc.actuator.max_force
        with self._lock:
            self._tau = np.clip(tau, -limit, limit)
            self._enabled = True

    def step(self) -> None:
        """Advance the virtual legs one period, queue the goals, wait for the next 1 ms deadline.

        After a fault it only keeps the pace: the reason is raised by the reads."""
        cfg = self.config
        with self._lock:
            tau, enabled, measured = self._tau, self._enabled, self._measured
        self.legs.step(tau, measured, enabled)
        lengths = self.legs.lengths.copy()
        force = np.clip(np.abs(tau) + cfg.force_margin_n, cfg.min_force_n,
                        mz.stall_force_n(mz.MAX_CURRENT_MA))
        with self._lock:
            if self._fault is None:
                self._goal_lengths, self._goal_force = lengths, force
            self._last_step = time.monotonic()
        self._ticks += 1
        self._wait_for_deadline()

    def forces_off(self) -> None:
        """Torque off on every actuator (broadcast, at the next bus cycle); idempotent."""
        if self._fault is not None:
            self._off_now.set()  # ends a fault's hold now
        with self._lock:
            self._tau = np.zeros(6)
            if self._enabled:
                self._enabled, self._off_pending = False, True

    def close(self) -> None:
        """Stop the bus thread, force off (broadcast), stop streaming, close both ports."""
        self._off_now.set()
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)
        with contextlib.suppress(DriverError):  # a vanished port
            self.bus.write_register(ir.BROADCAST_ID, ir.FORCE_ON_OFF, 0)
        self._close_ports()

    # -- internals -----------------------------------------------------------------------
    def _check(self) -> None:
        if self._fault is not None:
            raise DeviceError(self._fault)

    def _failed(self, reason: str) -> DeviceError:
        """Record the first fault (the bus thread then holds and forces off); the error to raise."""
        with self._lock:
            if self._fault is None:
                self._fault = reason
        return DeviceError(self._fault)

    def _wait_for_deadline(self) -> None:
        cfg = self.config
        self._deadline += self.period
        late = time.perf_counter() - self._deadline
        if late <= 0:
            time.sleep(-late)
            self._late_streak = 0
        elif late > cfg.late_tolerance_s:
            self.missed_deadlines += 1
            self._late_streak += 1
            self._deadline = time.perf_counter()  # drop the backlog: no burst of short periods
            if self._late_streak >= cfg.max_late_streak:
                self._failed(f"missed {self._late_streak} control deadlines in a row "
                             f"(each > {cfg.late_tolerance_s * 1e3:.0f} ms late)")
        else:
            self._late_streak = 0

    def _read_positions(self) -> None:
        """One load per actuator. A reply lost (after the retries) keeps that actuator's
        last count for this cycle; only one silent for `actuator_timeout_s` is a fault, as
        a sensor silent for `sensor_timeout_s` is. Before the reset has armed the device,
        a silent actuator is only not reported yet (the reset waits for it, then names it)."""
        counts = []
        previous = self._measured_counts
        for k, device_id in enumerate(self.ids):
            try:
                counts.append(self.bus.present_position(device_id))
            except (DriverTimeout, DriverChecksumError) as exc:
                if not self._armed or previous is None:
                    continue
                silent = time.monotonic() - self._reported.get(device_id, 0.0)
                if silent > self.config.actuator_timeout_s:
                    raise type(exc)(f"{exc}; no position for {silent * 1e3:.0f} ms") from None
                counts.append(previous[k])
                continue
            self._reported[device_id] = time.monotonic()
        if len(counts) < len(self.ids):
            return
        lengths = np.array([c.length_m(n) for c, n in zip(self.calibration, counts)])
        with self._lock:
            self._measured_counts, self._measured = counts, lengths
            self._bus_cycles += 1

    def _run_bus(self) -> None:
        with contextlib.suppress(OSError):  # not allowed: the default priority
            # This thread only (Linux nices threads): its replies have deadlines.
            os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), BUS_THREAD_NICE)
        cycle = 1.0 / self.bus_rate_hz
        next_t = time.perf_counter()
        try:
            while not self._stop.is_set() and self._fault is None:
                self._bus_cycle()
                next_t += cycle
                delay = next_t - time.perf_counter()
                if delay > 0:
                    self._stop.wait(delay)
                else:
                    next_t = time.perf_counter()  # the bus is slower than computed: no burst
        except DriverError as exc:
            self._failed(f"actuator bus: {exc}")
        except Exception as exc:  # noqa: BLE001 - the thread must report, never die silently
            self._failed(f"actuator bus thread failed: {type(exc).__name__}: {exc}")
        if self._fault is not None:
            self._off_now.wait(self.config.hold_s)  # hold: the servos keep their last goal
            with contextlib.suppress(DriverError):  # a vanished port cannot be told anything
                self.bus.write_register(ir.BROADCAST_ID, ir.FORCE_ON_OFF, 0)
                self.forced_off_after_fault = True

    def _bus_cycle(self) -> None:
        with self._lock:
            if self._enabled and time.monotonic() - self._last_step > self.config.watchdog_s:
                self._enabled, self._off_pending = False, True
            lengths, force, enabled = self._goal_lengths, self._goal_force, self._enabled
            off, self._off_pending = self._off_pending, False
        if off:
            self.bus.write_register(ir.BROADCAST_ID, ir.FORCE_ON_OFF, 0)
        if enabled and lengths is not None:
            self.bus.sync_goal_positions(self._counts_for(lengths))
            self.bus.sync_goal_currents(self._currents_for(force))
        self._read_positions()

    def _counts_for(self, lengths: np.ndarray) -> dict[int, int]:
        return {c.device_id: c.counts(x) for c, x in zip(self.calibration, lengths.tolist())}

    def _currents_for(self, force_n: np.ndarray) -> dict[int, int]:
        return {i: mz.current_for_force_ma(f) for i, f in zip(self.ids, force_n.tolist())}

    def _close_ports(self) -> None:
        for port in reversed(self._opened):  # the sensor first, as opened last
            with contextlib.suppress(DriverError):
                port.close()
