"""Reproduction of the thesis's Figure 5 and Tables 2, 4, 6 and 8 (docs/reproduce.md).

- `fig5`: the reaching laws QPRL, DPRL, NRL integrated from s(0) = 10 and 1 with
  the Figure 5 parameters; no plant.
- `table2` (NFTSMC, FTC-NFTSMC1, Proposed FTC) and `table4` (FTC-NFTSMC2-QPRL,
  FTC-NFTSMC2-DPRL, Proposed FTC): the MuJoCo-simulated device tracking eq. 38
  for 20 s at 1 kHz, `simulation` faults from 5 s, f_d on, `simulation` gains.
- `table6`, `table8`: the same controllers with the experiment's setup as far as
  the thesis states it (Table 5/7 gains, eq. 38, the `simulation` faults from
  5 s, no injected f_d), in simulation; printed beside the thesis's hardware
  numbers. Run with the `experiment` gains and with `experiment-adjusted`.
- Every table also runs the outside baselines `computed-torque` and
  `super-twisting` (app/control/baselines.py).

Plant (`plant`): "bare" is the thesis's simulated platform (no sensor or handle,
real legs) with the nominal model of Table 1 (`platform`), the default;
"haptic" carries our F/T sensor and handle, with the `rigid-top` model.

Pose for the controller: FK of the encoder readings (4096 counts over the
stroke); MAE (eq. 40) on the plant's true pose. Each run also reports the
metrics of `app.control.metrics` and an outcome.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, TextIO

import numpy as np

from app.control import reaching_laws as rl
from app.control.metrics import json_safe, onsets_of
from app.errors import HapticTeleopError, Interrupted
from app.haptics.tracking import AXES, TrackingResult, eq38, run_tracking

if TYPE_CHECKING:
    from app.devices.description import DeviceDescription
    from app.devices.haptic_device import HapticDevice
    from app.model.dynamics import NominalModel

FIG5_PARAMS = {"k1": 3.0, "k2": 4.0, "w1": 0.8, "w2": 1.5, "r": 1.5, "epsilon": 0.1,
               "eta": 0.1, "c": 0.2}
FIG5_THRESHOLDS = (1.0, 0.1, 0.01, 0.001)
FIG5_STARTS = (10.0, 1.0)

BASELINE_NAMES = ("computed-torque", "super-twisting")


@dataclass(frozen=True)
class TableSpec:
    """What one table runs: controllers, gain presets (the first is the table's own),
    f_d, and which of the thesis's results it is compared with."""

    controllers: tuple[str, ...]
    gains: tuple[str, ...]
    disturbance: bool
    source: str  # "simulation" or "experiment" (hardware) numbers of the thesis


_T2 = ("nftsmc", "ftc-nftsmc1", "proposed", *BASELINE_NAMES)
_T4 = ("ftc-nftsmc2-qprl", "ftc-nftsmc2-dprl", "proposed", *BASELINE_NAMES)
TABLES = {
    "table2": TableSpec(_T2, ("simulation",), True, "simulation"),
    "table4": TableSpec(_T4, ("simulation",), True, "simulation"),
    "table6": TableSpec(_T2, ("experiment", "experiment-adjusted"), False, "experiment"),
    "table8": TableSpec(_T4, ("experiment", "experiment-adjusted"), False, "experiment"),
}
NAMES = ("fig5", *TABLES)
PLANTS = ("bare", "haptic")
DEFAULT_NOMINAL = {"bare": "platform", "haptic": "rigid-top"}

# The thesis's Tables 2, 4 (simulation) and 6, 8 (hardware), MAE per axis [m, rad].
THESIS_MAE = {
    "simulation": {
        "NFTSMC": (4.726e-05, 1.383e-04, 4.755e-04, 0.0052, 0.0035, 3.136e-04),
        "FTC-NFTSMC1": (4.754e-06, 6.274e-05, 2.88e-04, 4.233e-04, 4.119e-04, 1.756e-05),
        "Proposed FTC": (2.966e-06, 5.948e-05, 3.179e-04, 3.618e-04, 3.221e-04, 1.374e-05),
        "FTC-NFTSMC2-QPRL": (3.37e-06, 6.08e-05, 3.137e-04, 3.87e-04, 2.48e-04, 1.357e-05),
        "FTC-NFTSMC2-DPRL": (4.686e-06, 8.655e-05, 3.278e-04, 4.046e-04, 4.094e-04, 2.339e-05),
    },
    "experiment": {
        "NFTSMC": (0.0036, 0.0044, 0.0027, 0.0071, 0.0101, 0.0199),
        "FTC-NFTSMC1": (0.0021, 0.0019, 0.0023, 0.005, 0.0064, 0.0096),
        "Proposed FTC": (0.0018, 0.0014, 0.0021, 0.0046, 0.0052, 0.0074),
        "FTC-NFTSMC2-QPRL": (0.0018, 0.0017, 0.0022, 0.0051, 0.0065, 0.0095),
        "FTC-NFTSMC2-DPRL": (0.0021, 0.0017, 0.0021, 0.0057, 0.0059, 0.0099),
    },
}

FAULT_START = 5.0  # [s], the `simulation` preset
# A run "lost track" when a peak error exceeds twice the reference's amplitude.
LOST_TRACK = np.array([0.04, 0.04, 0.04, 2 * math.pi / 36, 2 * math.pi / 60, 2 * math.pi / 45])


# -- Figure 5 ----------------------------------------------------------------------------
def fig5_laws() -> dict[str, Callable]:
    p = FIG5_PARAMS
    return {
        "QPRL": lambda s: rl.qprl(s, p["k1"], p["k2"], p["w1"]),
        "DPRL": lambda s: rl.dprl(s, p["k1"], p["k2"], p["w1"], p["w2"]),
        "NRL": lambda s: rl.nrl(s, p["k1"], p["k2"], p["epsilon"], p["c"], p["eta"], p["r"]),
    }


def fig5_data(duration: float = 4.0, dt: float = 1e-3) -> tuple[np.ndarray, dict, list[dict]]:
    """(t, {law: s (n, 2) for the two starts}, records of the first time |s| < threshold)."""
    series, records = {}, []
    for law, rate in fig5_laws().items():
        t, s = rl.integrate(rate, np.array(FIG5_STARTS), duration, dt)
        series[law] = s
        for j, s0 in enumerate(FIG5_STARTS):
            for thr in FIG5_THRESHOLDS:
                records.append({"law": law, "s0": s0, "threshold": thr,
                                "time_s": rl.first_time_below(t, s[:, j], thr)})
    return t, series, records


def reproduce_fig5(out: Path, log: Callable[[str], None] = print) -> list[dict]:
    from app.reproduce import plots as figures
    from app.reproduce.timeseries import write_timeseries

    t, series, records = fig5_data()
    out.mkdir(parents=True, exist_ok=True)
    (out / "fig5.json").write_text(json.dumps(records, indent=1) + "\n")
    figures.plot_fig5(out / "fig5.png", t, series, FIG5_STARTS)
    cols = {"t_s": t}
    for law, s in series.items():
        for j, s0 in enumerate(FIG5_STARTS):
            cols[f"s_{law}_from_{s0:g}"] = s[:, j]
    ts = write_timeseries(out, "fig5", [({}, cols)])
    for s0 in FIG5_STARTS:
        times = {r["law"]: r["time_s"] for r in records
                 if r["s0"] == s0 and r["threshold"] == 0.01}
        log(f"fig5: s(0) = {s0:g}: first |s| < 0.01 at "
            + ", ".join(f"{law} {v:.3f} s" for law, v in times.items()))
    log(f"wrote {out / 'fig5.png'}, {out / 'fig5.json'}, {ts}")
    return records


# -- Tables 2, 4, 6, 8 -------------------------------------------------------------------
@dataclass(frozen=True)
class TableSettings:
    duration: float = 20.0           # [s]
    start: str = "rest"              # "rest" (home) or "on-trajectory" (at X_d(0), at rest)
    plant: str = "bare"              # "bare" (the thesis's platform) or "haptic"
    nominal: str | None = None       # None: DEFAULT_NOMINAL of the plant
    nominal_file: str | None = None  # model file of nominal = "estimated" (`identify`)
    faults: str = "simulation"
    disturbance: bool | None = None  # None: the table's own (on for 2, 4; off for 6, 8)
    leg_noise_counts: float = 0.0    # encoder noise std [counts]
    sensitivity: bool = True         # table2/4: rerun Proposed FTC to explain its excess
    plots: bool = True               # write the PNG figures

    @property
    def nominal_model(self) -> str:
        return self.nominal or DEFAULT_NOMINAL[self.plant]


def nominal_model(desc: DeviceDescription, kind: str,
                  model_file: str | None = None) -> NominalModel:
    """The controllers' nominal model (see `app.model.dynamics.nominal_model`)."""
    from app.model.dynamics import nominal_model as model

    return model(desc, kind, model_file=model_file)


def plant_description(plant: str, desc: DeviceDescription | None = None) -> DeviceDescription:
    """The default (or given) device description carrying `plant`'s payload."""
    from app.devices.description import DeviceDescription

    return (desc or DeviceDescription.default()).with_payload(plant)


def run_table_controller(name: str, settings: TableSettings,
                         desc: DeviceDescription | None = None, gains: str = "simulation",
                         disturbance: bool = True, device: HapticDevice | None = None,
                         progress: Callable[[float], None] | None = None) -> TrackingResult:
    """One controller of a table on a fresh simulated device (or `device`, reset here).

    desc: device description, by default the thesis device with `settings.plant`'s
    payload; disturbance: f_d when `settings.disturbance` is None.
    """
    from app.control.controllers import make_controller
    from app.control.faults import Disturbance, resolve_faults
    from app.control.gains import GAIN_PRESETS
    from app.devices.simulated import SimulatedDevice

    desc = desc or plant_description(settings.plant)
    geometry = desc.geometry()
    if device is None:
        device = SimulatedDevice(desc, ft_noise=False, leg_noise_counts=settings.leg_noise_counts)
    model = nominal_model(desc, settings.nominal_model, settings.nominal_file)
    controller = make_controller(name, GAIN_PRESETS[gains], model, device.period,
                                 leg_force_limit=desc.actuator.max_force)
    start = eq38(0.0)[0] if settings.start == "on-trajectory" else None
    fd = disturbance if settings.disturbance is None else settings.disturbance
    return run_tracking(device, controller, geometry, settings.duration,
                        faults=resolve_faults(settings.faults),
                        disturbance=Disturbance(enabled=fd), start_pose=start, progress=progress)


def outcome(result: TrackingResult) -> str:
    """The run's own outcome ("ok" or the safe stop), else "lost track: ..." when a peak
    error passes LOST_TRACK; saturation noted."""
    peak = np.abs(result.error).max(axis=0)
    over = np.flatnonzero(peak > LOST_TRACK)
    text = result.outcome if result.outcome != "ok" or not over.size else \
        "lost track: peak error " + ", ".join(f"{AXES[i]} {peak[i]:.3g}" for i in over)
    sat = int(result.saturated.sum())
    return text if not sat else f"{text}; a leg saturated on {sat} ticks"


def summarize(result: TrackingResult, fault_start: float = FAULT_START,
              fault_onsets: tuple[float, ...] | None = None) -> dict:
    """The per-controller record of `<table>.json`."""
    onsets = (fault_start,) if fault_onsets is None else fault_onsets
    return {
        "mae": result.mae(),
        "mae_before_fault": result.mae(t1=fault_start),
        "mae_after_fault": result.mae(t0=fault_start),
        "peak_error_after_fault": result.peak_error(t0=fault_start),
        "max_leg_force_n": float(np.abs(result.tau_applied).max()),
        "saturated_ticks": int(result.saturated.sum()),
        **json_safe(result.metrics(onsets)),
        "outcome": outcome(result),
    }


def failed_summary(message: str) -> dict:
    """The record of a run that stopped with an error (no figures)."""
    from app.control.metrics import METRIC_KEYS

    nothing = dict.fromkeys(AXES)
    return {"mae": nothing, "mae_before_fault": nothing, "mae_after_fault": nothing,
            "peak_error_after_fault": nothing, "max_leg_force_n": None, "saturated_ticks": None,
            **dict.fromkeys(METRIC_KEYS), "outcome": f"failed: {message}"}


def reproduce_table(table: str, out: Path, settings: TableSettings | None = None,
                    log: Callable[[str], None] = print,
                    progress: Callable[[str, float, float], None] | None = None) -> dict:
    """Run the table's controllers; write `<table>.json`, `<table>.md`, the time series and
    the figures."""
    from app.control.controllers import DISPLAY_NAMES
    from app.control.faults import resolve_faults
    from app.reproduce import plots as figures
    from app.reproduce.report import markdown_table, sensitivity
    from app.reproduce.timeseries import tracking_columns, write_timeseries

    settings = settings or TableSettings()
    spec = TABLES[table]
    out.mkdir(parents=True, exist_ok=True)
    onsets = onsets_of(resolve_faults(settings.faults))
    fault_start = min(onsets, default=settings.duration)
    by_gains: dict[str, dict[str, dict]] = {}
    results: dict[str, TrackingResult] = {}
    blocks = []
    for gains in spec.gains:
        summaries = by_gains.setdefault(gains, {})
        for name in spec.controllers:
            label = DISPLAY_NAMES[name] if gains == spec.gains[0] else \
                f"{DISPLAY_NAMES[name]} ({gains})"
            seen = [0.0]

            def report(t: float, _label: str = label, _seen: list[float] = seen) -> None:
                _seen[0] = t
                if progress is not None:
                    progress(_label, t, settings.duration)
            try:
                r = run_table_controller(name, settings, gains=gains,
                                         disturbance=spec.disturbance, progress=report)
            except Interrupted:
                raise
            except HapticTeleopError as exc:  # the run diverged: FK, a singular Jacobian
                if progress is not None:
                    progress(label, settings.duration, settings.duration)
                summaries[DISPLAY_NAMES[name]] = failed_summary(
                    f"{exc} (after about {seen[0]:.0f} s)")
                log(f"{table}: {label:17s} failed: {exc}")
                continue
            summaries[r.controller] = summarize(r, fault_start, onsets)
            if gains == spec.gains[0]:
                results[r.controller] = r
            blocks.append(({"controller": r.controller, "gains": gains},
                           tracking_columns(r)))
            m = summaries[r.controller]["mae"]
            log(f"{table}: {label:17s} MAE " + ", ".join(f"{a} {m[a]:.3g}" for a in AXES))
    why = None
    if settings.sensitivity and spec.source == "simulation" and settings.plant == "bare":
        why = sensitivity(settings, spec, log=log, progress=progress)
    doc = {"plant": settings.plant,
           "gains": spec.gains[0],
           "controllers": by_gains[spec.gains[0]],
           "other_gains": {g: s for g, s in by_gains.items() if g != spec.gains[0]},
           "thesis_source": spec.source,
           "settings": {"duration_s": settings.duration, "start": settings.start,
                        "plant": settings.plant, "nominal": settings.nominal_model,
                        "faults": settings.faults, "fault_onsets_s": list(onsets),
                        "disturbance": spec.disturbance if settings.disturbance is None
                        else settings.disturbance, "period_s": 0.001}}
    if why is not None:
        doc["sensitivity"] = why
    (out / f"{table}.json").write_text(json.dumps(doc, indent=1) + "\n")
    (out / f"{table}.md").write_text(markdown_table(table, doc))
    files = [out / f"{table}.json", out / f"{table}.md"]
    if blocks:
        files.append(write_timeseries(out, table, blocks))
    if results and settings.plots:
        files += figures.plot_table(out, table, results)
    log("wrote " + ", ".join(str(f) for f in files))
    return doc


def with_counts(desc: DeviceDescription, counts: int) -> DeviceDescription:
    """`desc` with `counts` encoder counts over the stroke (a quantization study)."""
    return replace(desc, actuator=replace(desc.actuator, position_counts=counts))


def progress_printer(stream: TextIO) -> Callable[[str, float, float], None]:
    """A progress callback writing one updating line per controller to `stream` (a tty)."""
    def show(name: str, t: float, duration: float) -> None:
        end = "\n" if t >= duration else ""
        done = int(round(20 * t / duration)) if duration > 0 else 20
        stream.write(f"\r  {name:17s} [{'#' * done}{'.' * (20 - done)}] "
                     f"{t:5.1f}/{duration:g} s{end}")
        stream.flush()
    return show
