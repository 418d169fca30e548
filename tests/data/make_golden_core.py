"""Record the control core's golden traces (tests/data/golden_core.npz).

Run from a checkout: `python tests/data/make_golden_core.py`. It was first run on
the pure-Python tick (commit a20570e) before the compiled core replaced it; the
compiled core must reproduce these traces (tests/app/core/test_golden.py).

Two drivers of the tick, 2 s each, for every controller and fault preset, with
the preset's faults moved to start at 0.5 s (the presets start at 5 s and 10 s,
after the window):
- `tracking`: eq. 38 from rest at home, f_d on, nominal "rigid-top", no F/T noise
  (the reproduce setup of Tables 2 and 4);
- `haptic`: the haptic loop after its reset (settle and tare) under Table 9's
  seeded operator, F/T noise seed 9, nominal "identified", f_d off; and one run
  with f_d on (`haptic-fd`), where the old loop let the faults scale f_d.
The encoders and the F/T sensor are made fine (2^40 counts over the stroke,
1e-12 N and N m per count): with the real 4096 counts the closed loop jumps by a
whole count (7.3 um of leg) wherever a length sits within rounding of a count
boundary, so two correct implementations that differ in the last bit (a BLAS
kernel's summation order, which differs between CPUs) part by millimetres after
a second. Fine quantization keeps the comparison on the arithmetic.

Every tenth tick (EVERY; all ticks would take 17 MB): pose, tau (commanded),
tau_applied, x2_hat, x3_hat, s; a deviation at any tick shows within ten.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

CONTROLLERS = ("nftsmc", "ftc-nftsmc1", "proposed", "ftc-nftsmc2-qprl", "ftc-nftsmc2-dprl")
PRESETS = ("none", "simulation", "haptic")
ONSET = 0.5      # [s]
DURATION = 2.0   # [s]
EVERY = 10       # ticks between stored samples


def fine_description():
    """The default device with fine encoders and F/T resolution (see the docstring)."""
    from app.devices.description import DeviceDescription

    desc = DeviceDescription.default()
    return dataclasses.replace(
        desc, actuator=dataclasses.replace(desc.actuator, position_counts=2**40),
        sensor=dataclasses.replace(desc.sensor, force_resolution=1e-12, torque_resolution=1e-12))


def shifted(name: str):
    from app.control.faults import FAULT_PRESETS, FaultSet

    f = FAULT_PRESETS[name]
    return FaultSet(tuple(dataclasses.replace(leg, start=ONSET) for leg in f.legs), f.name)


def tracking(controller: str, preset: str, duration: float = DURATION) -> dict:
    from app.control.controllers import make_controller
    from app.control.faults import Disturbance
    from app.control.gains import GAIN_PRESETS
    from app.devices.simulated import SimulatedDevice
    from app.haptics.tracking import run_tracking
    from app.model.dynamics import nominal_model

    desc = fine_description()
    device = SimulatedDevice(desc, ft_noise=False)
    ctrl = make_controller(controller, GAIN_PRESETS["simulation"], nominal_model(desc, "rigid-top"),
                           device.period, leg_force_limit=desc.actuator.max_force)
    r = run_tracking(device, ctrl, desc.geometry(), duration,
                     faults=shifted(preset), disturbance=Disturbance())
    return {"pose": r.x_measured, "tau": r.tau_command, "tau_applied": r.tau_applied,
            "x2": r.x2_hat, "x3": r.x3_hat, "s": r.s}


def haptic(controller: str, preset: str, disturbance: bool = False) -> dict:
    from app.control.gains import GAIN_PRESETS
    from app.devices.simulated import SimulatedDevice
    from app.haptics.build import HapticConfig, build_loop
    from app.reproduce.table9 import Table9Settings, operator

    desc = fine_description()
    device = SimulatedDevice(desc, seed=9)
    config = HapticConfig(controller=controller, gains=GAIN_PRESETS["simulation"],
                          faults=shifted(preset), disturbance=disturbance)
    loop = build_loop(device, desc, config, operator=operator(Table9Settings()))
    loop.reset()
    rows = {k: [] for k in ("pose", "tau", "tau_applied", "x2", "x3", "s", "ref")}
    for _ in range(int(round(DURATION / loop.dt))):
        s = loop.tick()
        c = s.control
        rows["pose"].append(s.pose)
        rows["ref"].append(s.reference.pose)
        rows["tau"].append(s.tau_command)
        rows["tau_applied"].append(s.tau_applied)
        z = np.full(6, np.nan)
        rows["x2"].append(z if c is None else c.x2_hat)
        rows["x3"].append(z if c is None else c.x3_hat)
        rows["s"].append(z if c is None else c.s)
    return {k: np.array(v) for k, v in rows.items()}


def main() -> None:
    out = {}
    for c in CONTROLLERS:
        for p in PRESETS:
            for key, value in tracking(c, p).items():
                out[f"tracking/{c}/{p}/{key}"] = value[::EVERY]
            for key, value in haptic(c, p).items():
                out[f"haptic/{c}/{p}/{key}"] = value[::EVERY]
            print(c, p, flush=True)
    for key, value in haptic("proposed", "haptic", disturbance=True).items():
        out[f"haptic-fd/proposed/haptic/{key}"] = value[::EVERY]
    np.savez_compressed(Path(__file__).with_name("golden_core.npz"), **out)


if __name__ == "__main__":
    main()
