"""Scenario files: the data that describes one scenario (SPEC §1, §3).

Scenario facts (sizes, positions, timings, rewards) live in TOML files under
``scenes/scenarios/`` so one description serves the abstract domain and the
twin.  :class:`Fields` reads them with checks that name the file and the field
when something is missing or of the wrong kind.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

_MISSING = object()


class ScenarioFileError(ValueError):
    """A scenario file is unreadable or has a missing or malformed field."""


class Fields:
    """Typed, checked access to one table of a scenario file."""

    def __init__(self, data: dict, path: Path, prefix: str = "") -> None:
        self._data = data
        self.path = path
        self._prefix = prefix

    def _where(self, name: str) -> str:
        return f"{self.path}: field '{self._prefix}{name}'"

    def __contains__(self, name: str) -> bool:
        return name in self._data

    def keys(self) -> list[str]:
        return list(self._data)

    def get(self, name: str, kind: type | tuple[type, ...], default: Any = _MISSING) -> Any:
        if name not in self._data:
            if default is _MISSING:
                raise ScenarioFileError(f"{self._where(name)} is missing")
            return default
        value = self._data[name]
        kinds = kind if isinstance(kind, tuple) else (kind,)
        if float in kinds and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, kinds) or (isinstance(value, bool) and bool not in kinds):
            names = " or ".join(k.__name__ for k in kinds)
            raise ScenarioFileError(f"{self._where(name)} must be {names}, got {value!r}")
        return value

    def number(self, name: str, default: Any = _MISSING) -> float:
        return self.get(name, float, default)

    def integer(self, name: str, default: Any = _MISSING, minimum: int | None = None) -> int:
        value = self.get(name, int, default)
        if minimum is not None and value < minimum:
            raise ScenarioFileError(f"{self._where(name)} must be at least {minimum}, got {value}")
        return value

    def numbers(self, name: str, length: int | None = None, default: Any = _MISSING) -> list[float]:
        value = self.get(name, list, default)
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            raise ScenarioFileError(f"{self._where(name)} must be a list of numbers, got {value!r}")
        if length is not None and len(value) != length:
            raise ScenarioFileError(f"{self._where(name)} must have {length} entries, got {len(value)}")
        return [float(v) for v in value]

    def points(self, name: str, default: Any = _MISSING) -> list[tuple[float, float]]:
        value = self.get(name, list, default)
        out = []
        for k, p in enumerate(value):
            if not (isinstance(p, list) and len(p) == 2 and all(isinstance(v, (int, float)) for v in p)):
                raise ScenarioFileError(f"{self._where(name)}[{k}] must be an [x, y] pair, got {p!r}")
            out.append((float(p[0]), float(p[1])))
        return out

    def section(self, name: str) -> "Fields":
        return Fields(self.get(name, dict), self.path, f"{self._prefix}{name}.")

    def sections(self, name: str) -> list["Fields"]:
        items = self.get(name, list)
        out = []
        for k, item in enumerate(items):
            if not isinstance(item, dict):
                raise ScenarioFileError(f"{self._where(name)}[{k}] must be a table, got {item!r}")
            out.append(Fields(item, self.path, f"{self._prefix}{name}[{k}]."))
        return out

    def choice(self, name: str, options: list[str] | tuple[str, ...], default: Any = _MISSING) -> str:
        value = self.get(name, str, default)
        if value not in options:
            raise ScenarioFileError(f"{self._where(name)} must be one of {list(options)}, got {value!r}")
        return value


@dataclass(frozen=True)
class Scenario:
    """One scenario file, parsed."""

    id: str
    domain: str
    path: Path
    fields: Fields
    file_version: int
    source: bytes  # the file's bytes, which its versions digest (twin/versions.py)
    description: str


def scenario_dir() -> Path:
    return Path(str(resources.files("scenes"))) / "scenarios"


def load_scenario(path: Path) -> Scenario:
    """Parse and check the header of one scenario file."""
    path = Path(path)
    try:
        raw = path.read_bytes()
        data = tomllib.loads(raw.decode("utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ScenarioFileError(f"{path}: cannot read scenario file: {exc}") from exc
    fields = Fields(data, path)
    return Scenario(
        id=fields.get("id", str),
        domain=fields.get("domain", str),
        path=path,
        fields=fields,
        file_version=fields.integer("version", minimum=1),
        source=raw,
        description=fields.get("description", str, ""),
    )
