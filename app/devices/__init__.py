"""The haptic device: its description and parts, the `HapticDevice` interface, its backends
(simulated in MuJoCo, ideal test mock, hardware) and the `device` and `hw` commands."""
