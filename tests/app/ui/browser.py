"""Headless Chromium (Debian's, never downloaded) driven by Playwright for the UI tests."""

from __future__ import annotations

import contextlib
import io
import os
import tempfile

import numpy as np

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--enable-unsafe-swiftshader",
        "--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE 127.0.0.1"]   # hard offline
VIEWPORT = {"width": 1280, "height": 800}


def launch(playwright):
    """A fresh-profile context on /usr/bin/chromium; a missing browser is an error, not a skip."""
    if not os.path.exists(CHROMIUM):
        raise RuntimeError(f"{CHROMIUM} is missing: install Debian's chromium (see the README)")
    return playwright.chromium.launch_persistent_context(
        tempfile.mkdtemp(prefix="chromium-profile-"), executable_path=CHROMIUM, headless=True,
        args=ARGS, viewport=VIEWPORT)


def open_ui(ctx, port: int):
    page = ctx.pages[0] if ctx.pages else ctx.new_page()
    page.set_default_timeout(60000)   # 2 shared cores with software WebGL can be slow
    page.goto(f"http://127.0.0.1:{port}/?fixedDpr=1")
    page.get_by_text("Status:").first.wait_for(timeout=120000)
    close_toasts(page)
    return page


def close_toasts(page) -> None:
    """The software-WebGL toast covers the canvas's top-left corner."""
    from playwright.sync_api import Error

    alerts = page.get_by_role("alert")
    for i in range(alerts.count()):
        # an auto-closing notification may go away by itself meanwhile
        with contextlib.suppress(Error):
            alerts.nth(i).get_by_role("button").first.click(timeout=2000)


def canvas_box(page) -> dict:
    """CSS-pixel box of the 3D canvas (the largest canvas; the first is a 0x0 2D one)."""
    return page.evaluate("""() => {
        let best = null;
        for (const c of document.querySelectorAll('canvas')) {
            const r = c.getBoundingClientRect();
            if (!best || r.width * r.height > best.width * best.height)
                best = {x: r.x, y: r.y, width: r.width, height: r.height};
        }
        return best; }""")


def canvas_pixels(page) -> np.ndarray:
    from PIL import Image

    box = canvas_box(page)
    png = page.screenshot(clip=box, timeout=180000)   # 2 shared cores, software WebGL
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), float)


def project(camera, box: dict, point) -> tuple[float, float]:
    """Scene point -> page CSS pixels, with the client's perspective camera."""
    pos, look, up = (np.asarray(v, float) for v in (camera.position, camera.look_at,
                                                     camera.up_direction))
    f = (look - pos) / np.linalg.norm(look - pos)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    d = np.asarray(point, float) - pos
    z = d @ f
    t = np.tan(camera.fov / 2)
    aspect = box["width"] / box["height"]
    nx, ny = (d @ r) / (z * t * aspect), (d @ u) / (z * t)
    return box["x"] + (nx + 1) / 2 * box["width"], box["y"] + (1 - ny) / 2 * box["height"]


def panel_box(page) -> dict:
    """CSS-pixel box of viser's control panel (the paper holding the "Connected" title)."""
    return page.evaluate("""() => {
        for (const e of document.querySelectorAll('.mantine-Paper-root')) {
            const r = e.getBoundingClientRect();
            if (r.height > 200 && e.innerText.includes('Take control'))
                return {x: r.x, y: r.y, width: r.width, height: r.height};
        }
        return null; }""")


def drawn_fraction(page, tolerance: float = 12.0) -> float:
    """Area of the bounding box of non-background canvas pixels / canvas area. The panel
    (and its shadow), and the orientation gizmo in the bottom-left corner, count as
    background: what is under the panel is not seen."""
    pixels = canvas_pixels(page)
    box, panel = canvas_box(page), panel_box(page)
    background = pixels[2, pixels.shape[1] // 2]
    drawn = np.abs(pixels - background).max(axis=2) > tolerance
    if panel is not None:
        x0 = int(panel["x"] - box["x"]) - 12
        drawn[:, max(0, x0):] = False
    drawn[-90:, :90] = False
    rows, cols = np.nonzero(drawn)
    if not len(rows):
        return 0.0
    area = (rows.max() - rows.min() + 1) * (cols.max() - cols.min() + 1)
    return float(area / drawn.size)
