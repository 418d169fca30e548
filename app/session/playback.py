"""`haptic-teleop playback DIR`: serve a run's session.viser to viser's own client.

Two files are served straight from where they are, nothing is copied: viser's
client page (`index.html` in the installed viser package) and the run's
recording. Open the printed URL; the client plays `?playbackPath=session.viser`.
A bad or busy port is an `InputError` before anything is served.
"""

from __future__ import annotations

import contextlib
import errno
import http.server
from importlib import resources
from pathlib import Path

from app.errors import InputError

DEFAULT_PORT = 8081
RECORDING = "session.viser"


def check_port(port: int) -> None:
    if not 0 <= port <= 65535:
        raise InputError(f"--port {port}: must be in 0..65535 (0: any free port)")


def recording_of(folder: Path) -> Path:
    rec = folder / RECORDING
    if not rec.is_file():
        raise InputError(f"{rec}: no recording here (run with `haptic-teleop run ... --out DIR`)")
    return rec


def make_server(rec: Path, client_page: Path, port: int) -> http.server.ThreadingHTTPServer:
    """An HTTP server on 127.0.0.1:`port` (0: any free) with exactly two files."""
    files = {"/": (client_page, "text/html"), "/index.html": (client_page, "text/html"),
             f"/{RECORDING}": (rec, "application/octet-stream")}

    class Handler(http.server.BaseHTTPRequestHandler):
        def do_GET(self) -> None:   # noqa: N802 - http.server's name
            entry = files.get(self.path.split("?", 1)[0])
            if entry is None:
                self.send_error(404)
                return
            path, ctype = entry
            data = path.read_bytes()
            self.send_response(200)
            self.send_header("Content-Type", ctype)
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)

        def log_message(self, *args) -> None:   # quiet: one line is the whole output
            pass

    try:
        return http.server.ThreadingHTTPServer(("127.0.0.1", port), Handler)
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE:
            raise InputError(f"--port {port}: already in use on 127.0.0.1 (choose another "
                             "--port, or --port 0 for any free port)") from None
        raise InputError(f"--port {port}: cannot serve there ({exc.strerror})") from None


def serve(folder: Path, port: int = DEFAULT_PORT) -> int:
    """Serve until Ctrl-C; exit code 0."""
    check_port(port)
    rec = recording_of(folder)
    client = resources.files("viser") / "client" / "build" / "index.html"
    with resources.as_file(client) as page, make_server(rec, Path(page), port) as httpd:
        bound = httpd.server_address[1]
        print(f"playback: http://127.0.0.1:{bound}/index.html?playbackPath={RECORDING} "
              "(Ctrl-C to stop)", flush=True)
        with contextlib.suppress(KeyboardInterrupt):
            httpd.serve_forever()
    return 0
