"""Campaigns: identical rows on the local pool and on Ray, resuming, sampling, bad input."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from app.cli import main
from app.errors import InputError
from app.research.campaign import run_campaign
from app.research.campaign_file import (
    DrawPlan,
    FaultDraws,
    Range,
    _unit_samples,
    draws,
    expand,
    load_campaign,
)
from app.research.workers import Executor, LocalPool, RayPool

DATA = Path(__file__).resolve().parents[3] / "app" / "data" / "campaigns"
SMOKE = DATA / "smoke.toml"


def _same(a: list[dict], b: list[dict]) -> bool:
    def norm(v):
        return "nan" if isinstance(v, float) and math.isnan(v) else v
    return [{k: norm(v) for k, v in r.items()} for r in a] == \
        [{k: norm(v) for k, v in r.items()} for r in b]


@pytest.fixture(scope="module")
def smoke_rows(tmp_path_factory) -> list[dict]:
    out = tmp_path_factory.mktemp("pool")
    with LocalPool(2) as pool:
        return run_campaign(load_campaign(SMOKE), out, pool)


def test_smoke_campaign_has_every_run_factor_and_metric(smoke_rows, tmp_path_factory):
    assert len(smoke_rows) == 8   # 2 controllers x 2 fault sets x 2 seeds
    assert {r["controller"] for r in smoke_rows} == {"proposed", "ftc-nftsmc1"}
    for r in smoke_rows:
        assert r["outcome"] == "ok"
        for k in ("mae_x", "mae_yaw", "chattering_n_per_s", "reaching_time_s", "eso_peak",
                  "rms_tau_n", "max_tau_n"):
            assert k in r
        assert 0 < r["mae_x"] < 1e-3
    # encoder noise is on: the two seeds differ, and a fault raises the observer's peak
    by = {(r["controller"], r["faults"].endswith("early-135.toml"), r["seed"]): r
          for r in smoke_rows}
    assert by[("proposed", True, 1)]["mae_x"] != by[("proposed", True, 2)]["mae_x"]
    assert by[("proposed", True, 1)]["eso_peak"] > 0.0
    assert by[("proposed", False, 1)]["eso_peak"] == 0.0


def _start_ray(ray, attempts: int = 2) -> None:
    """A local instance with 2 CPUs. Ray gives its raylet 30 s to register, which a
    heavily loaded machine can miss: that start-up failure is retried once."""
    for attempt in range(attempts):
        try:
            ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
            return
        except Exception as exc:  # noqa: BLE001 - Ray raises a bare Exception here
            ray.shutdown()
            if "timed out during startup" not in str(exc) or attempt == attempts - 1:
                raise


def test_pool_and_ray_give_identical_rows(smoke_rows, tmp_path):
    import ray

    _start_ray(ray)
    try:
        with RayPool("auto") as pool:
            assert pool.workers == 2
            rows = run_campaign(load_campaign(SMOKE), tmp_path, pool)
    finally:
        ray.shutdown()
    assert _same(rows, smoke_rows)


class _Counting(Executor):
    """In-process runs; counts them, and interrupts after `stop_after` when given."""

    def __init__(self, stop_after: int | None = None) -> None:
        self.workers, self.ran, self.stop_after = 1, [], stop_after

    def map_unordered(self, fn, items):
        for item in items:
            if self.stop_after is not None and len(self.ran) == self.stop_after:
                raise KeyboardInterrupt
            self.ran.append(item.key)
            yield item, fn(item)


def test_interrupted_campaign_resumes_without_rerunning(smoke_rows, tmp_path):
    spec = load_campaign(SMOKE)
    first = _Counting(stop_after=3)
    with pytest.raises(KeyboardInterrupt):
        run_campaign(spec, tmp_path, first)
    # what finished is kept, and results.parquet already holds it
    assert len(pq.read_table(tmp_path / "results.parquet")) == 3
    second = _Counting()
    rows = run_campaign(spec, tmp_path, second)
    assert len(second.ran) == 5 and not set(second.ran) & set(first.ran)
    assert _same(rows, smoke_rows)
    third = _Counting()
    run_campaign(spec, tmp_path, third)
    assert third.ran == []
    summary = (tmp_path / "summary.md").read_text()
    assert "| proposed | 4 | 0 |" in summary and "95 % CI" in summary
    assert (tmp_path / "boxplots.png").stat().st_size > 1000


def test_latin_hypercube_hits_every_stratum_once():
    u = _unit_samples("latin", 50, 4, np.random.default_rng(3))
    for j in range(4):
        assert sorted(np.floor(u[:, j] * 50).astype(int)) == list(range(50))


def test_fault_draws_are_in_range_and_deterministic():
    plan = DrawPlan(FaultDraws((1, 3), Range(0.0, 0.6), Range(-1.0, 1.0), Range(1.0, 6.0)),
                    {"payload_pct": Range(-10.0, 10.0), "com_offset_mm": (0.0,),
                     "leg_noise_counts": (0.0,), "disturbance": (True, False)}, (0,),
                    "latin", 40, 7)
    a, b = draws(plan), draws(plan)
    assert a == b
    for d in a:
        f = d["faults"]
        assert 1 <= len(f.legs) <= 3 and len(set(f.legs)) == len(f.legs)
        assert all(0 <= r <= 0.6 for r in f.rho) and all(-1 <= x <= 1 for x in f.bias)
        assert 1.0 <= f.onset <= 6.0 and -10 <= d["payload_pct"] <= 10
    assert {d["disturbance"] for d in a} == {True, False}
    assert {len(d["faults"].legs) for d in a} == {1, 2, 3}


def test_monte_carlo_example_is_200_draws_of_5_controllers():
    runs = expand(load_campaign(DATA / "faults-monte-carlo.toml"))
    assert len(runs) == 1000 and len({r.key for r in runs}) == 1000
    assert len({r.controller for r in runs}) == 5


@pytest.mark.parametrize("edit, key", [
    ('controllers = ["proposed", "ftc-nftsmc1"]', 'controllers = ["propsed"]'),
    ('method = "grid"', 'method = "sobol"'),
    ('duration = 2.0', 'duration = -2.0'),
])
def test_bad_campaign_file_is_one_line_exit_2_nothing_written(tmp_path, capsys, edit, key):
    text = SMOKE.read_text().replace("faults/early-135.toml", str(DATA / "faults"
                                                                    / "early-135.toml"))
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace(edit, key))
    out = tmp_path / "out"
    assert main(["campaign", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("haptic-teleop: error:") and "bad.toml" in err and "\n" not in err
    assert not out.exists()


def test_fault_draws_with_grid_is_rejected(tmp_path):
    bad = tmp_path / "c.toml"
    bad.write_text('[task]\nkind = "table2"\nduration = 1.0\n[factors]\n'
                   'controllers = ["proposed"]\n[factors.fault_draws]\nlegs = [1, 2]\n'
                   'rho = [0, 0.5]\nbias = [-1, 1]\nonset = [0, 1]\n')
    with pytest.raises(InputError, match="sampling.method: fault_draws need random or latin"):
        load_campaign(bad)
