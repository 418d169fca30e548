"""The Markdown of `reproduce table2|4|6|8` and the study of where an axis exceeds the thesis.

`markdown_table(table, doc)` renders the `<table>.json` document: MAE per axis
beside the thesis's (and their ratio), the metrics of `app.control.metrics`,
what they say about the thesis's two qualitative claims (the NRL chatters less
than QPRL/DPRL; ESO2 peaks less than ESO1), before/after-fault figures, and,
for the simulation tables on the bare plant, `sensitivity`: Proposed FTC rerun
with one cause removed at a time (encoder quantization, f_d, the sample time,
the faults, the start off the trajectory), so each axis above the thesis says what it is made of.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from app.haptics.tracking import AXES

if TYPE_CHECKING:
    from app.devices.description import DeviceDescription
    from app.devices.haptic_device import HapticDevice
    from app.reproduce.tables import TableSettings, TableSpec

QUANTIZATION_FREE_COUNTS = 2**24   # encoder counts over the stroke: ~5 nm steps
FINE_PERIOD_S = 0.0005             # the sample-time variant [s]


def _f(v: float | None, fmt: str = ".3g") -> str:
    return "-" if v is None else format(v, fmt)


def _mae_rows(name: str, summ: dict, thesis: tuple | None) -> list[str]:
    ours = summ["mae"]
    rows = [f"| {name} | ours | " + " | ".join(_f(ours[a]) for a in AXES) + " |"]
    if thesis is not None:
        rows.append(f"| {name} | thesis | " + " | ".join(f"{v:.4g}" for v in thesis) + " |")
        rows.append(f"| {name} | ours / thesis | " + " | ".join(
            "-" if ours[a] is None else f"{ours[a] / v:.2f}" for a, v in zip(AXES, thesis))
            + " |")
    return rows


def _mae_table(controllers: dict[str, dict], thesis: dict) -> list[str]:
    head = "| controller | source | " + " | ".join(
        f"{a} ({'m' if i < 3 else 'rad'})" for i, a in enumerate(AXES)) + " |"
    lines = [head, "|" + "---|" * (len(AXES) + 2)]
    for name, summ in controllers.items():
        lines += _mae_rows(name, summ, thesis.get(name))
    return lines


def _metrics_table(controllers: dict[str, dict]) -> list[str]:
    lines = ["| controller | chattering (N/s) | RMS leg force (N) | max leg force (N) | "
             "reaching time (s) | ESO peak (per s^2) | outcome |",
             "|---|---|---|---|---|---|---|"]
    for name, s in controllers.items():
        reach = s["reaching_time_s"]
        reach_text = "not within the run" if reach is None and s["chattering_n_per_s"] \
            is not None else _f(reach)
        lines.append(f"| {name} | {_f(s['chattering_n_per_s'])} | {_f(s['rms_tau_n'])} | "
                     f"{_f(s['max_tau_n'])} | {reach_text} | {_f(s['eso_peak'])} | "
                     f"{s['outcome']} |")
    return lines


def _compare(a: float, b: float, tol: float = 0.02) -> str:
    """How a compares with b: "less", "more", or "about equal" within `tol` relative."""
    if a < (1 - tol) * b:
        return "less"
    return "more" if a > (1 + tol) * b else "about equal"


def claims(controllers: dict[str, dict]) -> list[str]:
    """What the numbers say about the thesis's chattering, reaching and peaking claims."""
    out = []
    def ok(name: str) -> bool:
        return name in controllers and controllers[name]["chattering_n_per_s"] is not None
    nrl = "Proposed FTC"
    others = [n for n in ("FTC-NFTSMC2-QPRL", "FTC-NFTSMC2-DPRL") if ok(n)]
    if ok(nrl) and others:
        c = {n: controllers[n]["chattering_n_per_s"] for n in (nrl, *others)}
        verdicts = {n: _compare(c[nrl], c[n]) for n in others}
        verdict = ("holds" if set(verdicts.values()) == {"less"} else "does not hold")
        out.append("- The NRL chatters less than QPRL/DPRL (thesis claim): " + verdict
                   + " here: " + ", ".join(f"{n} {v:.3g} N/s" for n, v in c.items()) + " ("
                   + ", ".join(f"{verdicts[n]} than {n}" for n in others) + ", 2 % tolerance).")
        r = {n: controllers[n]["reaching_time_s"] for n in (nrl, *others)}
        if r[nrl] is not None:
            faster = all(v is None or r[nrl] < v for n, v in r.items() if n != nrl)
            out.append("- The NRL reaches the surface first (thesis claim): "
                       + ("holds" if faster else "does not hold") + " here: "
                       + ", ".join(f"{n} {_f(v)} s" for n, v in r.items()) + ".")
    if ok(nrl) and ok("FTC-NFTSMC1"):
        p2, p1 = controllers[nrl]["eso_peak"], controllers["FTC-NFTSMC1"]["eso_peak"]
        if not (p1 and p2):
            out.append("- ESO2 peaks less than ESO1 after the fault onset (thesis claim): cannot "
                       "be judged here, a run stopped before the fault (see the outcome).")
            return out
        verdict = "holds" if _compare(p2, p1) == "less" else "does not hold"
        out.append(f"- ESO2 peaks less than ESO1 after the fault onset (thesis claim): {verdict}"
                   f" here: max |x3_hat| in the 0.5 s after it {p2:.4g} (ESO2, Proposed FTC) "
                   f"against {p1:.4g} (ESO1, FTC-NFTSMC1), 2 % tolerance.")
    return out


def markdown_table(table: str, doc: dict) -> str:
    from app.reproduce.tables import THESIS_MAE

    st = doc["settings"]
    hardware = doc["thesis_source"] == "experiment"
    thesis = THESIS_MAE[doc["thesis_source"]]
    vs = ("**simulation against hardware**: the thesis's numbers are from its real "
          "device" if hardware else "the thesis's numbers are from its simulation")
    lines = [f"# {table}: MAE over 0-{st['duration_s']:g} s (eq. 40), ours beside the thesis's",
             "", f"Ours: simulated `{doc['plant']}` plant, nominal model `{st['nominal']}`, "
             f"start {st['start']}, faults `{st['faults']}` from "
             f"{', '.join(f'{t:g}' for t in st['fault_onsets_s']) or '-'} s, f_d "
             f"{'on' if st['disturbance'] else 'off'}, `{doc['gains']}` gains, 1 kHz; {vs}.",
             "", *_mae_table(doc["controllers"], thesis), "",
             "## Metrics (docs/metrics.md)", "", *_metrics_table(doc["controllers"]), "",
             *claims(doc["controllers"])]
    for gains, controllers in doc["other_gains"].items():
        lines += ["", f"## With the `{gains}` gains", "", *_mae_table(controllers, thesis), "",
                  *_metrics_table(controllers), "", *claims(controllers)]
    lines += ["", "## Before and after the fault", "",
              "| controller | MAE before fault roll, pitch (rad) | after fault roll, pitch "
              "(rad) | peak error after fault roll, pitch (rad) | max leg force (N) |",
              "|---|---|---|---|---|"]
    for name, s in doc["controllers"].items():
        b, a, p = s["mae_before_fault"], s["mae_after_fault"], s["peak_error_after_fault"]
        lines.append(f"| {name} | {_f(b['roll'])}, {_f(b['pitch'])} | {_f(a['roll'])}, "
                     f"{_f(a['pitch'])} | {_f(p['roll'])}, {_f(p['pitch'])} | "
                     f"{_f(s['max_leg_force_n'])} |")
    if "sensitivity" in doc:
        lines += ["", *sensitivity_markdown(doc["sensitivity"], doc["controllers"], thesis)]
    return "\n".join(lines) + "\n"


# -- where an axis stays above the thesis ------------------------------------------------
def sensitivity(settings: TableSettings, spec: TableSpec, log: Callable[[str], None] = print,
                progress: Callable[[str, float, float], None] | None = None,
                name: str = "proposed") -> dict[str, dict[str, float]]:
    """MAE per axis of `name` with one cause removed at a time (the table's setup otherwise)."""
    from dataclasses import replace

    from app.devices.simulated import SimulatedDevice
    from app.reproduce.tables import plant_description, run_table_controller, with_counts
    from sim.mujoco_device import MujocoDevice

    desc = plant_description(settings.plant)
    fine_dev = SimulatedDevice(desc, ft_noise=False)
    # the sample-time variant: the same device on a finer physics and control period
    fine_dev.plant = MujocoDevice(desc, ft_noise=False, timestep=FINE_PERIOD_S)
    fine_dev.period = FINE_PERIOD_S
    # label -> (settings, description, device) of the run; None: the table's own
    variants: dict[str, tuple[TableSettings, DeviceDescription | None, HapticDevice | None]] = {
        "no encoder quantization": (settings, with_counts(desc, QUANTIZATION_FREE_COUNTS), None),
        "f_d off": (replace(settings, disturbance=False), None, None),
        f"{FINE_PERIOD_S * 1000:g} ms sample time": (settings, None, fine_dev),
        "no faults": (replace(settings, faults="none"), None, None),
        "start on the trajectory": (replace(settings, start="on-trajectory"), None, None),
    }
    out = {}
    for label, (st, variant_desc, device) in variants.items():
        def report(t: float, _label: str = label, _duration: float = st.duration) -> None:
            if progress is not None:
                progress(f"why: {_label}"[:17], t, _duration)
        r = run_table_controller(name, st, desc=variant_desc, gains=spec.gains[0],
                                 disturbance=spec.disturbance, device=device, progress=report)
        out[label] = r.mae()
        log(f"  sensitivity ({label}): " + ", ".join(f"{a} {v:.3g}" for a, v in out[label].items()))
    return out


def sensitivity_markdown(study: dict[str, dict[str, float]], controllers: dict[str, dict],
                         thesis: dict) -> list[str]:
    name = "Proposed FTC"
    ours, ref = controllers[name]["mae"], dict(zip(AXES, thesis[name]))
    above = [a for a in AXES if ours[a] is not None and ours[a] > ref[a]]
    lines = [f"## Where {name} stays above the thesis, and why", "",
             f"Axes above the thesis's simulation: {', '.join(above) or 'none'}. {name} "
             "rerun with one cause removed at a time:", "",
             "| variant | " + " | ".join(AXES) + " |", "|" + "---|" * (len(AXES) + 1),
             "| as run | " + " | ".join(_f(ours[a]) for a in AXES) + " |",
             "| thesis | " + " | ".join(f"{ref[a]:.4g}" for a in AXES) + " |"]
    for label, mae in study.items():
        lines.append(f"| {label} | " + " | ".join(_f(mae[a]) for a in AXES) + " |")
    lines.append("")
    for a in above:
        shares = {label: 1.0 - mae[a] / ours[a] for label, mae in study.items()}
        best = max(shares, key=shares.__getitem__)
        parts = ", ".join(f"{label} {100 * s:+.0f} %" for label, s in shares.items())
        below = [label for label, mae in study.items() if mae[a] <= ref[a]]
        lines.append(f"- {a}: change of the MAE when removing each cause: {parts} (reduction "
                     f"positive). The largest share: {best}; "
                     + (f"at or below the thesis with: {', '.join(below)}." if below
                        else "no single cause brings it to the thesis's value."))
    return lines
