"""Scenario data files and MJCF models (data, not code)."""
