"""Models layer: UAV kinematics (ch. 2) and the world (targets, wind, scalar fields)."""
