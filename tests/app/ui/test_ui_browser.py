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
from browser import (  # noqa: E402
    canvas_box,
    canvas_pixels,
    close_toasts,
    drawn_fraction,
    launch,
    open_ui,
    project,
)

from app.session.commands import Pause, ReleaseHand, SetHandTarget, Start  # noqa: E402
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
def browser(app):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        ctx = launch(p)
        yield ctx
        ctx.close()


@pytest.fixture(scope="module")
def page(app, browser):
    return open_ui(browser, app.port)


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


def test_the_titlebar_shows_our_logo(app, page):
    from app.scene.assets import logo_data_url

    wait_for(lambda: page.locator('img[alt="haptic-teleop"]').count() > 0, timeout=30)
    assert page.locator('img[alt="haptic-teleop"]').first.get_attribute("src") == logo_data_url()


def test_overview_frames_the_device_and_the_world(app, page):
    """On load: the bounding box of what is drawn covers >= 40 % of the 1280x800 canvas.
    The panel, the orientation gizmo (bottom left) and toasts are not counted as drawn."""
    close_toasts(page)
    time.sleep(0.5)
    fraction = drawn_fraction(page)
    print(f"overview: drawn bounding box {100 * fraction:.0f} % of the canvas")
    assert fraction >= 0.40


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


# -- the paths below were only tested server-side before -------------------------------------
def open_folder(page, name: str) -> None:
    """Expand a collapsed panel folder (its title toggles it)."""
    page.get_by_text(name, exact=True).first.click()
    time.sleep(0.3)


def test_run_scenario_drives_the_robot(app, page):
    page.get_by_role("button", name="Take control").click()
    wait_for(lambda: app.lock.owner is not None)
    open_folder(page, "Scenario")
    page.get_by_role("button", name="Run scenario").click()     # the shipped thesis-teleop
    wait_for(lambda: snap(app).state == "running")
    x0, y0, _ = snap(app).robot_pose
    wait_for(lambda: np.hypot(snap(app).robot_pose[0] - x0, snap(app).robot_pose[1] - y0)
             > 0.1, timeout=60)                                 # the scenario's pilot drives


def test_driver_view_follows_the_robot_with_the_scan_in_view(app, page):
    from app.scene.view import driver_camera

    client = next(iter(app.server.get_clients().values()))
    open_folder(page, "Camera")
    page.get_by_role("button", name="Driver").click()

    def follows() -> bool:
        want, _ = driver_camera(app.scene.spec, snap(app).robot_pose)
        return np.linalg.norm(np.asarray(client.camera.position) - want) < 0.02
    wait_for(follows)
    start = np.asarray(client.camera.position)
    wait_for(lambda: np.linalg.norm(np.asarray(client.camera.position) - start) > 0.005,
             timeout=60)                                         # it moves with the robot
    assert follows()
    time.sleep(1.0)
    pixels = canvas_pixels(page)
    lidar_red = (np.abs(pixels - (230, 30, 30)).max(axis=2) < 40).sum()
    assert lidar_red > 30                                        # the lidar returns are seen


@pytest.mark.realtime   # a wall-clock rate: its own step (2 busy cores slow the frames)
def test_minimap_updates_at_5_hz_or_more(app, page):
    app.send(Start())
    app.send(SetHandTarget((0.012, 0.0)))   # the robot moves: the map changes
    time.sleep(1.0)
    n0, t0 = app.minimap.updates, time.monotonic()
    srcs = set()
    for _ in range(8):
        srcs.add(page.evaluate("""() => { for (const img of document.querySelectorAll('img'))
            if (img.src.startsWith('blob:') || img.src.startsWith('data:image/png'))
                return img.src;   // the map (viser's own logo is an SVG)
            return null; }"""))
        time.sleep(0.25)
    rate = (app.minimap.updates - n0) / (time.monotonic() - t0)
    print(f"minimap: {rate:.1f} updates/s")
    app.send(ReleaseHand())
    assert rate >= 5.0
    assert len(srcs - {None}) >= 3                               # the browser's image changes


def download(page, button: str, filename: str) -> bytes:
    """Click a download button and read the file the browser got: viser hands the page a
    blob link (`<a download=...>`), which Playwright does not report as a download."""
    import base64

    page.get_by_role("button", name=button).click()
    selector = f'a[download="{filename}"]'
    page.wait_for_selector(selector, state="attached", timeout=60000)
    data = page.evaluate("""async (sel) => { const links = document.querySelectorAll(sel);
        const buf = await (await fetch(links[links.length - 1].href)).arrayBuffer();
        const u = new Uint8Array(buf); let s = '';
        for (let i = 0; i < u.length; i += 0x8000)
            s += String.fromCharCode.apply(null, u.subarray(i, i + 0x8000));
        return btoa(s); }""", selector)
    return base64.b64decode(data)


def test_record_downloads_load(app, page, tmp_path_factory):
    import csv
    import struct

    import msgspec
    import zstandard
    from mcap.reader import make_reader

    from app.recording.timeseries import COLUMNS

    open_folder(page, "Record")
    page.get_by_role("button", name="Start recording").click()
    wait_for(lambda: app.recorder.recording)
    time.sleep(2.0)
    page.get_by_role("button", name="Stop recording").click()
    wait_for(lambda: app.recorder.viser_bytes is not None)
    folder = tmp_path_factory.mktemp("downloads")
    viser_file = folder / "session.viser"
    viser_file.write_bytes(download(page, "Download .viser", "session.viser"))
    # viser's format: [u64 size][zstd([u64 n][msgpack (n bytes)][binary buffers])]
    data = viser_file.read_bytes()
    (size,) = struct.unpack_from("<Q", data)
    raw = zstandard.ZstdDecompressor().decompress(data[8:], max_output_size=size)
    (n,) = struct.unpack_from("<Q", raw)
    recording = msgspec.msgpack.decode(raw[8:8 + n])
    assert recording["durationSeconds"] > 1.0 and len(recording["messages"]) > 30
    csv_file = folder / "session.csv"
    csv_file.write_bytes(download(page, "Download CSV", "session.csv"))
    rows = list(csv.reader(csv_file.open()))
    assert rows[0] == list(COLUMNS) and len(rows) > 30
    t = [float(r[0]) for r in rows[1:]]
    assert t == sorted(t) and t[-1] > t[0]
    mcap_file = folder / "session.mcap"
    mcap_file.write_bytes(download(page, "Download MCAP", "session.mcap"))
    with mcap_file.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert {"/scan", "/tf", "/robot/pose", "/device/pose"} <= {
        c.topic for c in summary.channels.values()}
    assert summary.statistics.message_count > 100
    app.recorded_dir = folder                                    # for the playback test


def test_second_browser_sees_the_same_robot_and_cannot_drive(app, page, browser):
    from app.scene.view import WORLD_SCALE

    app.send(Pause())     # a robot at rest: both browsers must show the same pose
    wait_for(lambda: snap(app).state != "running")
    held = snap(app).state
    other = browser.new_page()
    other.set_default_timeout(60000)
    other.goto(f"http://127.0.0.1:{app.port}/?fixedDpr=1")
    other.get_by_text("Status:").first.wait_for(timeout=120000)
    time.sleep(1.0)

    def robot_xy(p):
        return np.array(p.evaluate("""() => { const o =
            window.__viserMutable.nodeRefFromName['/world/robot'];
            return o ? [o.position.x, o.position.y] : null; }"""))
    want = np.array(snap(app).robot_pose[:2]) * WORLD_SCALE
    wait_for(lambda: np.allclose(robot_xy(other), want, atol=1e-4))
    assert np.allclose(robot_xy(page), robot_xy(other), atol=1e-4)
    pose = snap(app).robot_pose
    other.get_by_role("button", name="Reset").click()            # would put it back at start
    other.get_by_text("Not in control").first.wait_for(timeout=20000)
    time.sleep(0.5)
    assert snap(app).state == held and snap(app).robot_pose == pose   # refused
    other.close()


def test_playback_of_a_recording_shows_the_scene(app, browser):
    import subprocess

    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "playback",
                             str(app.recorded_dir), "--port", "0"],
                            stdout=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        url = line.split()[1]
        assert url.startswith("http://127.0.0.1:") and "playbackPath=session.viser" in url
        view = browser.new_page()
        view.set_default_timeout(60000)
        view.goto(url + "&fixedDpr=1")
        wait_for(lambda: view.evaluate("""() => { const s = window.__viserSceneTree;
            return !!(s && s.getState()['/device/housings'] && s.getState()['/world/robot']);
            }"""), timeout=90)
        wait_for(lambda: canvas_pixels(view).std() > 10, timeout=60)
        view.close()
    finally:
        proc.terminate()
        proc.wait(10)
