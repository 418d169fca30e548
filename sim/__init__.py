"""Simulated things: the MuJoCo Stewart device, the pymunk world, the robot, its lidar.

Never imports app/."""
