"""Emulated RS-485 bus of MightyZap 12Lf actuators speaking the IR Open Protocol.

Each actuator has the 12Lf control table (`drivers.ir_protocol`) as a
256-byte memory with the manual's defaults; reads of the live registers
(present position, current, operating rate, moving) come from the plant leg
it drives, and writes of goal position, speed, current and force on/off go to
it. Replies follow the feedback return mode in force when the command
arrived (0 echo only, 1 echo + load, 2 all); broadcast is never answered.

Where the manual is silent the emulator picks the likeliest behaviour (the
open questions of docs/hardware.md §1.6), all of them silence:
a bad checksum, an unknown instruction, a load past address 0xFF or of
length 0 get no reply. Reads of undocumented addresses return zeros, loads
may span several registers. Restart and factory reset answer (mode 2) before
they act. Writes to read-only registers are ignored (and still answered in
mode 2).

Real-bus conditions, off by default:

- `echo=True`: every byte the master sends comes back to it first, as from a
  USB-RS-485 adapter whose receiver stays on while it transmits;
- `min_gap_s > 0`: a strict device that drops (`too_soon` counts them) a
  packet arriving less than `min_gap_s` after the previous packet or reply,
  less `gap_tolerance_s` (the host's scheduling jitter, which a real device's
  own timing slack also absorbs). Packets that arrive in one read cannot be
  timed (the host held the emulator back while they came) and are accepted.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

from drivers import ir_protocol as ir
from drivers import mightyzap_model as mz
from drivers.bus_defaults import ACTUATOR_BAUD, ACTUATOR_IDS
from drivers.calibration import LegCalibration
from drivers.emulators.plant import THESIS_MAX_LENGTH_M, THESIS_MIN_LENGTH_M, Plant
from drivers.emulators.pty_link import PtyEmulator
from drivers.errors import DriverProtocolError

MODEL_NUMBER_12LF = 0x0001  # undocumented; any fixed value (open question §1.10)
FIRMWARE_21 = 21            # v2.1


def _eeprom_defaults(device_id: int) -> dict[ir.Register, int]:
    return {
        ir.MODEL_NUMBER: MODEL_NUMBER_12LF, ir.FIRMWARE_VERSION: FIRMWARE_21, ir.ID: device_id,
        ir.BAUD_RATE: ir.BAUD_CODES[ACTUATOR_BAUD], ir.SHORT_STROKE_LIMIT: 0,
        ir.LONG_STROKE_LIMIT: mz.MAX_POSITION, ir.PROTOCOL_TYPE: 1,
        ir.LOWEST_LIMIT_VOLTAGE: 70, ir.HIGHEST_LIMIT_VOLTAGE: 130,
        ir.MOTOR_OPERATING_RATE: 1023, ir.FEEDBACK_RETURN_MODE: ir.FEEDBACK_LOAD_ONLY,
        ir.ALARM_LED: 0x21, ir.ALARM_SHUTDOWN: 0x21, ir.START_COMPLIANCE_MARGIN: 7,
        ir.END_COMPLIANCE_MARGIN: 2, ir.SPEED_LIMIT: mz.MAX_SPEED_RAW,
        ir.CALIBRATION_SHORT_STROKE: 0, ir.CALIBRATION_LONG_STROKE: mz.MAX_POSITION,
        ir.CURRENT_LIMIT: mz.DEFAULT_CURRENT_MA,
    }


class EmulatedActuator:
    """One 12Lf: its control table, error byte, and the plant leg it drives."""

    def __init__(self, device_id: int, leg: int, plant: Plant, truth: LegCalibration,
                 voltage_v: float = 12.0, feedback_mode: int = ir.FEEDBACK_LOAD_ONLY) -> None:
        self.leg, self.plant, self.truth = leg, plant, truth
        self.memory = bytearray(256)
        self.error = 0
        self.voltage_v = voltage_v
        self._pending: tuple[int, bytes] | None = None
        for reg, value in _eeprom_defaults(device_id).items():
            self._poke(reg, value)
        self._poke(ir.FEEDBACK_RETURN_MODE, feedback_mode)
        self.restart()

    @property
    def device_id(self) -> int:
        return self.memory[ir.ID.address]

    @property
    def feedback_mode(self) -> int:
        return self.memory[ir.FEEDBACK_RETURN_MODE.address]

    def peek(self, reg: ir.Register) -> int:
        return int.from_bytes(self.memory[reg.address:reg.address + reg.size], "little")

    def _poke(self, reg: ir.Register, value: int) -> None:
        self.memory[reg.address:reg.address + reg.size] = value.to_bytes(reg.size, "little")

    # -- instructions ----------------------------------------------------------------------
    def restart(self) -> None:
        """Power-on state of the RAM: force on, goal speed/current from the limits, hold."""
        self.memory[0x80:] = bytes(0x80)
        self._poke(ir.FORCE_ON_OFF, 1)
        self._poke(ir.GOAL_SPEED, self.peek(ir.SPEED_LIMIT))
        self._poke(ir.GOAL_CURRENT, self.peek(ir.CURRENT_LIMIT))
        self.error &= ~ir.ERR_OVERLOAD  # a restart clears an overload shutdown
        self._pending = None
        self._refresh()
        self._poke(ir.GOAL_POSITION, self.peek(ir.PRESENT_POSITION))
        self._apply_goal()
        self.plant.set_force_enabled(self.leg, True)

    def factory_reset(self, option: int) -> None:
        keep_id, keep_baud = self.device_id, self.peek(ir.BAUD_RATE)
        for reg, value in _eeprom_defaults(0).items():
            self._poke(reg, value)
        if not option & ir.RESET_ID:
            self._poke(ir.ID, keep_id)
        if not option & ir.RESET_BAUD:
            self._poke(ir.BAUD_RATE, keep_baud)

    def load(self, address: int, length: int) -> bytes | None:
        if length == 0 or address + length > 256:
            return None
        self._refresh()
        return bytes(self.memory[address:address + length])

    def store(self, address: int, data: bytes) -> None:
        for offset, value in enumerate(data[:256 - address]):
            addr = address + offset
            if not _writable(addr):
                continue
            self.memory[addr] = value
        touched = range(address, address + len(data))
        if ir.GOAL_POSITION.address in touched or ir.GOAL_POSITION.address + 1 in touched:
            # Clamp to the stroke limits; any goal-position write turns force back on.
            low, high = self.peek(ir.SHORT_STROKE_LIMIT), self.peek(ir.LONG_STROKE_LIMIT)
            self._poke(ir.GOAL_POSITION, min(max(self.peek(ir.GOAL_POSITION), low), high))
            self._poke(ir.FORCE_ON_OFF, 1)
        if any(a in touched for a in range(ir.GOAL_POSITION.address, ir.GOAL_CURRENT.address + 2)):
            self._apply_goal()
        if ir.FORCE_ON_OFF.address in touched or ir.GOAL_POSITION.address in touched:
            self.plant.set_force_enabled(self.leg, self.peek(ir.FORCE_ON_OFF) != 0)

    def send(self, address: int, data: bytes) -> None:
        self._pending = (address, bytes(data))

    def execute(self) -> None:
        if self._pending is not None:
            self.store(*self._pending)
            self._pending = None

    # -- plant ---------------------------------------------------------------------------
    def _apply_goal(self) -> None:
        self.plant.set_goal(self.leg, self.truth.length_m(self.peek(ir.GOAL_POSITION)),
                            mz.speed_mps(self.peek(ir.GOAL_SPEED)),
                            mz.stall_force_n(self.peek(ir.GOAL_CURRENT)))

    def _refresh(self) -> None:
        length = float(self.plant.lengths_m()[self.leg])
        velocity = float(self.plant.velocities_mps()[self.leg])
        force = float(self.plant.leg_forces_n()[self.leg])
        self._poke(ir.PRESENT_POSITION, self.truth.counts(length))
        on = self.peek(ir.FORCE_ON_OFF) != 0
        self._poke(ir.PRESENT_CURRENT, mz.present_current_ma(force) if on else 0)
        rate = min(1023, int(abs(velocity) / mz.NO_LOAD_SPEED_MPS * 1023))
        self._poke(ir.PRESENT_OPERATING_RATE, 0 if rate == 0 else rate + (1024 if velocity > 0
                                                                          else 0))
        self._poke(ir.PRESENT_VOLTAGE, int(round(self.voltage_v * 10)))
        self._poke(ir.MOVING, 1 if rate > 0 else 0)


class MightyZapBusEmulator(PtyEmulator):
    """Several actuators on one pty. `ids[i]` drives plant leg i."""

    name = "mightyzap"

    def __init__(self, plant: Plant, ids: Sequence[int] = ACTUATOR_IDS,
                 truths: Sequence[LegCalibration] | None = None, baud: int = ACTUATOR_BAUD,
                 feedback_mode: int = ir.FEEDBACK_LOAD_ONLY, wire_time: bool = False,
                 min_length_m: float = THESIS_MIN_LENGTH_M,
                 max_length_m: float = THESIS_MAX_LENGTH_M,
                 echo: bool = False, min_gap_s: float = 0.0,
                 gap_tolerance_s: float = 0.002) -> None:
        super().__init__(baud, wire_time)
        self.echo = echo
        self.min_gap_s, self.gap_tolerance_s = min_gap_s, gap_tolerance_s
        self.too_soon = 0            # packets dropped for arriving inside the gap
        self._quiet_since = -1e9     # end of the last packet or reply [monotonic s]
        if truths is None:
            truths = [LegCalibration.nominal(leg, i, min_length_m, max_length_m)
                      for leg, i in enumerate(ids)]
        self.actuators = [EmulatedActuator(i, leg, plant, truth, feedback_mode=feedback_mode)
                          for leg, (i, truth) in enumerate(zip(ids, truths))]
        self.parser = ir.IrFrameParser()
        self.commands = 0  # valid packets received

    def actuator(self, device_id: int) -> EmulatedActuator:
        return next(a for a in self.actuators if a.device_id == device_id)

    def on_bytes(self, data: bytes) -> None:
        now = time.monotonic()
        if self.echo:
            self.write(data)
        for k, frame in enumerate(self.parser.feed(data)):
            gap, self._quiet_since = now - self._quiet_since, now
            if k == 0 and self.min_gap_s > 0 and gap < self.min_gap_s - self.gap_tolerance_s:
                self.too_soon += 1
                continue
            self.commands += 1
            self.handle(frame)

    def reply(self, packet: bytes, device_id: int | None = None) -> None:
        super().reply(packet, device_id)
        self._quiet_since = time.monotonic()

    def handle(self, frame: ir.Frame) -> None:
        if frame.code == ir.SYMMETRIC_STORE:
            if frame.device_id != ir.BROADCAST_ID:
                return
            try:
                address, chunks = ir.decode_symmetric_store(frame.params)
            except DriverProtocolError:
                return  # malformed: a real actuator would ignore it too
            for a in self.actuators:
                if a.device_id in chunks:
                    a.store(address, chunks[a.device_id])
            return
        broadcast = frame.device_id == ir.BROADCAST_ID
        for a in self.actuators:
            if broadcast or a.device_id == frame.device_id:
                self._execute(a, frame, answer=not broadcast)

    def _execute(self, a: EmulatedActuator, frame: ir.Frame, answer: bool) -> None:
        mode, device_id, p = a.feedback_mode, a.device_id, frame.params
        code = frame.code
        if code == ir.ECHO:
            if answer:
                self.reply(ir.encode_feedback(device_id, a.error), device_id)
            return
        if code == ir.LOAD_DATA:
            data = a.load(p[0], p[1]) if len(p) == 2 else None
            if answer and data is not None and mode >= ir.FEEDBACK_LOAD_ONLY:
                self.reply(ir.encode_feedback(device_id, a.error, data), device_id)
            return
        actions = {
            ir.STORE_DATA: lambda: a.store(p[0], p[1:]) if p else None,
            ir.SEND_DATA: lambda: a.send(p[0], p[1:]) if p else None,
            ir.EXECUTION: a.execute,
            ir.RESTART: a.restart,
            ir.FACTORY_RESET: lambda: a.factory_reset(p[0] if p else 0),
        }
        if code not in actions:
            return  # unknown instruction: silence
        if answer and mode == ir.FEEDBACK_ALL:
            self.reply(ir.encode_feedback(device_id, a.error), device_id)
        actions[code]()


def _writable(address: int) -> bool:
    """False inside a read-only register; undocumented addresses take what is written."""
    reg = ir.REGISTERS.get(address)
    if reg is None:
        below = ir.REGISTERS.get(address - 1)
        reg = below if below is not None and below.size == 2 else None
    return reg is None or reg.writable
