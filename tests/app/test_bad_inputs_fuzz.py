"""Hypothesis-generated TOML for the world, scenario and device readers: each document is
either accepted (and then usable: the world's geometry builds, the device's MJCF compiles)
or rejected with an `InputError` of one line that names the file; never another exception.

Documents are valid ones with one to three leaves replaced by arbitrary values (any type,
NaN, inf, huge integers, odd text), keys deleted or unknown keys added, and wholly random
documents.
"""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

import mujoco
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app.devices.description import DeviceDescription
from app.errors import InputError
from app.session.scenario import load_scenario
from sim.mjcf import build_mjcf
from sim.world import world_geometry
from sim.world_file import load_world
from tests.app.bad_inputs_support import edited, thesis_device, toml_dumps, world_doc

SETTINGS = settings(max_examples=120, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])

SCALARS = st.one_of(
    st.integers(min_value=-(10**30), max_value=10**30), st.just(10**400), st.just(-(10**400)),
    st.floats(allow_nan=True, allow_infinity=True), st.floats(-2.0, 2.0),
    st.text(max_size=12), st.booleans(),
    st.sampled_from(["", "sim", "proposed", "haptic", "open", "\x00", '"', "a\nb", "é"]),
)
VALUES = st.one_of(SCALARS, st.lists(SCALARS, max_size=7),
                   st.lists(st.lists(SCALARS, max_size=4), max_size=7),
                   st.dictionaries(st.text(max_size=6), SCALARS, max_size=3))
RANDOM_DOCS = st.dictionaries(st.text(min_size=1, max_size=10), VALUES, max_size=6)


def leaf_paths(doc, prefix: str = "") -> list[str]:
    """Dotted paths of every value in `doc` (tables, list items and leaves)."""
    out = []
    items = doc.items() if isinstance(doc, dict) else enumerate(doc)
    for k, v in items:
        path = f"{prefix}[{k}]" if isinstance(doc, list) else (f"{prefix}.{k}" if prefix else k)
        out.append(path)
        if isinstance(v, dict | list):
            out += leaf_paths(v, path)
    return out


def mutated(base: dict) -> st.SearchStrategy[dict]:
    paths = leaf_paths(base)

    @st.composite
    def build(draw) -> dict:
        doc = base
        for _ in range(draw(st.integers(1, 3))):
            path = draw(st.sampled_from(paths))
            action = draw(st.sampled_from(["set", "set", "set", "delete", "add"]))
            try:
                if action == "set":
                    doc = edited(doc, path, draw(VALUES))
                elif action == "delete":
                    doc = edited(doc, path, ...)
                else:
                    doc = edited(doc, draw(st.text(min_size=1, max_size=8)), draw(VALUES))
            except (KeyError, IndexError, TypeError):
                pass  # the path went away with an earlier change
        return doc

    return st.one_of(build(), RANDOM_DOCS)


def check_reader(tmp_path: Path, doc: dict, read, use) -> None:
    path = tmp_path / "input.toml"
    path.write_text(toml_dumps(doc))
    try:
        result = read(path)
    except InputError as exc:
        message = str(exc)
        assert "\n" not in message, message
        assert message.startswith(str(path)) or ".toml" in message or ".csv" in message, message
        return
    use(result)


def scenario_base() -> dict:
    ref = resources.files("app") / "data" / "scenarios" / "profile-push.toml"
    doc = tomllib.loads(ref.read_text())
    doc.setdefault("feedback", {}).update(gain=1.0, max_force=10.0, influence_distance=0.5)
    doc["mapping"] = {"travel": 0.01, "dead_zone": 0.1, "expo": 1.0}
    doc["device"] = {"backend": "sim", "seed": 1, "leg_noise_counts": 0.0}
    doc.setdefault("run", {}).update(duration=2.0, seed=0, stop_at_goal=True)
    return doc


WORLD = world_doc("thesis-course")
DEVICE = thesis_device()
SCENARIO = scenario_base()


@SETTINGS
@given(doc=mutated(WORLD))
def test_world_reader(tmp_path_factory, doc):
    check_reader(tmp_path_factory.mktemp("w"), doc, load_world, world_geometry)


@SETTINGS
@given(doc=mutated(DEVICE))
def test_device_reader(tmp_path_factory, doc):
    check_reader(tmp_path_factory.mktemp("d"), doc, DeviceDescription.from_file,
                 lambda desc: mujoco.MjModel.from_xml_string(build_mjcf(desc)))


@SETTINGS
@given(doc=mutated(SCENARIO))
def test_scenario_reader(tmp_path_factory, doc):
    check_reader(tmp_path_factory.mktemp("s"), doc, load_scenario, lambda s: None)


@pytest.mark.parametrize("base", [WORLD, DEVICE, SCENARIO], ids=["world", "device", "scenario"])
def test_the_unmutated_documents_are_accepted(tmp_path, base):
    path = tmp_path / "ok.toml"
    path.write_text(toml_dumps(base))
    read = {id(WORLD): load_world, id(DEVICE): DeviceDescription.from_file,
            id(SCENARIO): load_scenario}[id(base)]
    read(path)
