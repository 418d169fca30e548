"""The session engine: device, controller, faults, world, mapping and feedback on one clock.

    operator -> handle wrench -> admittance -> FTC -> Stewart device -> handle pose
    -> robot command -> world -> lidar -> feedback force -> admittance

`SessionEngine.step()` advances one haptic tick (the device's period, 1 ms
simulated); every `world_period` [s] (default 10 ms) the handle position is
mapped to a robot command and the world advances; the lidar scans at 5 Hz of
world time inside it. The feedback force is rendered from the latest scan
re-expressed in the robot's current pose; since the robot moves only at world
steps, it is rendered there and ramped linearly over the next world period,
so the handle feels a force that changes every haptic tick without steps (one
world period, 10 ms, of added latency). The same engine
serves headless runs (`run`, as fast as possible) and the browser UI (paced
in its own process, `app.session.process`). Commands (start, pause, reset,
e-stop, controller, faults, feedback, live hand; the UI's are the dataclasses
of `app.session.commands`) take effect at the next tick.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from enum import StrEnum
from typing import TYPE_CHECKING

import numpy as np

from app.control.controllers import DISPLAY_NAMES
from app.control.faults import NO_FAULTS, FaultSet, LegFault, Signal
from app.control.gains import GAIN_PRESETS
from app.control.metrics import MetricsAccumulator, onsets_of
from app.devices.description import DeviceDescription
from app.devices.haptic_device import HapticDevice
from app.haptics.build import HapticConfig, build_controller, build_loop
from app.haptics.loop import HapticSample
from app.haptics.operators import LiveHand, Operator
from app.recording.snapshot import Snapshot
from app.teleop.feedback import FeedbackConfig, FeedbackRenderer
from app.teleop.mapping import HandleMapping
from app.teleop.mission import Mission
from sim.world import WorldSpec
from sim.world_sim import WorldSim, WorldSimConfig

if TYPE_CHECKING:   # only a type here
    from sim.lidar import LaserScan


class SessionState(StrEnum):
    """Where a session is; the values are what snapshots, files and the UI show."""

    READY = "ready"        # at rest at home, the world at its start
    RUNNING = "running"    # the handle drives the robot, the mission clock runs
    PAUSED = "paused"      # the device is live, the robot and the mission clock wait
    STOPPED = "stopped"    # e-stopped: the device safe, the robot stopped
    DONE = "done"          # the goal was reached


def faults_from(faults: FaultSet, start: float) -> FaultSet:
    """`faults` with every leg's fault starting at `start` [s] (signals keep absolute time)."""
    return FaultSet(tuple(dataclasses.replace(f, start=start, end=None) for f in faults.legs),
                    faults.name)


class SessionEngine:
    """One teleoperation session.

    operator: None (a live hand the UI drives), or a scripted `Operator`; its
    `update(world)` is called at the world rate (the pilot uses it to look at the
    robot and the scan).
    """

    def __init__(self, device: HapticDevice, desc: DeviceDescription, world: WorldSpec,
                 haptic: HapticConfig | None = None, mapping: HandleMapping | None = None,
                 feedback: FeedbackConfig | None = None, operator: Operator | None = None,
                 seed: int = 0,
                 world_period: float = 0.01, feedback_gain: float = 1.0) -> None:
        self.device, self.desc, self.world_spec = device, desc, world
        self.haptic = haptic or HapticConfig()
        self.mapping = mapping or HandleMapping()
        self.feedback = FeedbackRenderer(feedback or FeedbackConfig(), self.mapping.robot)
        self.feedback_gain = feedback_gain
        self.live_hand = LiveHand()
        self.operator = operator
        self.seed = seed
        self.world = WorldSim(world, seed=seed, config=WorldSimConfig(robot=self.mapping.robot))
        self.loop = build_loop(device, desc, self.haptic, operator=self._hand())
        self.mission = Mission.for_world(world, self.feedback.config.influence_distance_m)
        self.world_ticks = max(1, int(round(world_period / device.period)))
        self.events: list[str] = []
        self.gains_preset = "simulation"
        self.on_tick: Callable[[SessionEngine], None] | None = None
        self.reset()

    def _hand(self) -> Operator:
        return self.operator if self.operator is not None else self.live_hand

    # -- commands -------------------------------------------------------------------
    def reset(self) -> None:
        """Device at rest at home (tared), world at the start, mission cleared: `ready`."""
        self.loop.reset()
        self.world.reset()
        self.feedback.reset()
        self.mission.reset()
        if self.operator is not None:
            self.operator.reset()
        self.live_hand.release()
        self.state = SessionState.READY
        self.ticks = 0
        self.mission_time = 0.0  # [s] spent running
        self._world_phase = 0
        self._feedback_force = np.zeros(2)
        self._force_from = self._force_to = np.zeros(2)
        self._last_scan: LaserScan | None = None
        self._path = [self.world.robot_pose[:2]]
        if self.loop.last is None:   # HapticLoop.reset ticks while it settles and tares
            raise RuntimeError("the haptic loop made no tick at reset: settle_time + "
                               "tare_time must be > 0")
        self.sample: HapticSample = self.loop.last
        # chattering, leg forces, reaching, ESO peak of the run so far (docs/metrics.md)
        self.control_metrics = MetricsAccumulator(onsets_of(self.loop.faults))
        self.events.append("reset")

    def start(self) -> None:
        if self.state in (SessionState.READY, SessionState.PAUSED):
            self.state = SessionState.RUNNING

    def pause(self) -> None:
        if self.state == SessionState.RUNNING:
            self.state = SessionState.PAUSED

    def estop(self, reason: str = "e-stop pressed") -> None:
        """Device to the safe state (hold, then forces off), robot stopped."""
        self.loop.safety.trip(self.loop.t, reason)
        self.world.set_command(0.0, 0.0)
        self.live_hand.release()
        self.state = SessionState.STOPPED
        self.events.append(reason)

    def set_controller(self, name: str, preset: str | None = None,
                       **overrides: float) -> None:
        """Swap the inner-loop controller (observer state starts from the current pose)."""
        gains = GAIN_PRESETS[preset] if preset else self.haptic.gains
        gains = gains.replace(**overrides) if overrides else gains
        self.haptic = dataclasses.replace(self.haptic, controller=name, gains=gains)
        controller = build_controller(self.desc, self.haptic, self.device.period)
        controller.reset(self.loop.last.pose if self.loop.last else self.loop.geometry.home)
        self.loop.controller = controller
        self.gains_preset = preset or self.gains_preset
        self.events.append(f"controller {DISPLAY_NAMES[name]} ({self.gains_preset})")

    def inject_faults(self, faults: FaultSet, start: float | None = None) -> None:
        """Apply a fault set from `start` [s] (default now); legs keep their own signals."""
        start = self.loop.t if start is None else start
        self.loop.faults = faults_from(faults, start)
        for onset in onsets_of(self.loop.faults):
            self.control_metrics.note_onset(onset)
        self.events.append(f"faults {faults.name} from {start:.2f} s")

    def set_leg_fault(self, leg: int, rho: float, bias: float) -> None:
        """Constant fault on leg 1..6 from now: lost effectiveness rho [0..1], bias [N]."""
        others = tuple(f for f in self.loop.faults.legs if f.leg != leg)
        fault = LegFault(leg, Signal(float(rho)), Signal(float(bias)), self.loop.t)
        legs = others + ((fault,) if rho or bias else ())
        self.loop.faults = FaultSet(tuple(sorted(legs, key=lambda f: f.leg)), "custom")
        self.control_metrics.note_onset(self.loop.t)
        self.events.append(f"leg {leg}: rho {rho:g}, bias {bias:g} N")

    def clear_faults(self) -> None:
        self.loop.faults = NO_FAULTS
        self.events.append("faults cleared")

    @property
    def feedback_force(self) -> np.ndarray:
        """The feedback force [N] (2,) handle frame rendered at the last world step (a copy)."""
        return self._feedback_force.copy()

    def set_feedback(self, enabled: bool, gain: float | None = None) -> None:
        self.feedback.enabled = bool(enabled)
        if gain is not None:
            self.feedback_gain = float(gain)
        self.events.append(f"feedback {'on' if enabled else 'off'} (gain {self.feedback_gain:g})")

    def set_hand_target(self, offset: Sequence[float]) -> None:
        """The live hand grabs the handle towards `offset` (x, y[, z]) from home [m]."""
        full = np.zeros(6)
        full[:len(offset)] = offset
        self.live_hand.set_target(full)

    def release_hand(self) -> None:
        self.live_hand.release()

    def set_operator(self, operator: Operator | None) -> None:
        """Replace the operator (None: the live hand) from the next tick."""
        self.operator = operator
        self.loop.operator = self._hand()
        if operator is not None:
            operator.reset()

    # -- the clock ------------------------------------------------------------------
    @property
    def t(self) -> float:
        return self.loop.t

    def step(self) -> None:
        """One haptic tick, in every state: the device is live (a real one must be held, and
        the handle can be felt while ready or paused). The world and the mission clock
        advance only once started (the world also after an e-stop or the goal, so the
        robot stops physically)."""
        world_live = self.state in (SessionState.RUNNING, SessionState.STOPPED,
                                    SessionState.DONE)
        if world_live:
            if self._world_phase == 0:
                self._world_step()
            self._world_phase = (self._world_phase + 1) % self.world_ticks
            a = (self._world_phase or self.world_ticks) / self.world_ticks
            force = self._force_from + a * (self._force_to - self._force_from)
        else:
            force = self._force_to
        self._feedback_force = force
        self.sample = s = self.loop.tick(np.array([force[0], force[1], 0.0, 0.0, 0.0, 0.0]))
        if s.control is not None:
            self.control_metrics.add(s.t, s.tau_command, s.control.s, s.control.x3_hat)
        self.ticks += 1
        if self.state == SessionState.RUNNING:
            self.mission_time += self.device.period
        if self.on_tick is not None:
            self.on_tick(self)

    def _world_step(self) -> None:
        dt = self.world_ticks * self.device.period
        if self.operator is not None:
            self.operator.update(self.world)
        if self.state == SessionState.RUNNING and self.loop.safety.running:
            x, y = self.sample.handle_offset[:2]
            self.world.set_command(*self.mapping.command(float(x), float(y)))
        else:
            self.world.set_command(0.0, 0.0)
        self.world.step(dt)
        force = self._feedback_force
        if self.state == SessionState.RUNNING:
            self.mission.update(self.mission_time, dt, self.world.robot_pose,
                                self.world.clearance, math.hypot(force[0], force[1]),
                                self.world.collisions)
        if self.mission.completed and self.state == SessionState.RUNNING:
            self.state = SessionState.DONE
            self.world.set_command(0.0, 0.0)
            self.events.append(f"goal reached at {self.mission.completion_time_s:.1f} s")
        scan = self.world.latest_scan
        if scan is not None and scan is not self._last_scan:
            self._last_scan = scan
            self.feedback.update_scan(scan, self.world.scan_pose)
        self._force_from = self._force_to
        self._force_to = self.feedback.force(self.world.robot_pose,
                                             self.world.robot_velocity) * self.feedback_gain
        p = self.world.robot_pose[:2]
        if math.dist(p, self._path[-1]) >= 0.05:
            self._path.append(p)

    def run(self, duration: float, progress: Callable[[float], None] | None = None,
            stop_at_goal: bool = True) -> None:
        """Headless: start and tick until `duration` [s] of session time (or the goal)."""
        self.start()
        n = int(round(duration / self.device.period))
        every = int(round(1.0 / self.device.period))
        for k in range(n):
            self.step()
            if progress is not None and k % every == 0:
                progress(self.t)
            if stop_at_goal and self.state == SessionState.DONE:
                break
        if progress is not None:
            progress(self.t)

    # -- what a user watches --------------------------------------------------------
    def snapshot(self) -> Snapshot:
        s, world, loop = self.sample, self.world, self.loop
        scan = world.latest_scan
        target = self._hand().hand_target(self.t)
        safety = loop.safety
        status = self._status()
        return Snapshot(
            t=self.mission_time, loop_t=s.t, state=self.state, status=status,
            controller=DISPLAY_NAMES[self.haptic.controller],
            gains_preset=self.gains_preset,
            pose=s.pose, reference=s.reference.pose, tracking_error=s.tracking_error,
            handle_xy=s.handle_offset[:2].copy(), wrench_hand=s.wrench_hand,
            wrench_sensor=s.wrench_sensor, feedback_force=self._feedback_force.copy(),
            tau_command=s.tau_command, tau_applied=s.tau_applied,
            leg_limit=float(min(self.desc.actuator.max_force, self.haptic.safety.max_leg_force)),
            rho=s.faults.rho, bias=s.faults.bias, faulty=s.faults.faulty,
            faults_name=loop.faults.name, safety_state=safety.state,
            safety_reason=safety.last_reason, feedback_enabled=self.feedback.enabled,
            hand_target=None if target is None else np.asarray(target, float),
            world_name=self.world_spec.name, robot_pose=world.robot_pose,
            robot_velocity=world.robot_velocity, robot_command=world.command,
            scan_ranges=None if scan is None else np.asarray(scan.ranges, float),
            scan_pose=world.scan_pose, scan_angle_min=scan.angle_min if scan else 0.0,
            scan_angle_increment=scan.angle_increment if scan else 0.0,
            path=np.array(self._path), collisions=world.collisions,
            clearance=float(world.clearance), mission=self.mission.metrics(),
            control_metrics=self.control_metrics.value(),
            events=tuple(self.events[-8:]))

    def _status(self) -> str:
        safety = self.loop.safety
        text = f"{self.state}, t = {self.mission_time:.1f} s, device {safety.state}"
        if safety.last_reason and not safety.running:
            text += f" ({safety.last_reason})"
        return text
