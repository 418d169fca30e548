"""The control panel: widgets whose callbacks send engine commands; no control logic here.

Every button passes through `ControlLock.allowed` except E-stop (any client
may stop the device); every other state-changing widget is gated by
`WidgetGate`, which puts a change from anyone but the controller back at the
time of the change. Commands read the gate's accepted values, never a widget's
live one, so all clients keep showing what the engine runs.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import viser

from app.control.controllers import DISPLAY_NAMES
from app.control.faults import FAULT_PRESETS
from app.control.gains import GAIN_PRESETS
from app.errors import InputError
from app.haptics.safety import SafetyState
from app.session.commands import (
    ClearFaults,
    Command,
    EStop,
    InjectFaults,
    LoadScenario,
    Pause,
    Reset,
    SetController,
    SetFeedback,
    SetLegFault,
    Start,
    UseLiveHand,
)
from sim.world_file import shipped_worlds

if TYPE_CHECKING:   # the app builds the panel
    from app.recording.snapshot import Snapshot
    from app.ui.app import UiApp

CONTROLLER_KEYS = {v: k for k, v in DISPLAY_NAMES.items()}


def check_scenario_path(text: str) -> Path:
    """The scenario (shipped name or file) the user typed, or an `InputError`."""
    from app.session.scenario import scenario_path

    path = scenario_path(Path(text.strip()).expanduser()) if text.strip() else Path()
    if not text.strip():
        raise InputError("scenario: type the path of a scenario .toml file")
    if not path.is_file():
        raise InputError(f"scenario {str(path)!r}: no such file")
    return path


def faulty_text(snap: Snapshot) -> str:
    legs = [str(i + 1) for i, f in enumerate(snap.faulty) if f]
    return (f"**Faulty legs:** {', '.join(legs)} ({snap.faults_name})" if legs
            else "**Faulty legs:** none")


def status_text(snap: Snapshot, timing: dict[str, Any], engine_down: str | None = None) -> str:
    """The status lines: state, loop timing and priority, robot, mission (markdown).

    engine_down: why the engine process is not running (None while it runs).
    """
    if engine_down is not None:
        return (f"**Status:** engine process {engine_down} · the device is not driven · "
                "press Restart engine")
    device = str(snap.safety_state)
    if snap.safety_reason and snap.safety_state != SafetyState.RUNNING:
        device += f" ({snap.safety_reason})"
    x, y, _ = snap.robot_pose
    m = snap.mission
    done = m.get("completion_time_s")
    mission = f"goal at {done:.1f} s" if done is not None else f"{snap.t:.1f} s"
    min_c = m.get("min_clearance_m")
    min_c = f"{min_c:.2f}" if min_c is not None else "-"
    return (f"**Status:** {snap.state} · t {snap.t:.1f} s · device {device}\n\n"
            f"loop {snap.loop_rate_hz:.0f} Hz · tick p50 {snap.tick_p50_ms:.2f} / "
            f"p99 {snap.tick_p99_ms:.2f} ms · period p99 "
            f"{timing.get('period_p99_ms', 0.0):.2f} ms · engine "
            f"{timing.get('scheduling', 'normal')}\n\n"
            f"robot x {x:.2f} y {y:.2f} m · mission {mission} · collisions {snap.collisions}"
            f" · clearance {snap.clearance:.2f} m (min {min_c})" + _control_line(snap))


def _control_line(snap: Snapshot) -> str:
    """The inner loop's figures so far (docs/metrics.md), when the engine has them."""
    c = snap.control_metrics
    if not c:
        return ""
    reach = c["reaching_time_s"]
    reach = f"{reach:.2f} s" if math.isfinite(reach) else "not yet"
    return (f"\n\ncontrol: chattering {c['chattering_n_per_s']:.3g} N/s · leg force RMS "
            f"{c['rms_tau_n']:.2f} / max {c['max_tau_n']:.2f} N · reaching {reach} · "
            f"ESO peak {c['eso_peak']:.3g}")


class Panel:
    """Builds the Control tab's widgets; `app` supplies send(), lock, hand, recorder, cameras."""

    def __init__(self, server: viser.ViserServer, app: UiApp) -> None:
        self.server, self.app = server, app
        gui = server.gui
        self.status = gui.add_markdown("**Status:** starting")
        self.faulty = gui.add_markdown("**Faulty legs:** none")
        self.control = gui.add_markdown("**Control:** nobody")
        self.take = gui.add_button("Take control", icon=viser.Icon.HAND_STOP)
        self.take.on_click(self._take)
        self.restart = gui.add_button("Restart engine", color="orange", visible=False,
                                      icon=viser.Icon.REFRESH)
        self.restart.on_click(self._restart)
        with gui.add_folder("Session"):
            self.start = gui.add_button("Start", color="green", icon=viser.Icon.PLAYER_PLAY)
            self.pause = gui.add_button("Pause", icon=viser.Icon.PLAYER_PAUSE)
            self.reset = gui.add_button("Reset", icon=viser.Icon.REFRESH)
            self.estop = gui.add_button("E-stop (Space)", color="red",
                                        icon=viser.Icon.HAND_STOP)
            self.estop_key = gui.add_command("E-stop", hotkey="space",
                                             description="device to its safe state")
            self.world = gui.add_dropdown("World", tuple(shipped_worlds()),
                                          initial_value=app.world_name)
        self._button(self.start, Start)
        self._button(self.pause, Pause)
        self._button(self.reset, Reset)
        self.estop.on_click(lambda e: app.send(EStop("e-stop pressed")))
        self.estop_key.on_trigger(lambda e: app.send(EStop("e-stop (Space)")))
        self._guard(self.world, lambda: app.set_world(self._v(self.world)))
        with gui.add_folder("Controller"):
            self.controller = gui.add_dropdown("Controller", tuple(CONTROLLER_KEYS),
                                               initial_value=DISPLAY_NAMES["proposed"])
            self.gains = gui.add_dropdown("Gain preset", tuple(GAIN_PRESETS),
                                          initial_value="simulation")
        for dropdown in (self.controller, self.gains):
            self._guard(dropdown, lambda: app.send(self._controller_command()))
        self._faults(gui)
        with gui.add_folder("Force feedback"):
            self.fb_on = gui.add_checkbox("Feedback on", True)
            self.fb_gain = gui.add_slider("Feedback gain", min=0.0, max=3.0, step=0.1,
                                          initial_value=1.0)
        for h in (self.fb_on, self.fb_gain):
            self._guard(h, lambda: app.send(self._feedback_command()))
        self._scenario_and_record(gui)
        with gui.add_folder("Camera", expand_by_default=False):
            for name in app.camera_names():
                gui.add_button(name).on_click(self._camera_button(name))
        self.events = gui.add_markdown("")

    def _faults(self, gui) -> None:
        app = self.app
        with gui.add_folder("Faults"):
            self.fault_preset = gui.add_dropdown("Fault preset", tuple(FAULT_PRESETS),
                                                 initial_value="haptic")
            inject = gui.add_button("Inject faults")
            clear = gui.add_button("Clear faults")
            self.leg = gui.add_dropdown("Leg", tuple(str(i) for i in range(1, 7)),
                                        initial_value="1")
            self.rho = gui.add_slider("Leg rho", min=0.0, max=0.9, step=0.05, initial_value=0.0)
            self.bias = gui.add_slider("Leg bias f [N]", min=-5.0, max=5.0, step=0.1,
                                       initial_value=0.0)
        self._button(inject, lambda: InjectFaults(self._v(self.fault_preset)))
        self._button(clear, ClearFaults)
        self._guard(self.fault_preset)
        self._guard(self.leg, self._show_leg)
        for h in (self.rho, self.bias):
            self._guard(h, lambda: app.send(SetLegFault(int(self._v(self.leg)),
                                                        self._v(self.rho), self._v(self.bias))))

    def _controller_command(self) -> SetController:
        return SetController(CONTROLLER_KEYS[self._v(self.controller)], self._v(self.gains))

    def _feedback_command(self) -> SetFeedback:
        return SetFeedback(bool(self._v(self.fb_on)), float(self._v(self.fb_gain)))

    def resend(self) -> None:
        """After an engine restart: the new engine runs what the widgets show."""
        self.app.send(self._controller_command())
        self.app.send(self._feedback_command())
        self._show_leg()

    def _show_leg(self) -> None:
        """The sliders show the chosen leg's fault as the engine runs it."""
        snap = self.app.engine.current[0]
        i = int(self._v(self.leg)) - 1
        self.app.gate.show(self.rho, round(float(snap.rho[i]), 2))
        self.app.gate.show(self.bias, round(float(snap.bias[i]), 1))

    def _scenario_and_record(self, gui) -> None:
        app = self.app
        with gui.add_folder("Scenario", expand_by_default=False):
            self.scenario_path = gui.add_text("Scenario file", "thesis-teleop")
            run = gui.add_button("Run scenario")
            live = gui.add_button("Live hand")
        self._guard(self.scenario_path)
        run.on_click(self._run_scenario)
        self._button(live, UseLiveHand)
        with gui.add_folder("Record", expand_by_default=False):
            self.record = gui.add_button("Start recording", icon=viser.Icon.PLAYER_RECORD)
            self.get_viser = gui.add_button("Download .viser", disabled=True)
            self.get_csv = gui.add_button("Download CSV", disabled=True)
            self.get_mcap = gui.add_button("Download MCAP", disabled=True)
        self.get_mcap.on_click(lambda e: e.client and app.recorder.mcap_bytes and
                               e.client.send_file_download("session.mcap",
                                                           app.recorder.mcap_bytes))
        self.record.on_click(self._toggle_record)
        self.get_viser.on_click(lambda e: e.client and app.recorder.viser_bytes and
                                e.client.send_file_download("session.viser",
                                                            app.recorder.viser_bytes))
        self.get_csv.on_click(lambda e: e.client and e.client.send_file_download(
            "session.csv", app.recorder.csv_text().encode()))

    # -- helpers ----------------------------------------------------------------------
    def _button(self, button: viser.GuiButtonHandle, command: Callable[[], Command]) -> None:
        """A click from the controller sends `command()` (made at the click: current values)."""
        def click(event: viser.GuiEvent) -> None:
            if self.app.lock.allowed(event.client_id):
                self.app.send(command())
            else:
                self.app.refuse(event.client)
        button.on_click(click)

    def _take(self, event: viser.GuiEvent) -> None:
        if event.client_id is not None:
            self.app.lock.take(event.client_id)

    def _camera_button(self, name: str) -> Callable[[viser.GuiEvent], None]:
        def click(event: viser.GuiEvent) -> None:
            if event.client is not None:
                self.app.set_camera(event.client, name)
        return click

    def _guard(self, handle, apply=None) -> None:
        """`apply()` after a change from the controller; anyone else's is put back."""
        self.app.gate.guard(handle, apply)

    def _v(self, handle):
        """The value the controller set (never a refused change still on its way back)."""
        return self.app.gate.value(handle)

    def _restart(self, event: viser.GuiEvent) -> None:
        if self.app.lock.allowed(event.client_id):
            self.app.restart_engine(event.client)
        else:
            self.app.refuse(event.client)

    def _run_scenario(self, event: viser.GuiEvent) -> None:
        """Validated here, in the UI process: a bad file never reaches the engine."""
        from app.session.scenario_check import check_scenario

        if not self.app.lock.allowed(event.client_id):
            self.app.refuse(event.client)
            return
        try:
            path = check_scenario_path(self._v(self.scenario_path))
            check_scenario(path)
        except InputError as exc:
            if event.client is not None:
                event.client.add_notification("Scenario", str(exc), color="red",
                                              auto_close_seconds=5.0)
            return
        self.app.send(LoadScenario(str(path.resolve())))
        self.app.send(Start())

    def _toggle_record(self, event: viser.GuiEvent) -> None:
        if not self.app.lock.allowed(event.client_id):
            self.app.refuse(event.client)
            return
        rec = self.app.recorder
        if rec.recording:
            rec.stop()
            self.record.label = "Start recording"
            self.get_viser.disabled = self.get_csv.disabled = self.get_mcap.disabled = False
        else:
            rec.start()
            self.record.label = "Stop recording"
            self.get_viser.disabled = self.get_csv.disabled = self.get_mcap.disabled = True

    def update(self, snap: Snapshot, timing: dict[str, Any], engine_down: str | None) -> None:
        self.status.content = status_text(snap, timing, engine_down)
        if self.restart.visible != (engine_down is not None):
            self.restart.visible = engine_down is not None
        text = faulty_text(snap)
        if text != self.faulty.content:
            self.faulty.content = text
        events = "Events: " + " · ".join(snap.events[-4:])
        if events != self.events.content:
            self.events.content = events

    def show_control(self, owner: int | None) -> None:
        self.control.content = ("**Control:** nobody (press Take control)" if owner is None
                                else f"**Control:** client {owner}")
