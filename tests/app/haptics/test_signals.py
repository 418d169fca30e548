"""Signal tables: the cursor lookup equals linear interpolation whatever the order of times."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from app.haptics.signals import Table, read_csv_channels


@settings(max_examples=60, deadline=None, derandomize=True)
@given(gaps=st.lists(st.floats(1e-4, 1.0), min_size=1, max_size=60),
       queries=st.lists(st.floats(-1.0, 70.0), min_size=1, max_size=80), seed=st.integers(0, 9))
def test_lookup_equals_np_interp(gaps, queries, seed):
    times = np.concatenate([[0.0], np.cumsum(gaps)])
    values = np.random.default_rng(seed).normal(size=len(times))
    table = Table(tuple(times), tuple(values))
    forward = np.linspace(-0.5, times[-1] + 0.5, 200)  # a clock, then jumps both ways
    for t in [*forward, *queries, *forward[::-1]]:
        assert table.value(t) == np.interp(t, times, values) or np.isclose(
            table.value(t), np.interp(t, times, values), rtol=1e-12, atol=1e-12)


def test_a_dense_profile_read_from_csv_interpolates(tmp_path):
    t = np.arange(100_000) * 1e-4  # ten rows per 1 ms tick
    path = tmp_path / "p.csv"
    np.savetxt(path, np.column_stack([t, np.sin(t)]), delimiter=",", header="t,fx",
               comments="", fmt="%.9g")
    fx = read_csv_channels(path).signals[0]
    ticks = np.arange(0, 10.0, 1e-3)
    got = np.array([fx.value(x) for x in ticks])
    np.testing.assert_allclose(got, np.sin(ticks), atol=1e-8)
