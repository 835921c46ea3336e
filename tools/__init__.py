"""Maintenance scripts (calibration) — not imported by the environments."""
