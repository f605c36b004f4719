"""Scenario versions: what run configs, checkpoints and calibration files record, so a changed scenario is noticed.

A version reads ``<domain VERSION>.<file version>+<digest>``; the physics twin's is
``physics-<twin VERSION>.<file version>+<digest>``.  The digest depends on the fidelity,
so an edit flags exactly the runs it can change:

* **abstract** — the scenario file's text without its ``[physics]`` table: an edit of the
  twin's settings leaves abstract runs resumable;
* **physics** — the whole file and every ``scenes/`` file the twin composes its arena
  from (arena, objects, robots, as the physics module lists them): an MJCF edit flags
  twin checkpoints and calibration files.

Before versions depended on the fidelity, both digested the whole file.  A file
without a ``[physics]`` table keeps that digest (its text is all abstract); for the
others, ``scenes/legacy_versions.toml`` maps the abstract contents that runs were
recorded on to the whole-file digest they recorded, and the abstract version keeps
that name, so those runs still resume.
"""

from __future__ import annotations

import hashlib
import re
import tomllib
from functools import cache
from importlib import resources
from pathlib import Path

from twin.scenario import ScenarioFileError

PHYSICS_TABLE = "physics"
DIGEST_CHARS = 8

# a table header on a line of its own: [name], [name.sub], [[name.sub]], the first key bare or quoted
_HEADER = re.compile(r"""^\s*\[\[?\s*(?:"([^"]*)"|'([^']*)'|([A-Za-z_][A-Za-z0-9_-]*))\s*[.\]]""")


def digest(*parts: bytes) -> str:
    h = hashlib.sha256()
    for part in parts:
        h.update(part)
    return h.hexdigest()[:DIGEST_CHARS]


def abstract_text(text: str, path: Path) -> str:
    """The scenario file's text without its ``[physics]`` table (and its sub-tables)."""
    kept, in_physics = [], False
    for line in text.splitlines(keepends=True):
        header = _HEADER.match(line)
        if header:
            in_physics = next(g for g in header.groups() if g is not None) == PHYSICS_TABLE
        if not in_physics:
            kept.append(line)
    out = "".join(kept)
    expected = tomllib.loads(text)
    expected.pop(PHYSICS_TABLE, None)
    if tomllib.loads(out) != expected:
        raise ScenarioFileError(
            f"{path}: the [{PHYSICS_TABLE}] table must be written as table headers of its own "
            f"([{PHYSICS_TABLE}], [{PHYSICS_TABLE}.name]), not as dotted keys or an inline table")
    return out


def abstract_digest(scenario_id: str, raw: bytes, path: Path) -> str:
    """The digest of the abstract part, under its legacy name if runs were recorded on it under one."""
    own = digest(abstract_text(raw.decode("utf-8"), path).encode("utf-8"))
    return legacy_names().get(scenario_id, {}).get(own, own)


def physics_digest(raw: bytes, scene_files: list[Path]) -> str:
    """The digest of the whole scenario file and the scene files the twin builds from."""
    parts = [raw]
    for f in sorted(set(scene_files), key=str):
        try:
            content = Path(f).read_bytes()
        except OSError as exc:
            raise ScenarioFileError(f"cannot read scene file {f} for the scenario version: {exc}") from exc
        parts += [b"\0", Path(f).name.encode("utf-8"), b"\0", content]
    return digest(*parts)


def legacy_names_path() -> Path:
    return Path(str(resources.files("scenes"))) / "legacy_versions.toml"


@cache
def legacy_names() -> dict[str, dict[str, str]]:
    """Scenario id → {abstract digest → the whole-file digest runs recorded for that content}."""
    path = legacy_names_path()
    try:
        data = tomllib.loads(path.read_text("utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ScenarioFileError(f"{path}: cannot read the legacy scenario versions: {exc}") from exc
    for scenario_id, names in data.items():
        if not isinstance(names, dict) or not all(isinstance(v, str) for v in names.values()):
            raise ScenarioFileError(f"{path}: table [{scenario_id}] must map abstract digests to digest strings")
    return data
