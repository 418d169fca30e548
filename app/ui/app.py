"""The browser UI in the main process: viser server, scene, panel, plots, hand input.

A frame thread reads the engine process's newest snapshot at `frame_hz` and
writes it to the scene, the gizmo, the status lines and the plots in one
`server.atomic()` block, then flushes (docs/ui.md: 1.3 ms instead of ~13 ms to
the client). Widgets and the gizmo send commands to the engine; the UI holds
no control logic.

Only the controlling client changes anything: buttons check `ControlLock`, every
other widget is held by `WidgetGate`. If the engine process dies, the UI keeps
serving, says so in the status line and to every browser, and offers "Restart
engine"; the `ui` command then never exits 0.
"""

from __future__ import annotations

import sys
import threading
import time

import viser
from viser.theme import TitlebarConfig, TitlebarImage

from app.errors import InputError
from app.recording.live import LiveRecorder
from app.scene.assets import logo_data_url
from app.scene.view import SceneView
from app.session.build import description_of
from app.session.commands import Command, SetWorld
from app.session.process import EngineHandle
from app.session.scenario import default_scenario, load_scenario
from app.ui.control_lock import ControlLock, WidgetGate
from app.ui.hand import HandInput
from app.ui.minimap import Minimap
from app.ui.panel import Panel
from app.ui.plots import Plots
from app.ui.views import CameraViews
from sim.world_file import load_world


class UiApp:
    """engine: the engine process's handle (an `EngineHandle`: `EngineProcess`)."""

    def __init__(self, engine: EngineHandle, host: str = "127.0.0.1", port: int = 8080,
                 frame_hz: float = 30.0, foxglove_port: int | None = None) -> None:
        self.engine = engine
        self.frame_hz = frame_hz
        self.frame_ms = self.frame_cpu_ms = 0.0
        snap, self.timing = engine.current
        spec = engine.spec
        scenario = load_scenario(spec.scenario) if spec.scenario else default_scenario()
        self.desc = description_of(scenario)
        self.world_name = snap.world_name
        world = load_world(scenario.world if spec.scenario else spec.world)
        self.foxglove = None
        if foxglove_port is not None:   # first: a port in use fails before anything serves
            from app.ui.foxglove_live import FoxgloveLive

            self.foxglove = FoxgloveLive(host, foxglove_port, self.desc.sensor.height)
        self.server = viser.ViserServer(host=host, port=port, verbose=False)
        server = self.server
        logo = TitlebarImage(image_url_light=logo_data_url(), image_url_dark=None,
                             image_alt="haptic-teleop", href=None)
        server.gui.configure_theme(show_share_button=False, control_width="large",
                                   titlebar_content=TitlebarConfig(buttons=None, image=logo))
        self.lock = ControlLock(on_release=self._deadman)
        self.gate = WidgetGate(server, self.lock, self._refuse_id)
        self.engine_down: str | None = None   # why the engine is not running, else None
        self.scene = SceneView(server, self.desc, world)
        self.views = CameraViews(server, self.scene)
        self._world_shown = snap.world_name
        self.recorder = LiveRecorder(server, self.desc.sensor.height)
        tabs = server.gui.add_tab_group()
        with tabs.add_tab("Control", viser.Icon.SETTINGS):
            self.panel = Panel(server, self)
            self.minimap = Minimap(server, world, order=self.panel.status.order + 0.5)
            self.hand = HandInput(server, self.scene, self.send, self.gate)
        with tabs.add_tab("Plots", viser.Icon.CHART_LINE):
            self.plots = Plots(server, maxlen=int(frame_hz * 10) + 10)
        self.lock.listeners.append(lambda: self.panel.show_control(self.lock.owner))
        server.on_client_connect(self._connect)
        server.on_client_disconnect(lambda c: self.lock.disconnect(c.client_id))
        self.views.set_initial()
        self.frame(snap, self.timing)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._frames, name="ui-frames", daemon=True)
        self._thread.start()

    @property
    def port(self) -> int:
        return self.server.get_port()

    # -- commands -----------------------------------------------------------------------
    def send(self, command: Command) -> None:
        self.engine.send(command)

    def set_world(self, name: str) -> None:
        if name != self.engine.current[0].world_name:
            self.hand.release()
            self.send(SetWorld(name))

    def camera_names(self) -> tuple[str, ...]:
        return self.views.names()

    def set_camera(self, client, name: str) -> None:
        self.views.set(client, name)

    def refuse(self, client) -> None:
        if client is not None:
            client.add_notification("Not in control", f"client {self.lock.owner} controls; "
                                    "press Take control", auto_close_seconds=3.0)

    def _refuse_id(self, client_id: int) -> None:
        self.refuse(self.server.get_clients().get(client_id))

    def restart_engine(self, client=None) -> None:
        """A fresh engine process (blocks this callback's thread while it starts)."""

        self.engine_down = "restarting"
        try:
            self.engine.restart()
        except (InputError, RuntimeError) as exc:
            self.engine_down = f"did not restart ({exc})"
            if client is not None:
                client.add_notification("Engine", f"restart failed: {exc}", color="red",
                                        auto_close_seconds=10.0)
            return
        self.engine_down = None   # the frames redraw the world if the new engine runs another
        self.hand.release()
        self.panel.resend()
        for c in self.server.get_clients().values():
            c.add_notification("Engine", "engine process restarted", auto_close_seconds=3.0)

    def _watch_engine(self) -> None:
        """Once per frame: notice an engine death, tell everyone, offer the restart."""
        if self.engine_down is not None or self.engine.alive:
            return
        death = self.engine.note_death()
        if death is None:
            return   # stopped on purpose (shutting down)
        self.engine_down = f"died: {death}"
        print(f"haptic-teleop: engine process died ({death}); the UI keeps serving, "
              "press Restart engine", file=sys.stderr, flush=True)
        for c in self.server.get_clients().values():
            c.add_notification("Engine process died", f"{death}. Press Restart engine.",
                               color="red", auto_close_seconds=10.0)

    def _deadman(self) -> None:
        self.hand.release()

    def _connect(self, client) -> None:
        self.lock.connect(client.client_id)
        client.add_notification("Connected", f"you are client {client.client_id}",
                                auto_close_seconds=3.0)

    # -- frames -------------------------------------------------------------------------
    def _frames(self) -> None:
        period = 1.0 / self.frame_hz
        deadline = time.perf_counter()
        while not self._stop.is_set():
            self._watch_engine()
            got = self.engine.latest()
            if got is not None:
                self.frame(*got)
            elif self.engine_down != self._down_shown:
                self.frame(*self.engine.current)   # the last state, with the death shown
            deadline = max(deadline + period, time.perf_counter() - period)
            self._stop.wait(max(0.0, deadline - time.perf_counter()))

    def frame(self, snap, timing: dict) -> None:
        """One UI frame for `snap`; its wall time and CPU time [ms] are kept in `frame_ms`
        and `frame_cpu_ms` (the latter without the time other processes held the core)."""
        t0, c0 = time.perf_counter(), time.thread_time()
        self.timing = timing
        self._down_shown = self.engine_down
        if snap.world_name != self._world_shown:
            self._world_shown = snap.world_name
            self._switch_world(snap.world_name)
        with self.server.atomic():
            self.scene.update(snap)
            self.hand.update(snap)
            self.panel.update(snap, timing, self.engine_down)
            self.plots.update(snap)
            self.views.update(snap)
            self.minimap.update(snap)
        self.recorder.frame(snap)
        self.server.flush()
        if self.foxglove is not None:
            self.foxglove.log(snap)
        self.frame_ms = (time.perf_counter() - t0) * 1e3
        self.frame_cpu_ms = (time.thread_time() - c0) * 1e3

    def _switch_world(self, name: str) -> None:
        try:
            world = load_world(name)
        except InputError:
            return   # a scenario's own world file: keep drawing the last one
        self.scene.set_world(world)
        self.minimap.set_world(world)
        self.plots.clear()
        if self.panel.world.value != name and name in self.panel.world.options:
            self.gate.show(self.panel.world, name)   # follow the engine; send nothing

    def close(self) -> None:
        """E-stop and stop the engine first (device safe), then the frames, then the server."""
        self.engine.shutdown()
        self._stop.set()
        self._thread.join(2.0)
        self.server.stop()
        if self.foxglove is not None:
            self.foxglove.stop()

