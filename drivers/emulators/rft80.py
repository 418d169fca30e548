"""Emulated Robotous RFT80-6A01 on its UART, speaking the RFT protocol.

Powers up idle with the factory settings (115200 bps, filter off, 200 Hz).
Start makes it stream 0x0B frames at the output rate with the plant's
wrench, minus the bias if one is set, through the first-order low-pass when
the filter is on; an axis more than 20 % beyond its rated capacity sets its
overload bit and counts one overload event when it starts. Stop and Set Bias
are never answered.

Where the manual is silent (docs/hardware.md §2.4): commands other
than Stop and Set Bias are ignored while streaming, without a reply; Set
Bias works streaming or idle; a Set Baud or Set Output Rate whose rate the
(new) baud cannot carry fails with error code 2; CAN/Ethernet-only and
reserved or unknown commands answer failure with error code 1; a bad
checksum or end byte gets no answer. Text replies are space padded.
"""

from __future__ import annotations

import math

import numpy as np

from drivers import rft_protocol as rp
from drivers.bus_defaults import SENSOR_BAUD
from drivers.emulators.plant import Plant
from drivers.emulators.pty_link import PtyEmulator

RFT80_CAPACITY = np.array([400.0, 400.0, 400.0, 20.0, 20.0, 20.0])  # [N, N m]
OVERLOAD_MARGIN = 1.2  # flag beyond 120 % of capacity


class Rft80Emulator(PtyEmulator):
    name = "rft80"

    def __init__(self, plant: Plant, baud: int = SENSOR_BAUD, model_name: str = "RFT80-6A01",
                 serial_number: str = "EMU0000000001", firmware: str = "V1.8",
                 force_divider: float = rp.RFT80_FORCE_DIVIDER,
                 torque_divider: float = rp.RFT80_TORQUE_DIVIDER,
                 capacity=RFT80_CAPACITY, wire_time: bool = False) -> None:
        super().__init__(baud, wire_time)
        self.plant = plant
        self.texts = {rp.READ_MODEL_NAME: model_name, rp.READ_SERIAL_NUMBER: serial_number,
                      rp.READ_FIRMWARE_VERSION: firmware}
        self.dividers = (force_divider, torque_divider)
        self.capacity = np.asarray(capacity, float)
        self.baud_param = rp.BAUD_TO_PARAM.get(baud, 0)
        self.next_baud_param = self.baud_param
        self.rate_param = 0
        self.filter = (0, 0)
        self.streaming = False
        self.bias = np.zeros(6)
        self.overload_counts = [0] * 6
        self.frames_sent = 0
        self.parser = rp.RftFrameParser(rp.COMMAND_LENGTH)
        self._overloaded = np.zeros(6, dtype=bool)
        self._filtered: np.ndarray | None = None
        self._next_frame = 0.0

    @property
    def rate_hz(self) -> int:
        return rp.RATE_PARAMS[self.rate_param]

    # -- stream --------------------------------------------------------------------------
    def next_tick_s(self, now: float) -> float:
        return self._next_frame - now if self.streaming else self.tick_s

    def on_tick(self, now: float) -> None:
        if not self.streaming or now < self._next_frame:
            return
        period = 1.0 / self.rate_hz
        # Keep the rate, but never send a burst to catch up after a stall.
        self._next_frame = max(self._next_frame + period, now)
        self.reply(rp.encode_response(rp.START_FT_OUTPUT, self._ft_data()))
        self.frames_sent += 1

    def _wrench(self) -> np.ndarray:
        w = np.asarray(self.plant.wrench_sensor(), float)
        kind, param = self.filter
        if kind == 1 and param in rp.FILTER_CUTOFFS and self.streaming:
            alpha = 1.0 - math.exp(-2 * math.pi * rp.FILTER_CUTOFFS[param] / self.rate_hz)
            self._filtered = w if self._filtered is None else self._filtered + alpha * (
                w - self._filtered)
            w = self._filtered
        return w

    def _ft_data(self) -> bytes:
        w = self._wrench()
        over = np.abs(w) > OVERLOAD_MARGIN * self.capacity
        for i in np.flatnonzero(over & ~self._overloaded):
            self.overload_counts[i] = min(255, self.overload_counts[i] + 1)
        self._overloaded = over
        raw = rp.wrench_to_raw(w - self.bias, *self.dividers)
        return rp.encode_ft(raw, rp.overload_bits(tuple(over.tolist())))

    def corrupt(self, packet: bytes) -> bytes:
        return packet[:-2] + bytes(((packet[-2] + 1) & 0xFF, packet[-1]))

    # -- commands ------------------------------------------------------------------------
    def on_bytes(self, data: bytes) -> None:
        for body in self.parser.feed(data):
            self.handle(body[0], body[1:])

    def handle(self, command: int, params: bytes) -> None:
        if command == rp.STOP_FT_OUTPUT:
            self.streaming = False
            return
        if command == rp.SET_BIAS:
            self.bias = np.asarray(self.plant.wrench_sensor(), float) if params[0] == 1 \
                else np.zeros(6)
            return
        if self.streaming:
            return  # only Stop and Set Bias are accepted while streaming
        if command in self.texts:
            text = self.texts[command].encode("ascii")[:15].ljust(15, b" ")
            self._answer(command, text)
        elif command == rp.READ_BAUD:
            self._answer(command, bytes((self.baud_param, self.next_baud_param)))
        elif command == rp.SET_BAUD:
            bps = rp.BAUD_PARAMS.get(params[0])
            ok = bps is not None and rp.MAX_RATE_FOR_BAUD[bps] >= self.rate_hz
            if ok:
                self.next_baud_param = params[0]
            self._result(command, ok)
        elif command == rp.SET_FILTER:
            ok = (params[0] == 0) or (params[0] == 1 and params[1] <= 14)
            if ok:
                self.filter = (params[0], params[1] if params[0] else 0)
                self._filtered = None
            self._result(command, ok)
        elif command == rp.READ_FILTER:
            self._answer(command, bytes(self.filter))
        elif command == rp.READ_FT_ONCE:
            self._answer(command, self._ft_data())
        elif command == rp.START_FT_OUTPUT:
            self.streaming = True
            self._filtered = None
            self._next_frame = 0.0  # first frame at the next tick
        elif command == rp.SET_OUTPUT_RATE:
            hz = rp.RATE_PARAMS.get(params[0])
            ok = hz is not None and hz <= rp.MAX_RATE_FOR_BAUD[rp.BAUD_PARAMS[self.baud_param]]
            if ok:
                self.rate_param = params[0]
            self._result(command, ok)
        elif command == rp.READ_OUTPUT_RATE:
            self._answer(command, bytes((self.rate_param,)))
        elif command == rp.READ_OVERLOAD_COUNT:
            self._answer(command, bytes(self.overload_counts))
        else:
            self._answer(command, bytes((0, 1)))  # unsupported on UART / unknown

    def _result(self, command: int, ok: bool) -> None:
        self._answer(command, bytes((1, 0)) if ok else bytes((0, 2)))

    def _answer(self, command: int, data: bytes) -> None:
        self.reply(rp.encode_response(command, data))
