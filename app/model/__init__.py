"""The device's mathematical model: kinematics, dynamics, handle wrench, identified-model files."""
