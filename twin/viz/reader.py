"""Read a recording back (rerun's own reader): the rows logged to each entity path."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import pyarrow as pa
from rerun.chunk import RrdReader


def entity_rows(path: str | Path) -> dict[str, list[dict]]:
    """Entity path (without the leading slash) → its rows (column → value), in ``tick`` order."""
    rows: dict[str, list[dict]] = defaultdict(list)
    for chunk in RrdReader(str(path)).stream():
        batch = chunk.to_record_batch()
        columns = {
            field.name: batch.column(field.name).to_pylist()
            for field in batch.schema
            if not pa.types.is_timestamp(field.type)  # wall-clock log_time: not needed, not convertible
        }
        for k in range(batch.num_rows):
            rows[str(chunk.entity_path).lstrip("/")].append({name: values[k] for name, values in columns.items()})
    for entity in rows.values():
        entity.sort(key=lambda row: (row.get("tick") is not None, row.get("tick") or 0))
    return dict(rows)
