"""The UI's control lock holds at every widget, at the time of the change.

A real engine process behind a real UI. Client A (a raw websocket that sent a
camera message, so viser registered it) holds control. Then, from a second
registered websocket B, from a websocket C that never registered, and from a
second browser, every state-changing widget is changed: each change is put
back on the server and in the acting client, no command reaches the engine,
and the engine's state is unchanged. The three defects the issue found are
replayed exactly: the controller's next action must not carry the refused
change into the engine.
"""

from __future__ import annotations

import threading
import time

import msgspec
import numpy as np
import pytest
import viser
import zstandard
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from app.session.process import EngineProcess, EngineSpec
from app.ui.app import UiApp
from tests.conftest import wait_for

CAMERA = {"type": "ViewerCameraMessage", "wxyz": [1.0, 0.0, 0.0, 0.0],
          "position": [0.0, -2.0, 1.5], "fov": 1.0, "near": 0.01, "far": 100.0,
          "image_height": 600, "image_width": 800, "look_at": [0.0, 0.0, 0.0],
          "up_direction": [0.0, 0.0, 1.0]}
# Buttons any client may press: they change nothing shared (views, downloads) or are the
# safety input (E-stop) and the way to ask for control.
FREE_BUTTONS = {"Take control", "E-stop (Space)", "Download .viser", "Download CSV"}
ENGINE_FIELDS = ("state", "controller", "gains_preset", "feedback_enabled", "rho", "bias",
                 "faulty", "faults_name", "hand_target", "world_name", "safety_state")


class WsClient:
    """viser's wire protocol from Python (a camera message registers the client)."""

    def __init__(self, port: int, register: bool) -> None:
        self.ws = connect(f"ws://127.0.0.1:{port}", close_timeout=1, max_size=None,
                          subprotocols=[f"viser-v{viser.__version__}"])
        self.values: dict[str, object] = {}   # uuid -> the latest value the server pushed
        self._unzip = zstandard.ZstdDecompressor()
        threading.Thread(target=self._receive, daemon=True).start()
        if register:
            self.send(CAMERA)

    def _receive(self) -> None:
        try:
            for raw in self.ws:
                inner, size = (int.from_bytes(raw[i:i + 8], "little") for i in (0, 8))
                payload = self._unzip.decompress(raw[16:16 + size], max_output_size=inner)
                for m in msgspec.msgpack.decode(payload)["messages"]:
                    if m.get("type") == "GuiUpdateMessage" and "value" in m["updates"]:
                        self.values[m["uuid"]] = m["updates"]["value"]
        except ConnectionClosed:
            pass

    def send(self, message: dict) -> None:
        self.ws.send(msgspec.msgpack.encode(message))

    def set(self, handle, value) -> None:
        self.send({"type": "GuiUpdateMessage", "uuid": handle._impl.uuid,
                   "updates": {"value": value}})

    def drag(self, name: str, position) -> None:
        self.send({"type": "TransformControlsUpdateMessage", "name": name,
                   "wxyz": [1.0, 0.0, 0.0, 0.0], "position": [float(v) for v in position],
                   "owner": ""})

    def close(self) -> None:
        self.ws.close()


def other_value(handle):
    """A valid value different from the widget's."""
    v = handle.value
    if isinstance(v, bool):
        return not v
    if isinstance(v, str):
        options = getattr(handle, "options", None)
        return next(o for o in options if o != v) if options else v + "-not-mine"
    return float(handle.min if v != handle.min else handle.max)


class EngineWatch:
    """Every command the UI sends to the engine, and the engine's state as published."""

    def __init__(self, app: UiApp) -> None:
        self.app = app
        self.sent: list = []
        real = app.engine.send
        app.engine.send = lambda command: (self.sent.append(command), real(command))

    def state(self) -> dict:
        time.sleep(0.25)    # > one command round trip and one snapshot at 30 Hz
        snap = self.app.engine.current[0]
        return {k: np.asarray(getattr(snap, k)).tolist() if getattr(snap, k) is not None
                else None for k in ENGINE_FIELDS}


@pytest.fixture(scope="module")
def live():
    engine = EngineProcess(EngineSpec())
    app = UiApp(engine, port=0)
    a = WsClient(app.port, register=True)
    try:
        assert wait_for(lambda: app.lock.owner is not None)
        yield app, a, EngineWatch(app)
    finally:
        a.close()
        app.close()


def _inputs(app) -> list:
    return list(app.server.gui._gui_input_handle_from_uuid.values())


def _hostile_buttons(app) -> list:
    free = FREE_BUTTONS | set(app.camera_names())
    return [h for h in _inputs(app) if isinstance(h, viser.GuiButtonHandle)
            and h.label not in free]


def test_every_shared_input_widget_is_gated(live):
    app, _, _ = live
    gated = {h._impl.uuid for h in app.gate.handles()}
    loose = [h.label for h in _inputs(app)
             if not isinstance(h, viser.GuiButtonHandle) and h._impl.uuid not in gated]
    assert not loose, f"widgets any client can change: {loose}"
    assert len(gated) >= 12


@pytest.mark.parametrize("register", [True, False], ids=["registered", "unregistered"])
def test_raw_websocket_changes_to_every_widget_are_put_back(live, register):
    app, _, watch = live
    before = watch.state()
    handles = app.gate.handles()
    values = {h._impl.uuid: h.value for h in handles}
    intruder = WsClient(app.port, register=register)
    try:
        if register:
            assert wait_for(lambda: len(app.server.get_clients()) == 2)
        watch.sent.clear()
        for h in handles:
            intruder.set(h, other_value(h))
        for b in _hostile_buttons(app):
            intruder.set(b, True)
        intruder.drag(app.hand.gizmo.name, app.hand.rest + (0.04, 0.02, 0.0))
        after = watch.state()
        assert {h._impl.uuid: h.value for h in handles} == values       # server side
        assert {h._impl.uuid: app.gate.value(h) for h in handles} == values
        assert wait_for(lambda: all(intruder.values.get(u) == v for u, v in values.items()))
        assert watch.sent == []                                           # nothing sent
        assert after == before                                            # engine unchanged
        assert not app.recorder.recording
    finally:
        intruder.close()


def test_the_controllers_next_action_never_carries_a_refused_change(live):
    """The issue's three cases: Hold push, Leg and Fault preset, Feedback on."""
    app, a, watch = live
    p, h = app.panel, app.hand
    b = WsClient(app.port, register=True)
    c = WsClient(app.port, register=False)
    try:
        assert wait_for(lambda: len(app.server.get_clients()) == 2)
        before = watch.state()
        b.set(h.push, True)                       # B ticks Hold push ...
        time.sleep(0.1)
        a.set(h.push_x, 12.0)                     # ... and A moves Push x
        state = watch.state()
        assert state["hand_target"] is None and not h.push.value      # the robot stays
        b.set(p.leg, "3")
        b.set(p.fault_preset, next(o for o in p.fault_preset.options if o != "haptic"))
        time.sleep(0.1)
        a.set(p.rho, 0.3)                         # A's change: leg 1, not B's leg 3
        state = watch.state()
        assert state["rho"][0] == pytest.approx(0.3) and state["rho"][2] == before["rho"][2]
        a.set(app_button(app, "Inject faults"), True)   # the preset A left, not B's
        state = watch.state()
        assert state["faults_name"] == "haptic"
        c.set(p.fb_on, False)                     # a never-registered socket unticks ...
        time.sleep(0.1)
        a.set(p.fb_gain, 2.0)                     # ... and A changes the gain
        state = watch.state()
        assert state["feedback_enabled"] is True and p.fb_on.value is True
        a.set(app_button(app, "Clear faults"), True)   # the haptic preset varies in time
        assert wait_for(lambda: not any(app.engine.current[0].faulty))
    finally:
        b.close()
        c.close()


def app_button(app, label: str):
    return next(h for h in _inputs(app) if isinstance(h, viser.GuiButtonHandle)
                and h.label == label)


@pytest.mark.browser
def test_a_second_browser_changes_nothing(live):
    """Headless Chromium, not in control, works one widget of each kind as a user does
    (checkbox, slider, dropdown, text, button; the websocket tests above cover all)."""
    import sys
    from pathlib import Path

    from playwright.sync_api import sync_playwright

    sys.path.insert(0, str(Path(__file__).parent))
    from browser import launch, open_ui

    app, _, watch = live
    p = app.panel
    with sync_playwright() as pw:
        ctx = launch(pw)
        try:
            page = open_ui(ctx, app.port)
            # Only the panel is under test: no 3D drawing (software WebGL on two shared
            # cores), and a page tall enough for the whole panel (no click waits on a scroll
            # while the status lines above it change height)
            page.add_style_tag(content="canvas { display: none !important; }")
            page.set_viewport_size({"width": 1280, "height": 2000})
            assert wait_for(lambda: len(app.server.get_clients()) == 2, 30.0)
            before = watch.state()
            handles = app.gate.handles()
            values = {x._impl.uuid: x.value for x in handles}
            watch.sent.clear()
            page.get_by_text("Scenario", exact=True).first.click()   # collapsed by default

            def gap():
                time.sleep(0.12)   # > viser's 50 ms panel throttle: no action coalesced

            check = page.get_by_role("checkbox", name="Feedback on")
            check.click()
            gap()
            for_id = page.locator("label", has_text="Feedback gain").first.get_attribute("for")
            thumb = page.locator(f"[id='{for_id}']").get_by_role("slider")
            thumb.focus()
            page.keyboard.press("ArrowRight")
            gap()
            page.get_by_role("combobox", name="Controller").click()
            page.get_by_role("option", name="NFTSMC", exact=True).click()
            gap()
            text = page.locator("label", has_text="Scenario file").locator(
                "xpath=ancestor::div[1]/following-sibling::div[1]//input")
            text.fill("/tmp/not-mine.toml")
            gap()
            page.get_by_role("button", name="Start", exact=True).click()
            page.get_by_text("Not in control").first.wait_for(timeout=30000)
            after = watch.state()
            assert {x._impl.uuid: x.value for x in handles} == values
            assert watch.sent == [] and after == before
            # and this browser shows the controller's values again
            assert wait_for(lambda: check.is_checked(), 30.0)
            assert wait_for(lambda: float(thumb.get_attribute("aria-valuenow"))
                         == p.fb_gain.value, 30.0)
            box = page.get_by_role("combobox", name="Controller")
            assert wait_for(lambda: box.input_value() == p.controller.value, 30.0)
            assert wait_for(lambda: text.input_value() == p.scenario_path.value, 30.0)
        finally:
            ctx.close()
