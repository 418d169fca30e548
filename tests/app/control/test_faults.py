"""Actuator faults (eq. 6-7): preset values, clipping, the window, fault files; f_d."""

import math

import numpy as np
import pytest

from app.control.faults import FAULT_PRESETS, Disturbance, LegFault, Signal, load_faults, sin
from app.errors import InputError

SIM = FAULT_PRESETS["simulation"]


def test_simulation_preset_values():
    tau = np.ones(6)
    assert np.array_equal(SIM.apply(4.999, tau), tau)  # no fault before 5 s
    t = 6.0
    rho1, rho3, rho5 = 0.3 + 0.2 * math.cos(math.pi * t), 0.2 + 0.2 * math.sin(t), \
        0.2 + 0.1 * math.sin(2 * t)
    f1, f3, f5 = 0.1 * math.sin(t), 0.5 * math.cos(2 * t), math.cos(0.5 * t)
    out = SIM.apply(t, 2 * tau)
    assert out == pytest.approx([2 * (1 - rho1) + f1, 2, 2 * (1 - rho3) + f3, 2,
                                 2 * (1 - rho5) + f5, 2], rel=1e-14)
    st = SIM.state(t)
    assert st.faulty_legs == (1, 3, 5)
    assert st.rho == pytest.approx([rho1, 0, rho3, 0, rho5, 0])
    assert st.bias == pytest.approx([f1, 0, f3, 0, f5, 0])


def test_haptic_preset_clips_rho_to_zero():
    hap = FAULT_PRESETS["haptic"]
    t = 11.5  # sin(pi t) = -1: rho2 = 0.2 - 0.3 = -0.1, read as 0
    st = hap.state(t)
    assert st.faulty_legs == (2, 4, 6)
    assert st.rho[1] == 0.0
    assert st.rho[3] == pytest.approx(0.3 + 0.1 * math.cos(3 * t + 2))
    assert st.bias[5] == pytest.approx(math.sin(t + 5))
    assert hap.apply(t, np.zeros(6))[1] == pytest.approx(0.3 * math.cos(0.5 * t + 10))
    assert not any(hap.state(9.99).faulty)


def test_end_time_and_upper_clip():
    from app.control.faults import FaultSet

    fs = FaultSet((LegFault(2, Signal(1.2), Signal(0.0, (sin(1.0, 1.0),)), 1.0, 2.0),))
    assert fs.apply(1.5, np.ones(6))[1] == pytest.approx(math.sin(1.5))  # rho 1.2 -> 1
    assert fs.apply(2.0, np.ones(6))[1] == 1.0


def test_disturbance_switch():
    assert Disturbance().generalized(1.0) == pytest.approx(np.full(6, 0.01 * math.sin(1.0)))
    assert not Disturbance(enabled=False).generalized(1.0).any()


GOOD = """
name = "mine"
[[leg]]
leg = 4
start = 2.0
end = 3.0
rho = { constant = 0.25, terms = [{ kind = "cos", amplitude = 0.1, omega = 2.0, phase = 1.0 }] }
bias = { terms = [{ kind = "sin", amplitude = 0.5, omega = 1.0 }] }
"""


def test_fault_file_round_trip(tmp_path):
    p = tmp_path / "f.toml"
    p.write_text(GOOD)
    fs = load_faults(p)
    assert fs.name == "mine" and fs.legs[0].leg == 4
    st = fs.state(2.5)
    assert st.faulty_legs == (4,)
    assert st.rho[3] == pytest.approx(0.25 + 0.1 * math.cos(2 * 2.5 + 1))
    assert st.bias[3] == pytest.approx(0.5 * math.sin(2.5))


@pytest.mark.parametrize("text, message", [
    ("[[leg]]\nleg = 7\n", "leg[0].leg: must be 1..6, got 7"),
    ("[[leg]]\nleg = 2\nrho = { constant = 'high' }\n",
     "leg 2: rho.constant: expected a number, got a string 'high'"),
    ("[[leg]]\nleg = 3\nbias = { terms = [{ kind = 'tan', amplitude = 1, omega = 1 }] }\n",
     "leg 3: bias.terms[0].kind: unknown value 'tan'; expected one of sin, cos"),
    ("[[leg]]\nleg = 1\nrho = { terms = [{ kind = 'sin', amplitude = 1 }] }\n",
     "leg 1: rho.terms[0].omega: missing (required)"),
    ("[[leg]]\nleg = 5\nstart = 4.0\nend = 3.0\n", "leg 5: end: must be after start = 4 s"),
    ("[[leg]]\nleg = 6\nrate = 1\n", "leg 6: rate: unknown key"),
    ("[[leg]]\nleg = 1\n[[leg]]\nleg = 1\n", "leg 1 is already given in entry 1"),
    ("[[leg]]\nleg = 1\nrho = '0.3 + 0.2*cos(pi*t)'\n", "leg 1: rho: expected a table"),
])
def test_bad_fault_files_name_leg_and_field(tmp_path, text, message):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(InputError) as err:
        load_faults(p)
    assert str(err.value).startswith(f"{p}: ")
    assert message in str(err.value)
