"""The 3D scene of the device and the world in viser, shared by the live UI and the replay file."""
