"""Reading a ``twin train`` run directory's evaluations, for the benchmark scripts that plot and table them."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path


def evaluation_rows(run: Path, column: str) -> tuple[dict, list[dict[str, str]]]:
    """The run's config and the ``log.csv`` rows that hold an evaluation in ``column`` (the others are training-only
    rows); a clear error when ``run`` is not a run directory or has not evaluated yet."""
    config_path, log_path = run / "config.json", run / "log.csv"
    for path in (config_path, log_path):
        if not path.is_file():
            raise ValueError(f"{run} is not a training run directory: {path.name} is missing")
    with open(log_path, newline="") as f:
        rows = [row for row in csv.DictReader(f) if not math.isnan(float(row[column]))]
    if not rows:
        raise ValueError(f"{log_path} holds no evaluation yet")
    return json.loads(config_path.read_text()), rows
