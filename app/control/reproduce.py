"""Reproduction of the thesis's Figure 5 and Tables 2 and 4 (spec Sections 4-6).

- `fig5`: the reaching laws QPRL, DPRL, NRL integrated from s(0) = 10 and 1 with
  the Figure 5 parameters; no plant.
- `table2` (NFTSMC, FTC-NFTSMC1, Proposed FTC) and `table4` (FTC-NFTSMC2-QPRL,
  FTC-NFTSMC2-DPRL, Proposed FTC): the MuJoCo-simulated device tracking eq. 38
  for 20 s at 1 kHz, `simulation` faults from 5 s, f_d on, `simulation` gains,
  starting at rest at home (X_d(0) is 20 mm away in y) or on the trajectory.

Pose for the controller: FK of the encoder readings (4096 counts over the
stroke); MAE (eq. 40) on the plant's true pose.

Nominal model (`nominal`): "rigid-top" (default) is the platform with the F/T
sensor and handle our device carries, lumped as one body centred at P (mass
0.421 kg); "platform" is the thesis's platform alone (0.145 kg). The legs are
in neither: they stay the uncertainty the observers absorb. With "platform" the
plant is ~3x heavier than the model on top of the legs, and with the faults'
lost effectiveness the ESO loops lose stability (see the report of `table2`).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from app.control import reaching_laws as rl
from app.control.tracking import AXES, TrackingResult, eq38, run_tracking

FIG5_PARAMS = {"k1": 3.0, "k2": 4.0, "w1": 0.8, "w2": 1.5, "r": 1.5, "epsilon": 0.1,
               "eta": 0.1, "c": 0.2}
FIG5_THRESHOLDS = (1.0, 0.1, 0.01, 0.001)
FIG5_STARTS = (10.0, 1.0)

TABLES = {
    "table2": ("nftsmc", "ftc-nftsmc1", "proposed"),
    "table4": ("ftc-nftsmc2-qprl", "ftc-nftsmc2-dprl", "proposed"),
}
NAMES = ("fig5", *TABLES)

# Spec Section 6 (thesis Tables 2 and 4), MAE per axis [m, rad].
THESIS_MAE = {
    "NFTSMC": (4.726e-05, 1.383e-04, 4.755e-04, 0.0052, 0.0035, 3.136e-04),
    "FTC-NFTSMC1": (4.754e-06, 6.274e-05, 2.88e-04, 4.233e-04, 4.119e-04, 1.756e-05),
    "Proposed FTC": (2.966e-06, 5.948e-05, 3.179e-04, 3.618e-04, 3.221e-04, 1.374e-05),
    "FTC-NFTSMC2-QPRL": (3.37e-06, 6.08e-05, 3.137e-04, 3.87e-04, 2.48e-04, 1.357e-05),
    "FTC-NFTSMC2-DPRL": (4.686e-06, 8.655e-05, 3.278e-04, 4.046e-04, 4.094e-04, 2.339e-05),
}

FAULT_START = 5.0  # [s], the `simulation` preset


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
    from app.control import reproduce_plots

    t, series, records = fig5_data()
    out.mkdir(parents=True, exist_ok=True)
    (out / "fig5.json").write_text(json.dumps(records, indent=1) + "\n")
    reproduce_plots.plot_fig5(out / "fig5.png", t, series, FIG5_STARTS)
    for s0 in FIG5_STARTS:
        times = {r["law"]: r["time_s"] for r in records
                 if r["s0"] == s0 and r["threshold"] == 0.01}
        log(f"fig5: s(0) = {s0:g}: first |s| < 0.01 at "
            + ", ".join(f"{law} {v:.3f} s" for law, v in times.items()))
    log(f"wrote {out / 'fig5.png'} and {out / 'fig5.json'}")
    return records


# -- Tables 2 and 4 ----------------------------------------------------------------------
@dataclass(frozen=True)
class TableSettings:
    duration: float = 20.0           # [s]
    start: str = "rest"              # "rest" (home) or "on-trajectory" (at X_d(0), at rest)
    nominal: str = "rigid-top"       # "rigid-top" or "platform"
    faults: str = "simulation"
    disturbance: bool = True
    leg_noise_counts: float = 0.0    # encoder noise std [counts]


def nominal_model(desc, kind: str):
    """The controllers' nominal model (see `app.dynamics.nominal_model`)."""
    from app.dynamics import nominal_model as model

    return model(desc, kind)


def run_table_controller(name: str, settings: TableSettings, desc=None,
                         progress: Callable[[float], None] | None = None) -> TrackingResult:
    """One controller of Table 2 or 4 on a fresh simulated device."""
    from app.control.controllers import make_controller
    from app.control.faults import Disturbance, resolve_faults
    from app.control.gains import PRESETS
    from app.device_file import DeviceDescription
    from app.devices.simulated import SimulatedDevice
    from app.kinematics import StewartGeometry

    desc = desc or DeviceDescription.default()
    geometry = StewartGeometry.from_description(desc)
    device = SimulatedDevice(desc, ft_noise=False, leg_noise_counts=settings.leg_noise_counts)
    controller = make_controller(name, PRESETS["simulation"], nominal_model(desc, settings.nominal),
                                 device.period, leg_force_limit=desc.actuator.max_force)
    start = eq38(0.0)[0] if settings.start == "on-trajectory" else None
    return run_tracking(device, controller, geometry, settings.duration,
                        faults=resolve_faults(settings.faults),
                        disturbance=Disturbance(enabled=settings.disturbance),
                        start_pose=start, progress=progress)


def summarize(result: TrackingResult, fault_start: float = FAULT_START) -> dict:
    """The per-controller record of `<table>.json`."""
    return {
        "mae": result.mae(),
        "mae_before_fault": result.mae(t1=fault_start),
        "mae_after_fault": result.mae(t0=fault_start),
        "peak_error_after_fault": result.peak_error(t0=fault_start),
        "max_leg_force_n": float(np.abs(result.tau_applied).max()),
        "saturated_ticks": int(result.saturated.sum()),
    }


def markdown_table(table: str, summaries: dict[str, dict], settings: TableSettings) -> str:
    head = "| controller | source | " + " | ".join(
        f"{a} ({'m' if i < 3 else 'rad'})" for i, a in enumerate(AXES)) + " |"
    lines = [f"# {table}: MAE over 0-{settings.duration:g} s (eq. 40), ours beside the thesis's",
             "", f"Start: {settings.start}; nominal model: {settings.nominal}; faults: "
             f"{settings.faults} from {FAULT_START:g} s; f_d "
             f"{'on' if settings.disturbance else 'off'}; simulation gains; 1 kHz.", "",
             head, "|" + "---|" * (len(AXES) + 2)]
    for name, summ in summaries.items():
        ours = " | ".join(f"{summ['mae'][a]:.3g}" for a in AXES)
        lines.append(f"| {name} | ours | {ours} |")
        if name in THESIS_MAE:
            lines.append(f"| {name} | thesis | "
                         + " | ".join(f"{v:.4g}" for v in THESIS_MAE[name]) + " |")
    lines += ["", "| controller | MAE before fault roll, pitch (rad) | after fault roll, pitch "
              "(rad) | peak error after fault roll, pitch (rad) | max leg force (N) |",
              "|---|---|---|---|---|"]
    for name, summ in summaries.items():
        b, a, p = summ["mae_before_fault"], summ["mae_after_fault"], summ["peak_error_after_fault"]
        lines.append(f"| {name} | {b['roll']:.3g}, {b['pitch']:.3g} | {a['roll']:.3g}, "
                     f"{a['pitch']:.3g} | {p['roll']:.3g}, {p['pitch']:.3g} | "
                     f"{summ['max_leg_force_n']:.3g} |")
    return "\n".join(lines) + "\n"


def reproduce_table(table: str, out: Path, settings: TableSettings | None = None,
                    log: Callable[[str], None] = print,
                    progress: Callable[[str, float, float], None] | None = None) -> dict:
    """Run the table's controllers; write `<table>.json`, `<table>.md` and the figures."""
    from app.control import reproduce_plots

    settings = settings or TableSettings()
    out.mkdir(parents=True, exist_ok=True)
    results, summaries = {}, {}
    for name in TABLES[table]:
        def report(t: float, _name=name) -> None:
            if progress is not None:
                progress(_name, t, settings.duration)
        r = run_table_controller(name, settings, progress=report)
        results[r.controller] = r
        summaries[r.controller] = summarize(r)
        m = summaries[r.controller]["mae"]
        log(f"{table}: {r.controller:17s} MAE " + ", ".join(f"{a} {m[a]:.3g}" for a in AXES))
    doc = {"controllers": summaries,
           "settings": {"duration_s": settings.duration, "start": settings.start,
                        "nominal": settings.nominal, "faults": settings.faults,
                        "fault_start_s": FAULT_START, "disturbance": settings.disturbance,
                        "period_s": 0.001}}
    (out / f"{table}.json").write_text(json.dumps(doc, indent=1) + "\n")
    (out / f"{table}.md").write_text(markdown_table(table, summaries, settings))
    figures = reproduce_plots.plot_table(out, table, results)
    log(f"wrote {out / (table + '.json')}, {out / (table + '.md')}, "
        + ", ".join(str(f) for f in figures))
    return doc


def progress_printer(stream) -> Callable[[str, float, float], None]:
    """A progress callback writing one updating line per controller to `stream` (a tty)."""
    def show(name: str, t: float, duration: float) -> None:
        end = "\n" if t >= duration else ""
        done = int(round(20 * t / duration)) if duration > 0 else 20
        stream.write(f"\r  {name:17s} [{'#' * done}{'.' * (20 - done)}] "
                     f"{t:5.1f}/{duration:g} s{end}")
        stream.flush()
    return show
