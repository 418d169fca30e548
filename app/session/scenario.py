"""Scenario files: a whole session in one TOML file, validated once, then built.

    name = "thesis-teleop"
    [device]      backend = "sim" | "emulated" | "real"; file = "device.toml";
                  seed = 0; leg_noise_counts = 0; payload = "haptic" | "bare";
                  actuators, ft, baud, calibration, echo = "auto" | "on" | "off" (real,
                  emulated); period = 0.001 (sim)
    [hardware]    write_gap_ms = 5; read_gap_ms = 10; turnaround_ms = 1 (the bus timing
                  profile; defaults: the maker's manual; `hw doctor` suggests values)
    [controller]  name = "proposed"; preset = "simulation"; nominal = "identified";
                  [controller.overrides] k2 = ...
    [faults]      preset = "haptic" | file = "faults.toml"; start = 10.0; disturbance = false
    [world]       name = "thesis-course" | path = "my-world.toml"
    [operator]    type = "pilot" (careful = true) | "profile" (csv = "w.csv" or
                  [[operator.signal]]) | "replay" (session = "out/run1") | "none"
    [feedback]    enabled = true; gain = 1.0; max_force = 10.0; influence_distance = 0.5
    [mapping]     travel = 0.010; dead_zone = 0.1; expo = 1.0
    [run]         duration = 200.0; seed = 0; stop_at_goal = true; record_viser = true;
                  record_mcap = false

Every table is optional except what a choice needs; unknown keys and bad values
are `InputError`s that name the file and the key. Relative paths are relative to
the scenario file. Shipped scenarios: `app/data/scenarios/*.toml`, by name.

A key left out takes the default of the config it sets (`HapticConfig`,
`FeedbackConfig`, `HandleMapping`, `PilotConfig`, `DeviceChoice`); `Scenario`
nests those configs as the engine is built from them.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import ClassVar

from app.control.controllers import DISPLAY_NAMES
from app.control.faults import FAULT_PRESETS, load_faults
from app.control.gains import parse_controller_table
from app.devices.description import PAYLOADS
from app.devices.haptic_device import PERIOD_RANGE_S, PERIOD_SIM_ONLY
from app.errors import InputError
from app.haptics.build import HapticConfig
from app.haptics.signals import (
    WRENCH_COLUMNS,
    BandLimitedRandom,
    Channels,
    Constant,
    Ramp,
    Sine,
    Step,
    read_csv_channels,
)
from app.model.dynamics import NOMINAL_MODELS
from app.session.engine import faults_from
from app.teleop.feedback import FeedbackConfig
from app.teleop.mapping import HandleMapping
from app.teleop.pilot import PilotConfig
from drivers.mightyzap import ECHO_MODES
from sim.table import MAX_DURATION_S, MAX_SEED, Table, load_toml
from sim.world_file import shipped_worlds

OPERATOR_TYPES = ("pilot", "profile", "replay", "none")
BACKENDS = ("sim", "emulated", "real")
SIGNAL_KINDS = ("constant", "step", "ramp", "sine", "random")
# Ranges of a session (one home: the CLI's --duration and --seed use them too).
MIN_DURATION_S = 0.01     # ten ticks at 1 kHz
MAX_WRENCH = 1000.0       # a scripted hand's force [N] or torque [N m]
MAX_SIGNAL_HZ = 500.0     # Nyquist at the 1 kHz haptic rate


@dataclass(frozen=True)
class DeviceChoice:
    backend: str = "sim"
    file: str | None = None
    seed: int | None = None          # default: the run's seed
    leg_noise_counts: float = 0.0
    actuators: str | None = None
    ft: str | None = None
    baud: int | None = None
    calibration: str | None = None
    payload: str | None = None       # "haptic" | "bare"; None: the device file's
    period: float | None = None      # control period [s] (sim only); None: 1 ms
    echo: str = "auto"               # RS-485 adapter echo (real, emulated)
    bus_gaps_ms: tuple[tuple[str, float], ...] = ()  # [hardware] write/read gap, turnaround


@dataclass(frozen=True)
class NoOperator:
    """`type = "none"`: a live hand (the UI's), or nobody at the handle (headless)."""

    type: ClassVar[str] = "none"


@dataclass(frozen=True)
class PilotChoice:
    """`type = "pilot"`: the scripted pilot (`app.teleop.pilot`) drives the course."""

    type: ClassVar[str] = "pilot"
    config: PilotConfig = field(default_factory=PilotConfig)


@dataclass(frozen=True)
class ProfileChoice:
    """`type = "profile"`: a scripted hand wrench over time (base frame) [N, N m]."""

    type: ClassVar[str] = "profile"
    wrench: Channels


@dataclass(frozen=True)
class ReplayChoice:
    """`type = "replay"`: a recorded session's hand input (its directory or operator.npz)."""

    type: ClassVar[str] = "replay"
    session: str


OperatorChoice = NoOperator | PilotChoice | ProfileChoice | ReplayChoice
ScriptedSignal = Constant | Step | Ramp | Sine | BandLimitedRandom   # one [[operator.signal]]


@dataclass(frozen=True)
class Scenario:
    """A whole session. The runtime configs are nested as they are built (`haptic`,
    `mapping`, `feedback`, the operator's `PilotConfig`): each default lives in its
    config class; the scenario adds only what no config holds (the run's length,
    seed and recordings, the world's name, the feedback gain)."""

    name: str = "interactive"
    source: str = "<default>"
    device: DeviceChoice = field(default_factory=DeviceChoice)
    haptic: HapticConfig = field(default_factory=HapticConfig)  # faults start as given
    gains_preset: str = "simulation"   # the label of haptic.gains (the UI shows it)
    world: str = "thesis-course"       # a shipped world's name or a world file
    operator: OperatorChoice = field(default_factory=NoOperator)
    mapping: HandleMapping = field(default_factory=HandleMapping)
    feedback: FeedbackConfig = field(default_factory=FeedbackConfig)
    feedback_gain: float = 1.0         # scales the rendered force (`SessionEngine`)
    duration: float = 200.0            # [s]
    seed: int = 0
    stop_at_goal: bool = True
    record_viser: bool = True
    record_mcap: bool = False          # session.mcap (Foxglove schemas)


def default_scenario() -> Scenario:
    """What `haptic-teleop` with no arguments runs: the thesis world, a live hand."""
    return Scenario()


def shipped_scenarios() -> list[str]:
    folder = resources.files("app") / "data" / "scenarios"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def scenario_path(name_or_path: str | Path) -> Path:
    text = str(name_or_path)
    if text in shipped_scenarios() and not Path(text).exists():
        with resources.as_file(resources.files("app") / "data" / "scenarios" / f"{text}.toml") as p:
            return Path(p)
    return Path(text)


def load_scenario(name_or_path: str | Path) -> Scenario:
    """A shipped scenario by name, or a scenario file; `InputError` on any bad key or value."""
    path = scenario_path(name_or_path)
    return parse_scenario(load_toml(path), base=path.parent)


def _path(table: Table, key: str, base: Path) -> str | None:
    value = table.string(key, None)
    if value is None:
        return None
    p = Path(value)
    return str(p if p.is_absolute() else base / p)


BUS_GAP_KEYS = ("write_gap_ms", "read_gap_ms", "turnaround_ms")


def _bus_gaps(doc: Table) -> tuple[tuple[str, float], ...]:
    """The `[hardware]` bus timing profile [ms]; only the keys given (others: the manual's)."""
    t = doc.table("hardware", {})
    gaps = tuple((key, t.number(key, min=0.0, max=1000.0, unit="ms")) for key in BUS_GAP_KEYS
                 if key in t)
    t.finish()
    return gaps


def parse_scenario(doc: Table, base: Path = Path(".")) -> Scenario:
    """The `Scenario` of a parsed file; `InputError` (file, key, reason) on any bad key."""
    name = doc.string("name", "scenario")
    doc.string("description", "")
    device = _device(doc, base)
    haptic, gains_preset = _haptic(doc, base)
    world = _world(doc.table("world", {}), base)
    operator = _operator(doc.table("operator", {}), base)
    feedback, feedback_gain = _feedback(doc.table("feedback", {}))
    mapping = _mapping(doc.table("mapping", {}))
    d, t = Scenario(), doc.table("run", {})
    scenario = Scenario(
        name=name, source=doc.source, device=device, haptic=haptic, gains_preset=gains_preset,
        world=world, operator=operator, mapping=mapping, feedback=feedback,
        feedback_gain=feedback_gain,
        duration=t.number("duration", d.duration, min=MIN_DURATION_S, max=MAX_DURATION_S,
                          unit="s"),
        seed=t.integer("seed", d.seed, min=0, max=MAX_SEED),
        stop_at_goal=t.boolean("stop_at_goal", d.stop_at_goal),
        record_viser=t.boolean("record_viser", d.record_viser),
        record_mcap=t.boolean("record_mcap", d.record_mcap))
    t.finish()
    doc.finish()
    return scenario


def _device(doc: Table, base: Path) -> DeviceChoice:
    t, d = doc.table("device", {}), DeviceChoice()
    choice = DeviceChoice(
        backend=t.string("backend", d.backend, choices=BACKENDS), file=_path(t, "file", base),
        seed=t.integer("seed", d.seed, min=0, max=MAX_SEED),
        leg_noise_counts=t.number("leg_noise_counts", d.leg_noise_counts, min=0.0, max=1000.0,
                                  unit="counts"),
        actuators=t.string("actuators", d.actuators), ft=t.string("ft", d.ft),
        baud=t.integer("baud", d.baud, min=1200, max=4_000_000),
        calibration=_path(t, "calibration", base),
        payload=t.string("payload", d.payload, choices=PAYLOADS),
        period=t.number("period", d.period, min=PERIOD_RANGE_S[0], max=PERIOD_RANGE_S[1],
                        unit="s"),
        echo=t.string("echo", d.echo, choices=ECHO_MODES),
        bus_gaps_ms=_bus_gaps(doc))
    if choice.period is not None and choice.backend != "sim":
        raise t.error("period", PERIOD_SIM_ONLY)
    t.finish()
    return choice


def _haptic(doc: Table, base: Path) -> tuple[HapticConfig, str]:
    """`[controller]` and `[faults]`: the haptic loop's config (faults from their start)
    and the gains preset's name."""
    d = HapticConfig()
    changes: dict = {}
    gains_preset = Scenario.gains_preset
    if "controller" in doc:
        t = doc.table("controller")
        gains_preset = t.data.get("preset", gains_preset)  # parse_controller_table checks it
        if "nominal" in t or "nominal_file" in t:
            changes["nominal"] = t.string("nominal", d.nominal, choices=NOMINAL_MODELS)
            changes["nominal_file"] = _path(t, "nominal_file", base)
            if (changes["nominal"] == "estimated") != (changes["nominal_file"] is not None):
                raise t.error("nominal_file", 'goes with nominal = "estimated" (the model file '
                                              "of `haptic-teleop identify`), and only with it")
            t = Table({k: v for k, v in t.data.items() if k not in ("nominal", "nominal_file")},
                      t.source, t.prefix)
        choice = parse_controller_table(t, tuple(DISPLAY_NAMES))
        changes["controller"], changes["gains"] = choice.name, choice.gains

    t = doc.table("faults", {})
    preset = t.string("preset", None, choices=tuple(FAULT_PRESETS))
    file = _path(t, "file", base)
    if preset and file:
        raise t.error("file", "give either preset or file, not both")
    faults = load_faults(file) if file else FAULT_PRESETS[preset] if preset else d.faults
    start = t.number("start", None, min=0.0, max=MAX_DURATION_S, unit="s")
    changes["faults"] = faults if start is None else faults_from(faults, start)
    changes["disturbance"] = t.boolean("disturbance", d.disturbance)
    t.finish()
    return dataclasses.replace(d, **changes), gains_preset


def _world(t: Table, base: Path) -> str:
    name, path = t.string("name", None), _path(t, "path", base)
    if name and path:
        raise t.error("path", "give either name or path, not both")
    if name and name not in shipped_worlds():
        raise t.error("name", f"no shipped world {name!r} (shipped: "
                      f"{', '.join(shipped_worlds())}; or give path = \"world.toml\")")
    t.finish()
    return path or name or Scenario.world


def _feedback(t: Table) -> tuple[FeedbackConfig, float]:
    """`[feedback]`: the renderer's config and the gain on its force."""
    d = FeedbackConfig()
    config = dataclasses.replace(
        d, enabled=t.boolean("enabled", d.enabled),
        max_force_n=t.number("max_force", d.max_force_n, positive=True, max=100.0, unit="N"),
        influence_distance_m=t.number("influence_distance", d.influence_distance_m,
                                      positive=True, max=10.0, unit="m"))
    gain = t.number("gain", Scenario.feedback_gain, min=0.0, max=10.0)
    t.finish()
    return config, gain


def _mapping(t: Table) -> HandleMapping:
    """`[mapping]`: one travel for both handle axes [m], the dead zone and the expo."""
    d = HandleMapping()
    travel = t.number("travel", d.travel_x_m, positive=True, max=0.03, unit="m")
    mapping = dataclasses.replace(
        d, travel_x_m=travel, travel_y_m=travel,
        dead_zone=t.number("dead_zone", d.dead_zone, min=0.0, max=0.9),
        expo=t.number("expo", d.expo, min=1.0, max=5.0))
    t.finish()
    return mapping


def _operator(t: Table, base: Path) -> OperatorChoice:
    kind = t.string("type", NoOperator.type, choices=OPERATOR_TYPES)
    choice: OperatorChoice
    if kind == "pilot":
        d = PilotConfig()
        choice = PilotChoice(dataclasses.replace(d, careful=t.boolean("careful", d.careful)))
    elif kind == "profile":
        csv = _path(t, "csv", base)
        signals = t.tables("signal")
        if csv and signals:
            raise t.error("signal", "give either csv or [[operator.signal]] tables, not both")
        if not csv and not signals:
            raise t.error("csv", "a profile needs csv = \"file.csv\" or [[operator.signal]] tables")
        choice = ProfileChoice(read_csv_channels(csv) if csv else _signals(signals))
    elif kind == "replay":
        session = _path(t, "session", base)
        if session is None:
            raise t.error("session", "missing (required): the recorded session's directory")
        choice = ReplayChoice(session)
    else:
        choice = NoOperator()
    t.finish()
    return choice


def _signals(tables: list[Table]) -> Channels:
    channels: list[ScriptedSignal] = [Constant()] * 6
    for s in tables:
        axis = s.string("axis", choices=WRENCH_COLUMNS)
        kind = s.string("kind", choices=SIGNAL_KINDS)
        amplitude = functools.partial(s.number, min=-MAX_WRENCH, max=MAX_WRENCH, unit="N or N m")
        time = functools.partial(s.number, min=0.0, max=MAX_DURATION_S, unit="s")
        hertz = functools.partial(s.number, positive=True, max=MAX_SIGNAL_HZ, unit="Hz")
        sig: ScriptedSignal
        if kind == "constant":
            sig = Constant(amplitude("amplitude"))
        elif kind == "step":
            sig = Step(amplitude("amplitude"), time("t0", 0.0), time("t1", float("inf")))
        elif kind == "ramp":
            t0, t1 = time("t0", 0.0), time("t1")
            if t1 <= t0:
                raise s.error("t1", f"must be after t0 = {t0:g} s, got {t1:g}")
            sig = Ramp(amplitude("amplitude"), t0, t1)
        elif kind == "sine":
            sig = Sine(amplitude("amplitude"), hertz("frequency"),
                       s.number("phase", 0.0, min=-2 * math.pi, max=2 * math.pi, unit="rad"),
                       time("t0", 0.0))
        else:
            sig = BandLimitedRandom(s.number("std", positive=True, max=MAX_WRENCH,
                                             unit="N or N m"),
                                    hertz("bandwidth"), s.integer("seed", 0, min=0, max=MAX_SEED),
                                    t0=time("t0", 0.0))
        s.finish()
        i = WRENCH_COLUMNS.index(axis)
        held = channels[i]
        if not isinstance(held, Constant) or held.level:
            raise s.error("axis", f"axis {axis} already has a signal")
        channels[i] = sig
    return Channels(tuple(channels))


def with_overrides(scenario: Scenario, **changes) -> Scenario:
    """A copy with `changes` (for the CLI's --seed, --duration and the UI)."""
    try:
        return dataclasses.replace(scenario, **changes)
    except TypeError as exc:
        raise InputError(f"scenario: {exc}") from None
