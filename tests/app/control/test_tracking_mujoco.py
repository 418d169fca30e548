"""Every controller on the MuJoCo-simulated device along eq. 38 (shared 12 s runs).

Faults (`simulation` preset) start at 5 s, so 0-5 s is the fault-free run (f_d on,
starting at rest at home, X_d(0) 20 mm away in y).
"""

import pytest

from app.control.controllers import CONTROLLERS
from app.reproduce.tables import TableSettings, run_table_controller

SETTINGS = TableSettings(duration=12.0, plant="haptic", nominal="rigid-top")  # the bounds below
TRANSLATION, ROTATION = ("x", "y", "z"), ("roll", "pitch", "yaw")

# Fault-free MAE bounds over 0-5 s [m, rad] (measured: Proposed 1.8e-4 m in y from the
# start transient, 2e-4 rad in roll; NFTSMC 2e-3 m in z, 6e-3 rad).
BOUNDS = {"nftsmc": (5e-3, 2e-2)}
DEFAULT_BOUND = (5e-4, 3e-3)


@pytest.fixture(scope="module")
def runs():
    return {name: run_table_controller(name, SETTINGS) for name in CONTROLLERS}


@pytest.mark.parametrize("name", list(CONTROLLERS))
def test_tracks_eq38_without_faults(runs, name):
    mae = runs[name].mae(t1=5.0)
    t_bound, r_bound = BOUNDS.get(name, DEFAULT_BOUND)
    assert max(mae[a] for a in TRANSLATION) < t_bound, mae
    assert max(mae[a] for a in ROTATION) < r_bound, mae
    assert not runs[name].saturated[1000:5000].any()


@pytest.mark.parametrize("name", ["proposed", "ftc-nftsmc1"])
def test_observer_controllers_beat_nftsmc_on_roll_and_pitch_under_faults(runs, name):
    ours, base = runs[name].mae(t0=5.0), runs["nftsmc"].mae(t0=5.0)
    for axis in ("roll", "pitch"):
        assert base[axis] >= 3.0 * ours[axis], (axis, ours[axis], base[axis])


def test_observer_follows_the_true_lumped_disturbance(runs):
    r = runs["proposed"]
    x3 = r.true_lumped_disturbance()
    m = (r.t > 1.0) & (r.t < 11.0)
    err = abs(r.x3_hat[m] - x3[m]).mean(axis=0)
    scale = abs(x3[m]).mean(axis=0)
    # z and the angles carry the faults (mean |x3| 6-110 per s^2): within 20 %; in x and y
    # x3 is ~1 m/s^2 and the estimate's own lag and encoder noise (~0.5) are comparable.
    assert (err[2:] < 0.2 * scale[2:]).all(), (err, scale)
    assert (err[:2] < 0.7).all(), (err, scale)
