"""The scripted pilot as an operator of the haptic device.

At the world rate it asks `app.teleop.pilot.Pilot` for the handle position
that would drive the robot along the route, and pushes the handle there with
a virtual hand. Like a person it leans in: since the hand's spring meets the
admittance's, a held target puts the handle only K_h / (K_h + K) of the way
(`HandConfig.equilibrium_fraction`), so the pilot aims that much farther. The
force feedback then pushes the handle back against the hand, and the robot
slows, whether or not the pilot is careful: the pilot pushes with at most
`PILOT_MAX_FORCE` (a firm push, a little more than the 8 N full travel needs), so
feedback at its 10 N limit stops even a careless pilot short of the obstacle.
"""

from __future__ import annotations

import numpy as np

from app.haptics.operators import HandConfig, spring_damper
from app.teleop.pilot import Pilot
from sim.world_sim import WorldSim

PILOT_MAX_FORCE = 10.0  # [N]


class PilotOperator:
    """An `app.haptics.operators.Operator`. pilot: the route follower; hand: the virtual
    hand's spring; admittance_stiffness [N/m]: the device's K for x and y (to lean in by)."""

    def __init__(self, pilot: Pilot, hand: HandConfig | None = None,
                 admittance_stiffness: float = 800.0) -> None:
        self.pilot = pilot
        self.hand = hand or HandConfig(max_force=PILOT_MAX_FORCE)
        self.gain = (1.0 / self.hand.equilibrium_fraction(admittance_stiffness, 0),
                     1.0 / self.hand.equilibrium_fraction(admittance_stiffness, 1))
        self.last_target = np.zeros(6)

    def reset(self) -> None:
        self.pilot.reset()
        self.last_target = np.zeros(6)

    def update(self, world: WorldSim) -> None:
        """Look at the robot and the latest scan; choose where to hold the handle."""
        x, y = self.pilot.wanted_handle(world.robot_pose, world.latest_scan, world.scan_pose)
        target = np.zeros(6)
        target[0], target[1] = x * self.gain[0], y * self.gain[1]
        self.last_target = target

    def hand_target(self, t: float) -> np.ndarray | None:
        return self.last_target

    def hand_wrench(self, t: float, handle_offset: np.ndarray,
                    handle_velocity: np.ndarray) -> np.ndarray | None:
        return spring_damper(self.hand, self.last_target, handle_offset, handle_velocity)
