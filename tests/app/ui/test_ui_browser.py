"""The browser UI in headless Debian Chromium (Playwright): load, start, drag, e-stop, faults.

One app (engine process + viser server on a free port) and one page for the
module; the tests run in order and build on each other's state. A missing
/usr/bin/chromium fails the tests (CI installs it; see the README).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from browser import canvas_box, canvas_pixels, launch, open_ui, project  # noqa: E402

from app.session.process import EngineProcess  # noqa: E402
from app.ui.app import UiApp  # noqa: E402
from app.ui.hand import GIZMO_SCALE_M  # noqa: E402

pytestmark = pytest.mark.browser


def wait_for(predicate, timeout: float = 30.0, every: float = 0.1):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = predicate()
        if value:
            return value
        time.sleep(every)
    raise AssertionError("condition not met in time")


@pytest.fixture(scope="module")
def app():
    ui = UiApp(EngineProcess(), port=0)
    yield ui
    ui.close()


@pytest.fixture(scope="module")
def page(app):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        ctx = launch(p)
        yield open_ui(ctx, app.port)
        ctx.close()


def snap(app):
    return app.engine.current[0]


def status(page) -> str:
    return page.get_by_role("paragraph").filter(has_text="Status:").first.inner_text()


def test_page_loads_and_canvas_is_not_blank(app, page):
    assert "ready" in status(page)
    wait_for(lambda: canvas_pixels(page).std() > 10, timeout=60)
    pixels = canvas_pixels(page)
    # more than a background colour: the device, the world floor and obstacles are drawn
    assert len(np.unique(pixels.reshape(-1, 3)[::37], axis=0)) > 50


def test_start_runs_the_session(app, page):
    page.get_by_role("button", name="Start", exact=True).click()
    wait_for(lambda: "running" in status(page))
    t0 = snap(app).t
    wait_for(lambda: snap(app).t > t0 + 0.2)
    assert snap(app).state == "running"


def test_dragging_the_handle_forward_drives_the_robot_forward(app, page):
    client = next(iter(app.server.get_clients().values()))
    app.set_camera(client, "Device")
    time.sleep(1.0)
    cam, box = client.camera, canvas_box(page)
    rest = np.asarray(app.hand.gizmo.position, float)
    grab = project(cam, box, rest + (0.8 * GIZMO_SCALE_M, 0.0, 0.0))
    to = project(cam, box, rest + (0.8 * GIZMO_SCALE_M + 0.05, 0.0, 0.0))
    x0 = snap(app).robot_pose[0]
    page.mouse.move(*grab)
    page.mouse.down()
    for k in range(1, 16):
        page.mouse.move(grab[0] + (to[0] - grab[0]) * k / 15, grab[1] + (to[1] - grab[1]) * k / 15)
        time.sleep(0.03)
    try:
        wait_for(lambda: snap(app).hand_target is not None)
        assert snap(app).hand_target[0] > 0.005           # the hand pulls forward
        wait_for(lambda: snap(app).robot_pose[0] > x0 + 0.05)
        assert snap(app).robot_velocity[0] > 0.05          # driving forward
        assert abs(snap(app).robot_pose[1] - 0.6) < 0.05   # not sideways
    finally:
        page.mouse.up()
    wait_for(lambda: snap(app).hand_target is None)       # released: the hand lets go
    wait_for(lambda: abs(snap(app).handle_xy[0]) < 0.002)  # the handle re-centres


def test_estop_stops_the_robot(app, page):
    page.locator("canvas").last.click(position={"x": 200, "y": 700})
    page.keyboard.press("Space")
    wait_for(lambda: snap(app).state == "stopped")
    wait_for(lambda: abs(snap(app).robot_velocity[0]) < 0.01)
    wait_for(lambda: "stopped" in status(page))
    # the button stops it too, after a reset and a start
    page.get_by_role("button", name="Reset").click()
    wait_for(lambda: snap(app).state == "ready")
    time.sleep(0.1)
    page.get_by_role("button", name="Start", exact=True).click()
    wait_for(lambda: snap(app).state == "running")
    time.sleep(0.1)
    page.get_by_role("button", name="E-stop (Space)").click()
    wait_for(lambda: snap(app).state == "stopped")


def test_fault_preset_shows_faulty_legs(app, page):
    page.get_by_role("combobox", name="Fault preset").click()
    page.get_by_role("option", name="haptic").click()
    time.sleep(0.1)
    page.get_by_role("button", name="Inject faults").click()
    page.get_by_text("Faulty legs: 2, 4, 6 (haptic)").wait_for(timeout=20000)
    assert snap(app).faulty == (False, True, False, True, False, True)
    # the scene marks them: leg labels in the browser's scene tree say FAULT
    def label(name):
        return page.evaluate("""(n) => { const s = window.__viserSceneTree.getState()[n];
            return s ? s.message.props.text : null; }""", name)
    wait_for(lambda: label("/device/leg2") == "2 FAULT")
    assert [label(f"/device/leg{i}") for i in (1, 4, 6)] == ["1", "4 FAULT", "6 FAULT"]
