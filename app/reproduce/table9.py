"""Reproduction of the thesis's Table 9 and Figure 20: the haptic device under the `haptic` faults.

A seeded random operator moves the handle through the virtual hand, which
pushes it physically in the MuJoCo plant as a real hand does (swings of about
+-10 mm in x and y, about 8 N at K = 800); the `haptic` faults start at 10 s;
30 s per controller. MAE of the platform (FK of the encoder readings, as the
device measures itself) against the admittance reference, in x and y, and the
metrics of `app.control.metrics` (docs/metrics.md).

Gain presets, each for the three thesis controllers and the two baselines:
- `simulation` (Tables 1, 3);
- `experiment` (Table 5) as the thesis ran it. On this force-controlled plant at
  1 kHz its observer controllers need about k2 mu^2 < 1 (a linearized ESO +
  NFTSMC loop; 400 * 0.09^2 = 3.2), so they end in a safe stop. That condition
  does not concern NFTSMC, which has no observer: it stops because the preset's
  velocity filter follows mu to 90 ms; with a 5-10 ms filter it completes.
- `experiment-adjusted`: Table 5 with mu = 0.01 and so a 10 ms velocity filter.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from app.control.controllers import DISPLAY_NAMES
from app.control.faults import FAULT_PRESETS
from app.control.gains import GAIN_PRESETS
from app.control.metrics import json_safe, onsets_of, signal_metrics
from app.devices.description import DeviceDescription
from app.devices.simulated import SimulatedDevice
from app.haptics.build import HapticConfig, build_loop
from app.haptics.operators import HandConfig, VirtualHand
from app.haptics.signals import BandLimitedRandom, Channels, Constant

CONTROLLERS = ("nftsmc", "ftc-nftsmc1", "proposed", "computed-torque", "super-twisting")
GAIN_SETS = ("simulation", "experiment", "experiment-adjusted")
THESIS = {"NFTSMC": (0.0026, 0.0024), "FTC-NFTSMC1": (0.0016, 0.0014),
          "Proposed FTC": (0.0015, 0.0012)}
FAULT_START = 10.0  # [s]


@dataclass(frozen=True)
class Table9Settings:
    duration: float = 30.0          # [s]
    seed: int = 9
    target_std: float = 0.0065      # hand target std per axis [m]: handle swings about +-10 mm
    bandwidth: float = 0.4          # of the hand's random motion [Hz]
    nominal: str = "identified"
    plant: str = "haptic"           # "haptic" (sensor and handle on the platform) or "bare"
    nominal_file: str | None = None  # model file of nominal = "estimated" (`identify`)


def operator(settings: Table9Settings) -> VirtualHand:
    x = BandLimitedRandom(settings.target_std, settings.bandwidth, seed=settings.seed)
    y = BandLimitedRandom(settings.target_std, settings.bandwidth, seed=settings.seed + 1)
    return VirtualHand(Channels((x, y) + (Constant(),) * 4), HandConfig())


@dataclass(frozen=True)
class Table9Run:
    name: str
    gains: str
    t: np.ndarray            # (n,) [s]
    pose_xy: np.ndarray      # (n, 2) measured platform x, y offsets [m]
    ref_xy: np.ndarray       # (n, 2) admittance reference offsets [m]
    tau_max: float           # largest commanded leg force [N]
    outcome: str
    tau: np.ndarray          # (n, 6) commanded leg forces [N]
    s: np.ndarray            # (n, 6) sliding variables
    x3_hat: np.ndarray       # (n, 6) lumped-disturbance estimates

    def summary(self) -> dict:
        err = np.abs(self.ref_xy - self.pose_xy)
        after = self.t >= FAULT_START
        def mean(a: np.ndarray) -> float | None:
            return float(np.mean(a)) if len(a) else None
        metrics = signal_metrics(self.t, self.tau, self.s, self.x3_hat,
                                 onsets_of(FAULT_PRESETS["haptic"]))
        return {"mae_x": mean(err[:, 0]), "mae_y": mean(err[:, 1]),
                "mae_x_after_fault": mean(err[after, 0]),
                "mae_y_after_fault": mean(err[after, 1]),
                "max_leg_force_n": self.tau_max, **json_safe(metrics), "outcome": self.outcome,
                "simulated_s": float(self.t[-1]) if len(self.t) else 0.0}

    def columns(self) -> dict[str, np.ndarray]:
        """The run's time series for `<out>/table9_timeseries.*`."""
        cols = {"t_s": self.t, "pose_x_m": self.pose_xy[:, 0], "pose_y_m": self.pose_xy[:, 1],
                "ref_x_m": self.ref_xy[:, 0], "ref_y_m": self.ref_xy[:, 1]}
        for j in range(6):
            cols[f"tau_command_{j + 1}_n"] = self.tau[:, j]
        for name, arr in (("s", self.s), ("x3_hat", self.x3_hat)):
            for j, a in enumerate(("x", "y", "z", "roll", "pitch", "yaw")):
                cols[f"{name}_{a}"] = arr[:, j]
        return cols


def run_one(name: str, gains: str, settings: Table9Settings,
            desc: DeviceDescription | None = None,
            progress: Callable[[str, float, float], None] | None = None) -> Table9Run:
    desc = (desc or DeviceDescription.default()).with_payload(settings.plant)
    device = SimulatedDevice(desc, seed=settings.seed)
    config = HapticConfig(controller=name, gains=GAIN_PRESETS[gains],
                          faults=FAULT_PRESETS["haptic"], nominal=settings.nominal,
                          nominal_file=settings.nominal_file)
    loop = build_loop(device, desc, config, operator=operator(settings))
    loop.reset()
    n = int(round(settings.duration / loop.dt))
    t, pose, ref, tau_max = np.empty(n), np.empty((n, 2)), np.empty((n, 2)), 0.0
    tau, sv, x3 = np.zeros((n, 6)), np.zeros((n, 6)), np.zeros((n, 6))
    label = f"{DISPLAY_NAMES[name]} ({gains})"
    home = loop.geometry.home[:2]
    k = 0
    for k in range(n):
        s = loop.tick()
        if not loop.safety.running:
            break
        t[k], pose[k], ref[k] = s.t, s.pose[:2] - home, s.reference.pose[:2] - home
        tau[k] = s.tau_command
        if s.control is not None:
            sv[k], x3[k] = s.control.s, s.control.x3_hat
        tau_max = max(tau_max, float(np.max(np.abs(s.tau_command))))
        if progress and k % 1000 == 0:
            progress(label, s.t, settings.duration)
    else:
        k = n
    if progress:
        progress(label, settings.duration, settings.duration)
    outcome = "ok" if loop.safety.running else f"safe-stop: {loop.safety.events[0].reason}" \
        f" at {loop.safety.events[0].time:.2f} s"
    return Table9Run(DISPLAY_NAMES[name], gains, t[:k], pose[:k], ref[:k], tau_max, outcome,
                     tau[:k], sv[:k], x3[:k])


def markdown(summaries: dict[str, dict], settings: Table9Settings) -> str:
    def f(v: float | None, fmt: str = ".4g") -> str:
        return "-" if v is None else format(v, fmt)
    lines = ["# Table 9: haptic device MAE in x and y (m), `haptic` faults from 10 s", "",
             f"{settings.duration:g} s per run, seeded random operator (seed {settings.seed}) "
             f"through the virtual hand, 1 kHz, `{settings.plant}` plant, nominal model "
             f"`{settings.nominal}`. Ours: platform (FK of the encoder readings) against the "
             "admittance reference.", "",
             "| controller | gains | MAE-x ours | MAE-x thesis | MAE-y ours | MAE-y thesis | "
             "MAE-x after fault | MAE-y after fault | chattering (N/s) | RMS / max leg force "
             "(N) | reaching time (s) | ESO peak | outcome |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for key, s in summaries.items():
        name, gains = key.rsplit(" (", 1)
        thesis = THESIS.get(name, (None, None))
        lines.append(f"| {name} | {gains.rstrip(')')} | {f(s['mae_x'])} | {f(thesis[0])} | "
                     f"{f(s['mae_y'])} | {f(thesis[1])} | {f(s['mae_x_after_fault'])} | "
                     f"{f(s['mae_y_after_fault'])} | {f(s['chattering_n_per_s'], '.3g')} | "
                     f"{f(s['rms_tau_n'], '.2f')} / {f(s['max_tau_n'], '.2f')} | "
                     f"{f(s['reaching_time_s'], '.3g')} | {f(s['eso_peak'], '.3g')} | "
                     f"{s['outcome']} |")
    lines += ["", "The thesis's numbers are from the real device, whose reference is its own "
              "operator's motion; ours come from a simulated operator, so compare the ranking "
              "and the effect of the fault rather than the last digit.", "",
              "The `experiment` gains (Table 5: k2 = 400, mu = 0.09) are reported as they ran. "
              "For the observer controllers a linearized ESO + NFTSMC loop on this "
              "force-controlled plant at 1 kHz needs about k2 mu^2 < 1 (here 3.2), so they end "
              "in a safe stop. NFTSMC has no observer and that condition does not concern it: "
              "it stops because its velocity filter follows mu to 90 ms (with a 5-10 ms filter "
              "it completes). `experiment-adjusted` is Table 5 with mu = 0.01 and so a 10 ms "
              "velocity filter.", ""]
    return "\n".join(lines)


def reproduce_table9(out: Path, settings: Table9Settings | None = None,
                     progress: Callable[[str, float, float], None] | None = None,
                     log: Callable[[str], None] = print) -> dict:
    from app.reproduce.timeseries import write_timeseries

    settings = settings or Table9Settings()
    runs = [run_one(name, gains, settings, progress=progress)
            for gains in GAIN_SETS for name in CONTROLLERS]
    summaries = {f"{r.name} ({r.gains})": r.summary() for r in runs}
    presets = {g: {r.name: r.summary() for r in runs if r.gains == g} for g in GAIN_SETS}
    doc = {"plant": settings.plant, "controllers": presets["simulation"],
           "experiment_gains": presets["experiment"], "presets": presets,
           "settings": settings.__dict__}
    (out / "table9.json").write_text(json.dumps(doc, indent=1) + "\n")
    (out / "table9.md").write_text(markdown(summaries, settings))
    series = write_timeseries(out, "table9", [({"controller": r.name, "gains": r.gains},
                                               r.columns()) for r in runs])
    figure = plot_table9(out / "table9.png", [r for r in runs if r.gains == "simulation"])
    log(f"wrote {out / 'table9.json'}, {out / 'table9.md'}, {series}, {figure}")
    return doc


def plot_table9(path: Path, runs: list[Table9Run]) -> Path:
    """Like the thesis's Figure 20: x and y of the handle against the reference, and errors."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    for r in runs:
        for j in range(2):
            axes[0, j].plot(r.t, r.pose_xy[:, j] * 1000, lw=0.8, label=r.name)
            axes[1, j].plot(r.t, (r.ref_xy[:, j] - r.pose_xy[:, j]) * 1000, lw=0.8, label=r.name)
    if runs:
        for j, axis in enumerate("xy"):
            # each run has its own reference (the hand reacts to the device); show the first
            axes[0, j].plot(runs[0].t, runs[0].ref_xy[:, j] * 1000, "k--", lw=0.8,
                            label=f"reference ({runs[0].name} run)")
            axes[0, j].set_ylabel(f"{axis} (mm)")
            axes[1, j].set_ylabel(f"error {axis} (mm)")
            axes[1, j].set_xlabel("time (s)")
            for ax in axes[:, j]:
                ax.axvline(FAULT_START, color="r", lw=0.6)
                ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Haptic device under the haptic faults (from 10 s): handle and tracking error")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
