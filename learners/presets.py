"""Presets: the thesis's / reference's hyper-parameters per (learner, scenario), as TOML data.

``learners/presets/<learner>/<name>.toml`` holds::

    learner = "mac_iaicc"
    scenario = "warehouse-a"
    source = "…where the numbers come from…"
    [scenario_options]        # e.g. grid = 10, primitive = true, horizon = 200
    [hyperparameters]         # runner and learner settings, flat

A preset is selected by name (``warehouse-a`` or ``mac_iaicc/warehouse-a``);
without one, the preset whose scenario and options match the run is used if
there is one, else the defaults.  ``--set key=value`` overrides any setting.
"""

from __future__ import annotations

import dataclasses
import json
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from learners.registry import learner_class
from learners.runner import PER_SESSION_SETTINGS, RunConfig, TrainSetup
from twin import registry

PRESET_DIR = Path(__file__).parent / "presets"


class PresetError(ValueError):
    pass


@dataclass(frozen=True)
class Preset:
    name: str
    learner: str
    scenario: str
    scenario_options: dict[str, Any]
    hyperparameters: dict[str, Any]
    source: str
    path: Path

    @property
    def full_name(self) -> str:
        return f"{self.learner}/{self.name}"


def _load(path: Path) -> Preset:
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise PresetError(f"cannot read preset {path}: {exc}") from exc
    unknown = set(data) - {"learner", "scenario", "source", "scenario_options", "hyperparameters"}
    if unknown or "learner" not in data or "scenario" not in data:
        raise PresetError(f"preset {path} needs 'learner' and 'scenario' and only the known tables; "
                          f"unexpected {sorted(unknown)}")
    return Preset(path.stem, data["learner"], data["scenario"], dict(data.get("scenario_options", {})),
                  dict(data.get("hyperparameters", {})), data.get("source", ""), path)


def presets(learner: str) -> list[Preset]:
    return [_load(p) for p in sorted((PRESET_DIR / learner).glob("*.toml"))]


def preset(learner: str, name: str) -> Preset:
    """Preset ``name`` (or ``learner/name``) of ``learner``; a clear error lists what exists."""
    if "/" in name:
        owner, name = name.split("/", 1)
        if owner != learner:
            raise PresetError(f"preset {owner}/{name} belongs to learner {owner!r}, not {learner!r}")
    learner_class(learner)
    path = PRESET_DIR / learner / f"{name}.toml"
    if not path.is_file():
        known = [p.name for p in presets(learner)]
        raise PresetError(f"learner {learner!r} has no preset {name!r} (presets: {', '.join(known) or 'none'})")
    return _load(path)


# Options that change how a scenario runs, not which task it is: a preset written for the task still applies.
RUN_OPTIONS = frozenset({"horizon", "calibration", "calibration_min_count", "basket_capacity", "mobile", "arm", "timestep"})


def matching_preset(learner: str, scenario: str, options: dict[str, Any]) -> Preset | None:
    """The preset written for this scenario with these options (``RUN_OPTIONS`` aside), if any."""
    item = registry.entry(scenario)

    def task(opts: dict[str, Any]) -> dict[str, Any]:
        return registry.resolve_options(item, {k: v for k, v in opts.items() if k not in RUN_OPTIONS})

    wanted = task(options)
    for p in presets(learner):
        if p.scenario != scenario:
            continue
        own = task(p.scenario_options)
        if own == wanted:
            return p
    return None


def _coerce(key: str, value: Any, default: Any) -> Any:
    if isinstance(default, bool) or default is None:
        ok = isinstance(value, bool) or default is None
    elif isinstance(default, float):
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        value = float(value) if ok else value
    elif isinstance(default, int):
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif isinstance(default, list):
        value = list(value) if isinstance(value, (list, tuple)) else value
        ok = isinstance(value, list) and all(isinstance(v, type(default[0])) for v in value) if default else True
    else:
        ok = isinstance(value, type(default))
    if not ok:
        raise PresetError(f"setting {key!r} must be like {default!r} ({type(default).__name__}), got {value!r}")
    return value


def build_configs(learner: str, settings: dict[str, Any]) -> tuple[RunConfig, Any]:
    """Split flat settings into the runner's and the learner's config, checking names and types."""
    config_cls = learner_class(learner).Config
    run_fields = {f.name: f for f in dataclasses.fields(RunConfig)}
    learner_fields = {f.name: f for f in dataclasses.fields(config_cls)}
    unknown = sorted(set(settings) - set(run_fields) - set(learner_fields))
    if unknown:
        raise PresetError(
            f"unknown setting(s) {unknown} for learner {learner!r}; runner settings: {sorted(run_fields)}; "
            f"learner settings: {sorted(learner_fields)}")
    run_defaults, learner_defaults = RunConfig(), config_cls()
    run_kw = {k: _coerce(k, v, getattr(run_defaults, k)) for k, v in settings.items() if k in run_fields}
    learner_kw = {k: _coerce(k, v, getattr(learner_defaults, k)) for k, v in settings.items() if k in learner_fields}
    try:
        return RunConfig(**run_kw), config_cls(**learner_kw)
    except ValueError as exc:
        raise PresetError(str(exc)) from exc


def resolve_setup(learner: str, scenario: str, options: dict[str, Any] | None = None, preset_name: str | None = None,
                  overrides: dict[str, Any] | None = None, seed: int = 0, fidelity: str = "abstract") -> TrainSetup:
    """A run's setup: the learner's defaults, then the preset (named, else the one matching the scenario), then
    ``overrides``.  A preset written for this scenario also supplies its scenario options (``options`` win)."""
    learner_class(learner)
    options = dict(options or {})
    chosen = preset(learner, preset_name) if preset_name else matching_preset(learner, scenario, options)
    settings: dict[str, Any] = {}
    scenario_options = options
    if chosen is not None:
        settings.update(chosen.hyperparameters)
        if chosen.scenario == scenario:
            scenario_options = {**chosen.scenario_options, **options}
    overrides = dict(overrides or {})
    settings.update(overrides)
    run, learner_config = build_configs(learner, settings)
    return TrainSetup(scenario, scenario_options, learner, run, learner_config, seed,
                      chosen.full_name if chosen else None, overrides, fidelity)


def resumed_setup(setup: TrainSetup, run_dir: Path | str) -> TrainSetup:
    """The setup a run in ``run_dir`` continues with: the settings its ``config.json`` recorded, this session's
    rollout choices (``PER_SESSION_SETTINGS``), then ``setup.overrides``.

    A preset edited after the run started (a protocol fix, say) applies to new runs, not to this one, so the run
    can still be resumed; what the resuming command sets explicitly still counts, and the runner refuses any of it
    that changes the run (its length excepted).  Without a recorded run, or for another learner's run (which the
    runner then refuses by name), ``setup`` is returned as it is.
    """
    path = Path(run_dir) / "config.json"
    if not path.is_file():
        return setup
    saved = json.loads(path.read_text())
    if saved.get("learner") != setup.learner:
        return setup
    this_session = {name: getattr(setup.run, name) for name in PER_SESSION_SETTINGS}
    run, learner_config = build_configs(
        setup.learner, {**saved["run"], **saved["hyperparameters"], **this_session, **setup.overrides})
    return dataclasses.replace(setup, run=run, learner_config=learner_config,
                               overrides={**saved.get("overrides", {}), **setup.overrides})
