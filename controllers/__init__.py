"""Placeholder package; see SPEC §1."""
