"""Simulation: world descriptions, the differential-drive robot, its camera, and scene building."""
