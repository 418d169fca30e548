"""haptic-teleop application: kinematics, control, haptic loop, teleoperation, sessions, UI."""
