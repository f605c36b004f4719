"""The scenario registry: ids → scenario files → domain builders.

Every ``scenes/scenarios/*.toml`` file is a scenario.  Its ``domain`` field
names a module in :mod:`twin.domains`, which provides

* ``VERSION`` — bumped whenever the domain's semantics change,
* ``OPTIONS`` — the options it accepts, name → type,
* ``build(scenario, options) -> Domain``,
* optionally ``scripted_policy(domain) -> Policy``,
* optionally ``PHYSICS_MODULE`` — the module (same ``VERSION`` / ``OPTIONS`` /
  ``build`` interface) of its ``fidelity="physics"`` twin, offered for the
  scenario files that have a ``[physics]`` table.

A scenario's reported version combines the domain's semantics version, the
file's own version and a digest that depends on the fidelity
(:mod:`twin.versions`): the abstract one digests the file without its
``[physics]`` table, the physics one the whole file and the scene files its
twin module's ``scene_files(scenario, options)`` lists; a physics scenario's
version is ``physics-`` and its twin module's version in place of the domain's.
"""

from __future__ import annotations

import difflib
import importlib
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from types import ModuleType
from typing import Any

from twin import versions
from twin.scenario import Scenario, ScenarioFileError, load_scenario, scenario_dir

FIDELITIES = ("abstract", "physics")
COMMON_OPTIONS: dict[str, type] = {"horizon": int}


class UnknownScenarioError(KeyError):
    def __str__(self) -> str:
        return str(self.args[0])


class OptionError(ValueError):
    """An option a scenario does not take, or a value of the wrong kind."""


@dataclass(frozen=True)
class Entry:
    scenario: Scenario
    module: ModuleType

    @property
    def version(self) -> str:
        return self.version_for("abstract")

    @property
    def options(self) -> dict[str, type]:
        return self.options_for("abstract")

    @property
    def fidelities(self) -> tuple[str, ...]:
        if getattr(self.module, "PHYSICS_MODULE", None) and "physics" in self.scenario.fields:
            return ("abstract", "physics")
        return ("abstract",)

    def fidelity_module(self, fidelity: str) -> ModuleType:
        """The module that builds this scenario at ``fidelity``."""
        if fidelity not in FIDELITIES:
            raise OptionError(f"unknown fidelity {fidelity!r}; choose one of {list(FIDELITIES)}")
        if fidelity not in self.fidelities:
            raise OptionError(
                f"scenario {self.scenario.id!r} has no {fidelity!r} fidelity; it has {list(self.fidelities)}"
            )
        return self.module if fidelity == "abstract" else importlib.import_module(self.module.PHYSICS_MODULE)

    def version_for(self, fidelity: str, options: dict[str, Any] | None = None) -> str:
        """The version at ``fidelity``; the physics one covers the scene files ``options`` choose (robots), the
        abstract one the data files they name (a calibration)."""
        module = self.fidelity_module(fidelity)
        s = self.scenario
        if fidelity == "abstract":
            # options that bring in data of their own (a calibration file) are part of the scenario trained on
            data = getattr(module, "options_digest", None)
            extra = data(options) if data and options else ""
            return f"{module.VERSION}.{s.file_version}+{versions.abstract_digest(s.id, s.source, s.path)}{extra}"
        files = module.scene_files(s, self.defaults() if options is None else options)
        return f"{fidelity}-{module.VERSION}.{s.file_version}+{versions.physics_digest(s.source, files)}"

    def options_for(self, fidelity: str) -> dict[str, type]:
        return {**self.fidelity_module(fidelity).OPTIONS, **COMMON_OPTIONS}

    def defaults(self) -> dict[str, Any]:
        fields = self.scenario.fields
        return dict(fields.get("options", dict, {}))


@cache
def entries() -> dict[str, Entry]:
    out: dict[str, Entry] = {}
    for path in sorted(scenario_dir().glob("*.toml")):
        scenario = load_scenario(path)
        if scenario.id in out:
            raise ScenarioFileError(f"{path}: field 'id' {scenario.id!r} is already used by {out[scenario.id].scenario.path}")
        out[scenario.id] = Entry(scenario, _domain_module(scenario))
    return out


def _file_entry(path: str) -> Entry:
    if not Path(path).is_file():
        raise UnknownScenarioError(f"no scenario file {path}")
    scenario = load_scenario(Path(path))
    return Entry(scenario, _domain_module(scenario))


def _domain_module(scenario: Scenario) -> ModuleType:
    try:
        return importlib.import_module(f"twin.domains.{scenario.domain}")
    except ModuleNotFoundError as exc:
        raise ScenarioFileError(f"{scenario.path}: field 'domain' names no domain module ({scenario.domain!r})") from exc


def scenario_ids() -> list[str]:
    return list(entries())


def entry(scenario_id: str) -> Entry:
    """The registered scenario ``scenario_id``, or a scenario file given by its path."""
    if scenario_id.endswith(".toml"):
        return _file_entry(str(Path(scenario_id).resolve()))
    table = entries()
    if scenario_id not in table:
        close = difflib.get_close_matches(scenario_id, table, n=3, cutoff=0.4)
        hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
        raise UnknownScenarioError(f"unknown scenario {scenario_id!r}{hint} (known: {', '.join(table)})")
    return table[scenario_id]


def resolve_options(item: Entry, options: dict[str, Any], fidelity: str = "abstract") -> dict[str, Any]:
    """Scenario defaults overridden by ``options``, each checked against its type."""
    accepted = item.options_for(fidelity)
    merged = {**item.defaults(), **options}
    for name, value in merged.items():
        if name not in accepted:
            raise OptionError(
                f"scenario {item.scenario.id!r} takes no option {name!r} at fidelity {fidelity!r}; "
                f"it takes {sorted(accepted)}"
            )
        kind = accepted[name]
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, kind) or (kind is not bool and isinstance(value, bool)):
            raise OptionError(
                f"option {name!r} of scenario {item.scenario.id!r} must be {kind.__name__}, got {value!r}"
            )
        merged[name] = value
    return merged


def make(scenario_id: str, fidelity: str = "abstract", **options: Any):
    """Build the PettingZoo ParallelEnv of a scenario."""
    from twin.env import MacroParallelEnv

    item = entry(scenario_id)
    module = item.fidelity_module(fidelity)
    resolved = resolve_options(item, options, fidelity)
    horizon = resolved.pop("horizon", None)
    if horizon is not None and horizon < 1:
        raise OptionError(f"option 'horizon' must be at least 1, got {horizon}")
    domain = module.build(item.scenario, resolved)
    return MacroParallelEnv(domain, item.scenario.id, item.version_for(fidelity, resolved),
                            {**resolved, "horizon": horizon or domain.horizon}, fidelity=fidelity)
