"""Simulated things: the MuJoCo Stewart device, the pymunk world, the robot and its lidar. Never imports app/."""
