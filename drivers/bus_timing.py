"""Time on the wire of one control cycle, from baud rates and packet sizes.

A cycle on the actuator bus (RS-485, half duplex, so requests and replies
add up): one symmetric store of the six goal positions (optionally a second
of the six goal currents), then one Load per actuator for its present
position (optionally its present current too). The F/T sensor streams on its
own UART, so its 19-byte frame overlaps the bus traffic: the cycle lasts
the longer of the two. The driver keeps a quiet gap after every packet
(`BusProfile`, by default the manual's 5 ms after a write and 10 ms after a
read), which dominates the cycle: 2 stores + 6 loads at 57600 bps take
about 104 ms (9.6 Hz) with the gaps, 34 ms without. Each byte is 10 bits
(8N1). `turnaround_s` is added per request/reply exchange for the
actuator's return delay and the USB adapter's latency (undocumented for
the 12Lf since firmware 2.0; 1 ms covers an FTDI adapter with
`low_latency`); `hw doctor` measures the real value.
"""

from __future__ import annotations

from dataclasses import dataclass

from drivers import ir_protocol as ir
from drivers import rft_protocol as rp
from drivers.bus_defaults import SENSOR_BAUD
from drivers.errors import DriverInputError

BITS_PER_BYTE = 10  # start + 8 data + stop
DEFAULT_TURNAROUND_S = 0.001
# The 12Lf manual's recommended quiet time after a write and after a read (EM-M §4.2.1,
# "proper delay for safety, not minimum"); `hw doctor` measures what a bus really needs.
DEFAULT_WRITE_GAP_S = 0.005
DEFAULT_READ_GAP_S = 0.010
# A reply comes later than its bytes and the turnaround only through the host: a USB
# adapter's latency timer (16 ms on an FTDI without `low_latency`) and a scheduler that
# is not real-time (tens of ms when the cores are shared: 2 cores, 4 busy processes).
SCHEDULING_MARGIN_S = 0.03


@dataclass(frozen=True)
class BusProfile:
    """The actuator bus's timing: the quiet time the driver keeps after each write-only
    packet (`write_gap_s`) and after each reply (`read_gap_s`), and the turnaround the
    cycle budget allows per request/reply exchange (`turnaround_s`), all [s]."""

    write_gap_s: float = DEFAULT_WRITE_GAP_S
    read_gap_s: float = DEFAULT_READ_GAP_S
    turnaround_s: float = DEFAULT_TURNAROUND_S

    def __post_init__(self) -> None:
        for name in ("write_gap_s", "read_gap_s", "turnaround_s"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise DriverInputError(f"bus {name[:-2]} {value * 1e3:g} ms: must be in 0..1000 ms")


MANUAL_PROFILE = BusProfile()        # the defaults: the manual's recommendation
BACK_TO_BACK = BusProfile(0.0, 0.0)  # no gaps


@dataclass(frozen=True)
class CycleSpec:
    """What one control cycle sends and reads, on a bus with `profile`."""

    n_actuators: int = 6
    read_current: bool = False        # a second Load per actuator (present current)
    write_goal_current: bool = False  # a second symmetric store (goal currents)
    profile: BusProfile = MANUAL_PROFILE


@dataclass(frozen=True)
class CycleTiming:
    """Bytes and seconds of one cycle."""

    bus_bytes: int       # actuator bus, both directions
    exchanges: int       # request/reply pairs on the bus
    bus_s: float         # bytes' time + turnarounds + gaps [s]
    sensor_bytes: int    # one F/T frame
    sensor_s: float      # [s]

    @property
    def cycle_s(self) -> float:
        """The cycle's duration [s]: the bus and the sensor UART run in parallel."""
        return max(self.bus_s, self.sensor_s)

    @property
    def max_rate_hz(self) -> float:
        return 1.0 / self.cycle_s


def symmetric_store_bytes(n_actuators: int, data_bytes: int = 2) -> int:
    """Length of a symmetric store of `data_bytes` per actuator (7 + 2 + n·(1 + L))."""
    return 7 + 2 + n_actuators * (1 + data_bytes)


def load_exchange_bytes(data_bytes: int = 2) -> int:
    """A Load request (9 bytes) and its reply (7 + data)."""
    return 9 + ir.feedback_length(data_bytes)


def cycle_timing(bus_baud: int, sensor_baud: int = SENSOR_BAUD,
                 spec: CycleSpec = CycleSpec()) -> CycleTiming:
    """Bytes and time of one control cycle at these baud rates [bps]."""
    n, p = spec.n_actuators, spec.profile
    n_writes = 2 if spec.write_goal_current else 1
    loads = n * (2 if spec.read_current else 1)
    bus_bytes = n_writes * symmetric_store_bytes(n) + loads * load_exchange_bytes(2)
    bus_s = (bus_bytes * BITS_PER_BYTE / bus_baud + loads * (p.turnaround_s + p.read_gap_s)
             + n_writes * p.write_gap_s)
    sensor_s = rp.RESPONSE_LENGTH * BITS_PER_BYTE / sensor_baud
    return CycleTiming(bus_bytes, loads, bus_s, rp.RESPONSE_LENGTH, sensor_s)


def reply_timeout_s(bus_baud: int, exchange_bytes: int, turnaround_s: float = DEFAULT_TURNAROUND_S,
                    margin_s: float = SCHEDULING_MARGIN_S) -> float:
    """How long to wait for a reply [s]: the exchange's bytes on the wire (request and
    reply, `exchange_bytes` in all), the turnaround, and the host's scheduling margin."""
    return exchange_bytes * BITS_PER_BYTE / bus_baud + turnaround_s + margin_s
