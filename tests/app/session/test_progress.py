"""The headless progress bar: one redrawn line on a terminal, a line per 10 % elsewhere."""

from __future__ import annotations

import io

from app.session.progress import ProgressBar


def feed(bar: ProgressBar, duration: float, step: float) -> None:
    t = 0.0
    while t <= duration + 1e-9:
        bar.update(t, duration)
        t += step
    bar.close()


def test_log_gets_a_line_every_ten_percent_not_every_second():
    out = io.StringIO()
    feed(ProgressBar(out, tty=False), duration=200.0, step=1.0)
    lines = out.getvalue().splitlines()
    assert len(lines) == 11 and "\r" not in out.getvalue()
    assert lines[0].strip().startswith("0 %") and lines[-1].strip().startswith("100 %")


def test_terminal_redraws_one_line():
    out = io.StringIO()
    feed(ProgressBar(out, tty=True, redraw_hz=1e9), duration=20.0, step=1.0)
    text = out.getvalue()
    assert text.count("\n") == 1 and text.endswith("\n")
    assert text.count("\r") == 21 and "20.0 / 20 s" in text.rsplit("\r", 1)[1]


def test_terminal_redraw_is_throttled():
    out = io.StringIO()
    feed(ProgressBar(out, tty=True, redraw_hz=1e-3), duration=200.0, step=1.0)
    assert out.getvalue().count("\r") == 2    # the first and the final state
