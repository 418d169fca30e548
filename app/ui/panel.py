"""The control panel: widgets whose callbacks send engine commands; no control logic here.

Every callback passes through `ControlLock.allowed` except E-stop (any
client may stop the device). A refused widget change is put back to the value
it had, so all clients keep showing what the engine runs.
"""

from __future__ import annotations

from pathlib import Path

import viser

from app.control.controllers import DISPLAY_NAMES
from app.control.faults import PRESETS as FAULT_PRESETS
from app.control.gains import PRESETS as GAIN_PRESETS
from app.errors import InputError
from app.teleop.world_file import shipped_worlds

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


def faulty_text(snap) -> str:
    legs = [str(i + 1) for i, f in enumerate(snap.faulty) if f]
    return (f"**Faulty legs:** {', '.join(legs)} ({snap.faults_name})" if legs
            else "**Faulty legs:** none")


def status_text(snap, timing: dict, engine_alive: bool = True) -> str:
    """The status lines: state, loop timing, robot, mission (markdown)."""
    if not engine_alive:
        return "**Status:** engine process stopped"
    device = snap.safety_state
    if snap.safety_reason and device != "running":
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
            f"{timing.get('period_p99_ms', 0.0):.2f} ms\n\n"
            f"robot x {x:.2f} y {y:.2f} m · mission {mission} · collisions {snap.collisions}"
            f" · clearance {snap.clearance:.2f} m (min {min_c})")


class Panel:
    """Builds the Control tab's widgets; `app` supplies send(), lock, hand, recorder, cameras."""

    def __init__(self, server: viser.ViserServer, app) -> None:
        self.server, self.app = server, app
        gui = server.gui
        self.status = gui.add_markdown("**Status:** starting")
        self.faulty = gui.add_markdown("**Faulty legs:** none")
        self.control = gui.add_markdown("**Control:** nobody")
        self.take = gui.add_button("Take control", icon=viser.Icon.HAND_STOP)
        self.take.on_click(lambda e: e.client_id is not None and app.lock.take(e.client_id))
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
        self._button(self.start, "start")
        self._button(self.pause, "pause")
        self._button(self.reset, "reset")
        self.estop.on_click(lambda e: app.send("estop", reason="e-stop pressed"))
        self.estop_key.on_trigger(lambda e: app.send("estop", reason="e-stop (Space)"))
        self._guard(self.world, lambda h: app.set_world(h.value))
        with gui.add_folder("Controller"):
            self.controller = gui.add_dropdown("Controller", tuple(CONTROLLER_KEYS),
                                               initial_value=DISPLAY_NAMES["proposed"])
            self.gains = gui.add_dropdown("Gain preset", tuple(GAIN_PRESETS),
                                          initial_value="simulation")
        for h in (self.controller, self.gains):
            self._guard(h, lambda _h: app.send(
                "set_controller", name=CONTROLLER_KEYS[self.controller.value],
                preset=self.gains.value))
        self._faults(gui)
        with gui.add_folder("Force feedback"):
            self.fb_on = gui.add_checkbox("Feedback on", True)
            self.fb_gain = gui.add_slider("Feedback gain", min=0.0, max=3.0, step=0.1,
                                          initial_value=1.0)
        for h in (self.fb_on, self.fb_gain):
            self._guard(h, lambda _h: app.send("set_feedback", enabled=self.fb_on.value,
                                               gain=self.fb_gain.value))
        self._scenario_and_record(gui)
        with gui.add_folder("Camera", expand_by_default=False):
            for name in app.camera_names():
                gui.add_button(name).on_click(
                    lambda e, n=name: e.client is not None and app.set_camera(e.client, n))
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
        self._button(inject, "inject_faults", lambda: {"preset": self.fault_preset.value})
        self._button(clear, "clear_faults")
        for h in (self.rho, self.bias):
            self._guard(h, lambda _h: app.send("set_leg_fault", leg=int(self.leg.value),
                                               rho=self.rho.value, bias=self.bias.value))

    def _scenario_and_record(self, gui) -> None:
        app = self.app
        with gui.add_folder("Scenario", expand_by_default=False):
            self.scenario_path = gui.add_text("Scenario file", "thesis-teleop")
            run = gui.add_button("Run scenario")
            live = gui.add_button("Live hand")
        run.on_click(self._run_scenario)
        self._button(live, "set_operator", lambda: {"operator": None})
        with gui.add_folder("Record", expand_by_default=False):
            self.record = gui.add_button("Start recording", icon=viser.Icon.PLAYER_RECORD)
            self.get_viser = gui.add_button("Download .viser", disabled=True)
            self.get_csv = gui.add_button("Download CSV", disabled=True)
        self.record.on_click(self._toggle_record)
        self.get_viser.on_click(lambda e: e.client and app.recorder.viser_bytes and
                                e.client.send_file_download("session.viser",
                                                            app.recorder.viser_bytes))
        self.get_csv.on_click(lambda e: e.client and e.client.send_file_download(
            "session.csv", app.recorder.csv_text().encode()))

    # -- helpers ----------------------------------------------------------------------
    def _button(self, button, cmd: str, args=dict) -> None:
        def click(event) -> None:
            if self.app.lock.allowed(event.client_id):
                self.app.send(cmd, **args())
            else:
                self.app.refuse(event.client)
        button.on_click(click)

    def _guard(self, handle, apply) -> None:
        """Apply a widget change from the controller; put anyone else's back."""
        state = {"value": handle.value, "reverting": False}

        def changed(event) -> None:
            if state["reverting"]:
                state["reverting"] = False
                return
            if self.app.lock.allowed(event.client_id):
                state["value"] = handle.value
                apply(handle)
            else:
                state["reverting"] = True
                handle.value = state["value"]
                self.app.refuse(event.client)
        handle.on_update(changed)

    def _run_scenario(self, event) -> None:
        if not self.app.lock.allowed(event.client_id):
            self.app.refuse(event.client)
            return
        try:
            path = check_scenario_path(self.scenario_path.value)
        except InputError as exc:
            if event.client is not None:
                event.client.add_notification("Scenario", str(exc), color="red",
                                              auto_close_seconds=5.0)
            return
        self.app.send("load_scenario", path=str(path.resolve()))
        self.app.send("start")

    def _toggle_record(self, event) -> None:
        rec = self.app.recorder
        if rec.recording:
            rec.stop()
            self.record.label = "Start recording"
            self.get_viser.disabled = self.get_csv.disabled = False
        else:
            rec.start()
            self.record.label = "Stop recording"
            self.get_viser.disabled = self.get_csv.disabled = True

    def update(self, snap, timing: dict, alive: bool) -> None:
        self.status.content = status_text(snap, timing, alive)
        text = faulty_text(snap)
        if text != self.faulty.content:
            self.faulty.content = text
        events = "Events: " + " · ".join(snap.events[-4:])
        if events != self.events.content:
            self.events.content = events

    def show_control(self, owner: int | None) -> None:
        self.control.content = ("**Control:** nobody (press Take control)" if owner is None
                                else f"**Control:** client {owner}")
