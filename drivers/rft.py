"""Robotous RFT80-6A01 driver: the RFT UART protocol over pyserial.

`RftSensor` sends the 11-byte commands and reads the 19-byte responses
(`drivers.rft_protocol`). The sensor powers up idle; `start_streaming` makes
it send F/T frames at the output rate, and while it streams it accepts only
Stop and Set Bias, which are never answered: the driver refuses other
commands until `stop_streaming` (a `DriverStateError`) instead of waiting for
replies that will not come.

Stream frames go through one resyncing parser: a corrupt frame is skipped and
counted in `bad_frames`, and the frames after it are read normally. `poll`
returns what arrived without waiting; `latest` returns the newest sample,
waiting for one if none is new. Forces are counts / `force_divider` [N],
torques counts / `torque_divider` [N m] (50 and 1000 for the RFT80-6A01).
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass

from drivers import rft_protocol as rp
from drivers.bus_defaults import SENSOR_BAUD, SENSOR_TIMEOUT_S
from drivers.errors import (
    DeviceRejected,
    DriverError,
    DriverInputError,
    DriverProtocolError,
    DriverStateError,
    DriverTimeout,
)
from drivers.rft_protocol import FtSample, Response
from drivers.serial_port import SerialPort


@dataclass(frozen=True)
class BaudSetting:
    current_bps: int
    next_boot_bps: int  # a Set Baud takes effect only after a reboot


class RftSensor:
    """One RFT sensor on a UART port (a device path or an open `SerialPort`)."""

    def __init__(self, port: str | SerialPort, baud: int = SENSOR_BAUD,
                 timeout_s: float = SENSOR_TIMEOUT_S,
                 retries: int = 1, force_divider: float = rp.RFT80_FORCE_DIVIDER,
                 torque_divider: float = rp.RFT80_TORQUE_DIVIDER) -> None:
        if force_divider <= 0 or torque_divider <= 0:
            raise DriverInputError(
                f"RFT dividers must be > 0, got DF {force_divider}, DT {torque_divider}")
        if retries < 0:
            raise DriverInputError(f"retries {retries} must be >= 0")
        self.port = SerialPort(port, baud, timeout_s) if isinstance(port, str) else port
        self.timeout_s = timeout_s
        self.retries = retries
        self.force_divider = float(force_divider)
        self.torque_divider = float(torque_divider)
        self.streaming = False
        self._parser = rp.RftFrameParser(rp.RESPONSE_LENGTH)

    @property
    def bad_frames(self) -> int:
        """Corrupt frames skipped so far (each loss of sync counts once)."""
        return self._parser.bad_frames

    # -- identity and settings ---------------------------------------------------------
    def read_model_name(self) -> str:
        return rp.decode_text(self._transact(rp.READ_MODEL_NAME))

    def read_serial_number(self) -> str:
        return rp.decode_text(self._transact(rp.READ_SERIAL_NUMBER))

    def read_firmware_version(self) -> str:
        return rp.decode_text(self._transact(rp.READ_FIRMWARE_VERSION))

    def read_baud(self) -> BaudSetting:
        d = self._transact(rp.READ_BAUD).data
        return BaudSetting(_lookup(rp.BAUD_PARAMS, d[0], "baud"),
                           _lookup(rp.BAUD_PARAMS, d[1], "baud"))

    def set_baud(self, bps: int) -> None:
        """Baud rate for the next boot [bps]."""
        if bps not in rp.BAUD_TO_PARAM:
            raise DriverInputError(f"RFT baud rate {bps} not one of {sorted(rp.BAUD_TO_PARAM)}")
        self._setting(rp.SET_BAUD, bytes((rp.BAUD_TO_PARAM[bps],)))

    def set_filter(self, cutoff_hz: int | None) -> None:
        """First-order low-pass at `cutoff_hz` [Hz], or no filter (None)."""
        if cutoff_hz is None:
            params = bytes((0, 0))
        elif cutoff_hz in rp.CUTOFF_TO_PARAM:
            params = bytes((1, rp.CUTOFF_TO_PARAM[cutoff_hz]))
        else:
            raise DriverInputError(
                f"RFT filter cutoff {cutoff_hz} Hz not one of {sorted(rp.CUTOFF_TO_PARAM)}")
        self._setting(rp.SET_FILTER, params)

    def read_filter(self) -> int | None:
        """Low-pass cutoff [Hz], None when the filter is off."""
        d = self._transact(rp.READ_FILTER).data
        if d[0] == 0 or d[1] == 0:
            return None
        return _lookup(rp.FILTER_CUTOFFS, d[1], "filter")

    def set_output_rate(self, hz: int) -> None:
        """Streaming rate [Hz]: 10, 20, 50, 100, 200, 333, 500 or 1000 (baud permitting)."""
        if hz not in rp.RATE_TO_PARAM:
            raise DriverInputError(f"RFT output rate {hz} Hz not one of {sorted(rp.RATE_TO_PARAM)}")
        self._setting(rp.SET_OUTPUT_RATE, bytes((rp.RATE_TO_PARAM[hz],)))

    def read_output_rate(self) -> int:
        """Streaming rate [Hz]."""
        return _lookup(rp.RATE_PARAMS, self._transact(rp.READ_OUTPUT_RATE).data[0], "rate")

    def read_overload_count(self) -> tuple[int, ...]:
        """Overload events per axis fx..tz (0..255, saturating)."""
        return tuple(self._transact(rp.READ_OVERLOAD_COUNT).data[:6])

    def read_once(self) -> FtSample:
        return self._decode(self._transact(rp.READ_FT_ONCE))

    # -- streaming --------------------------------------------------------------------
    def start_streaming(self) -> None:
        """Ask for continuous F/T output; frames are read with `poll` / `latest`."""
        self._check_idle(rp.START_FT_OUTPUT)
        self._parser.clear()
        self.port.discard_input()
        self.port.write(rp.encode_command(rp.START_FT_OUTPUT))
        self.streaming = True

    def stop_streaming(self) -> None:
        """Stop continuous output (never answered; frames in flight are skipped later)."""
        self.port.write(rp.encode_command(rp.STOP_FT_OUTPUT))
        self.streaming = False

    def set_bias(self, on: bool = True) -> None:
        """Tare: the current reading becomes zero (on) or factory zero again (off). No reply."""
        self.port.write(rp.encode_command(rp.SET_BIAS, bytes((1 if on else 0,))))

    def poll(self) -> list[FtSample]:
        """Every complete frame that arrived since the last call, oldest first, no waiting."""
        return self._samples(self.port.read_available())

    def latest(self, timeout_s: float | None = None) -> FtSample:
        """The newest frame; waits up to `timeout_s` for one if none arrived since last time."""
        samples = self.poll()
        if samples:
            return samples[-1]
        return self.next_sample(timeout_s)

    def next_sample(self, timeout_s: float | None = None) -> FtSample:
        """The next frame to arrive, within `timeout_s` (default: the port timeout)."""
        timeout = self.timeout_s if timeout_s is None else timeout_s
        deadline = time.monotonic() + timeout
        while True:
            chunk = self.port.read_until_deadline(rp.RESPONSE_LENGTH, deadline)
            samples = self._samples(chunk)
            if samples:
                return samples[-1]
            if not chunk or time.monotonic() >= deadline:
                raise DriverTimeout(f"RFT sensor on {self.port.path}: no F/T frame within "
                                    f"{timeout * 1e3:.0f} ms (streaming={self.streaming})")

    def close(self) -> None:
        if self.streaming:
            with contextlib.suppress(DriverError):  # a vanished port: nothing to stop
                self.stop_streaming()
        self.port.close()

    # -- I/O ----------------------------------------------------------------------------
    def _samples(self, chunk: bytes) -> list[FtSample]:
        out = []
        for response in rp.responses(self._parser.feed(chunk)):
            if response.response_id in (rp.READ_FT_ONCE, rp.START_FT_OUTPUT):
                out.append(self._decode(response))
        return out

    def _decode(self, response: Response) -> FtSample:
        return rp.decode_ft(response, self.force_divider, self.torque_divider)

    def _check_idle(self, command_id: int) -> None:
        if self.streaming:
            raise DriverStateError(
                f"RFT sensor on {self.port.path}: {rp.COMMAND_NAMES[command_id]} is not accepted "
                "while streaming; stop the output first")

    def _setting(self, command_id: int, params: bytes) -> None:
        d = self._transact(command_id, params).data
        if d[0] != 1:
            reason = rp.ERROR_CODES.get(d[1], f"error code {d[1]}")
            raise DeviceRejected(f"RFT sensor on {self.port.path}: "
                                 f"{rp.COMMAND_NAMES[command_id]} failed: {reason}")

    def _transact(self, command_id: int, params: bytes = b"") -> Response:
        self._check_idle(command_id)
        name = rp.COMMAND_NAMES[command_id]
        packet = rp.encode_command(command_id, params)
        attempts = 1 + self.retries
        for _ in range(attempts):
            self.port.discard_input()
            self._parser.clear()
            self.port.write(packet)
            deadline = time.monotonic() + self.timeout_s
            while True:
                chunk = self.port.read_until_deadline(rp.RESPONSE_LENGTH, deadline)
                for response in rp.responses(self._parser.feed(chunk)):
                    if response.response_id == command_id:
                        return response  # others: stream frames still in flight
                if not chunk or time.monotonic() >= deadline:
                    break
        raise DriverTimeout(f"RFT sensor on {self.port.path}: {name}: no reply within "
                            f"{self.timeout_s * 1e3:.0f} ms ({attempts} attempt"
                            f"{'s' if attempts > 1 else ''})")


def _lookup(table: dict[int, int], param: int, what: str) -> int:
    if param not in table:
        raise DriverProtocolError(f"RFT sensor reported an unknown {what} parameter {param}")
    return table[param]
