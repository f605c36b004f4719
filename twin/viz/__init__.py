"""Episode visualization with rerun (SPEC §7): recordings written through a file sink."""
