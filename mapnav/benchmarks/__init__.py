"""Benchmarks of the whole stack (`mapnav bench`); the grounding benchmark lives in mapnav.robomap.benchmark."""
