"""Benchmark suites: which scenarios × learners a ``twin bench`` runs, as TOML data.

``learners/suites/<name>.toml`` (or any file given by its path) holds::

    description = "what the suite reproduces"
    seeds = 3                          # seeds per (scenario, learner) unless --seeds says otherwise

    [[scenario]]
    name = "box-pushing-6"             # results directory and figure name (default: the id)
    id = "box-pushing"                 # scenario id or scenario file
    options = { grid = 6 }             # scenario options
    learners = ["mac_iac", "mac_iaicc"]
    preset = "quick"                   # optional: this preset for every learner (default: the matching one)
    settings = { episodes = 3000 }     # optional: settings over the presets, for every learner
    fidelity = "abstract"              # optional: abstract (default) or physics

Settings come from the learner's defaults, the preset, the suite's ``settings``,
then ``twin bench --episodes``; every run is resolved when the suite is read,
so a bad learner, preset, option or setting fails before anything trains.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from twin import registry

if TYPE_CHECKING:
    from learners.runner import TrainSetup

SUITE_DIR = Path(__file__).parent / "suites"
SUITE_FIELDS = {"description", "seeds", "scenario"}
SCENARIO_FIELDS = {"name", "id", "options", "learners", "preset", "settings", "fidelity"}


class SuiteError(ValueError):
    pass


@dataclass(frozen=True)
class SuiteScenario:
    name: str
    id: str
    options: dict[str, Any]
    learners: tuple[str, ...]
    preset: str | None
    settings: dict[str, Any]
    fidelity: str = "abstract"


@dataclass(frozen=True)
class Run:
    """One training run of a bench: where it lives and how it is set up."""

    scenario: str
    learner: str
    seed: int
    setup: "TrainSetup"

    def directory(self, out: Path) -> Path:
        return Path(out) / self.scenario / self.learner / f"seed{self.seed}"


@dataclass(frozen=True)
class Suite:
    name: str
    path: Path
    description: str
    seeds: int
    scenarios: tuple[SuiteScenario, ...]

    def runs(self, seeds: int | None = None, episodes: int | None = None) -> list[Run]:
        """Every scenario × learner × seed, resolved into train setups (errors name the suite field)."""
        from learners.presets import resolve_setup

        seeds = self.seeds if seeds is None else seeds
        if seeds < 1:
            raise SuiteError(f"the number of seeds must be at least 1, got {seeds}")
        if episodes is not None and episodes < 1:
            raise SuiteError(f"--episodes must be at least 1, got {episodes}")
        out = []
        for i, sc in enumerate(self.scenarios):
            overrides = {**sc.settings, **({"episodes": episodes} if episodes is not None else {})}
            resolved_options = None
            for learner in sc.learners:
                field = f"scenario[{i}] ({sc.name}), learner {learner!r}"
                try:
                    setups = [resolve_setup(learner, sc.id, sc.options, sc.preset, overrides, seed,
                                            sc.fidelity)
                              for seed in range(seeds)]
                    item = registry.entry(sc.id)
                    item.fidelity_module(sc.fidelity)
                    registry.resolve_options(item, setups[0].scenario_options, sc.fidelity)
                except (ValueError, registry.UnknownScenarioError) as exc:
                    raise SuiteError(f"suite file {self.path}: {field}: {exc}") from exc
                if resolved_options is None:
                    resolved_options = setups[0].scenario_options
                elif setups[0].scenario_options != resolved_options:
                    raise SuiteError(
                        f"suite file {self.path}: {field}: its preset {setups[0].preset} sets scenario options "
                        f"{setups[0].scenario_options}, the scenario's other learners {resolved_options}; "
                        f"give the options in field 'options'")
                out += [Run(sc.name, learner, seed, setup) for seed, setup in enumerate(setups)]
        return out


def suite_names() -> list[str]:
    return sorted(p.stem for p in SUITE_DIR.glob("*.toml"))


def load_suite(name_or_path: str | Path) -> Suite:
    """A shipped suite by name, or a suite file by path."""
    text = str(name_or_path)
    path = Path(text)
    if not (text.endswith(".toml") or path.is_file()):
        path = SUITE_DIR / f"{text}.toml"
        if not path.is_file():
            raise SuiteError(f"unknown suite {text!r} (shipped suites: {', '.join(suite_names())}; "
                             f"or give the path of a suite .toml file)")
    try:
        data = tomllib.loads(path.read_text())
    except OSError as exc:
        raise SuiteError(f"cannot read suite file {path}: {exc}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise SuiteError(f"suite file {path} is not valid TOML: {exc}") from exc
    return _parse(path, data)


def _parse(path: Path, data: dict[str, Any]) -> Suite:
    def fail(field: str, problem: str) -> SuiteError:
        return SuiteError(f"suite file {path}: field {field!r} {problem}")

    unknown = sorted(set(data) - SUITE_FIELDS)
    if unknown:
        raise fail(unknown[0], f"is not a suite field (fields: {', '.join(sorted(SUITE_FIELDS))})")
    seeds = data.get("seeds", 1)
    if not isinstance(seeds, int) or isinstance(seeds, bool) or seeds < 1:
        raise fail("seeds", f"must be a positive integer, got {seeds!r}")
    tables = data.get("scenario")
    if not isinstance(tables, list) or not tables or not all(isinstance(t, dict) for t in tables):
        raise fail("scenario", "must be one or more [[scenario]] tables")
    scenarios = [_scenario(fail, i, t) for i, t in enumerate(tables)]
    names = [s.name for s in scenarios]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise fail("scenario.name", f"must differ between scenarios; repeated: {', '.join(repeated)}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise fail("description", f"must be a string, got {description!r}")
    return Suite(path.stem, path, description, seeds, tuple(scenarios))


def _scenario(fail, i: int, table: dict[str, Any]) -> SuiteScenario:
    where = f"scenario[{i}]"
    unknown = sorted(set(table) - SCENARIO_FIELDS)
    if unknown:
        raise fail(f"{where}.{unknown[0]}", f"is not a scenario field (fields: {', '.join(sorted(SCENARIO_FIELDS))})")
    scenario_id = table.get("id")
    if not isinstance(scenario_id, str):
        raise fail(f"{where}.id", f"must name a scenario, got {scenario_id!r}")
    name = table.get("name", scenario_id)
    if not isinstance(name, str) or not name or "/" in name or name.startswith("."):
        raise fail(f"{where}.name", f"must be a directory name, got {name!r}")
    learners = table.get("learners")
    if not isinstance(learners, list) or not learners or not all(isinstance(x, str) for x in learners):
        raise fail(f"{where}.learners", f"must be a non-empty list of learner names, got {learners!r}")
    if len(set(learners)) != len(learners):
        raise fail(f"{where}.learners", f"lists a learner twice: {learners!r}")
    preset = table.get("preset")
    if preset is not None and not isinstance(preset, str):
        raise fail(f"{where}.preset", f"must be a preset name, got {preset!r}")
    fidelity = table.get("fidelity", "abstract")
    if fidelity not in registry.FIDELITIES:
        raise fail(f"{where}.fidelity", f"must be one of {list(registry.FIDELITIES)}, got {fidelity!r}")
    for key in ("options", "settings"):
        if not isinstance(table.get(key, {}), dict):
            raise fail(f"{where}.{key}", f"must be a table, got {table[key]!r}")
    return SuiteScenario(name, scenario_id, dict(table.get("options", {})), tuple(learners), preset,
                         dict(table.get("settings", {})), fidelity)
