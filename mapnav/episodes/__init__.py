"""Scripted evaluation: episode files, the true-map geodesic, metrics, running suites, reports.

`suite` validates episode files, `truemap` measures shortest collision-free paths on the world's
true free space (for SPL), `metrics` holds one small class per measure, `runner` runs one episode,
`evaluate` runs a suite across worker processes and `report` aggregates and writes the results.
"""
