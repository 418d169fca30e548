"""Backends of `app.device.HapticDevice`: simulated (MuJoCo), ideal (test mock), hardware."""
