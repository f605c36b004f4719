"""Macro-action calibration: how long the twin's macro-actions take and how often they succeed (issue 5).

:func:`calibrate` plays episodes on a scenario's ``fidelity="physics"`` twin
(the scripted policy, or uniform random macro-actions) and records every
macro-action that ended: its duration in ticks and its status, grouped by
family (``Search-Tool0..`` → ``Search-Tool``, ``Pass-to-M0..`` →
``Pass-to-M``, ``Go-W0..`` → ``Go-W``, ``Go-TR``, ``Go-Tool``, ``Wait-M``).
TurtleBot motion is summarised as one speed: straight-line distance to the
target over ticks, for the ``Go-W`` and ``Go-TR`` that succeeded from at
least ``MIN_TRAVEL`` away (the abstract domain moves in straight lines).
Macro-actions cut short by the end of the episode are not counted.

The Fetch's families also keep one entry per macro-action (``per_action``:
``Pass-to-M0``, ``Pass-to-M1``, ``Search-Tool2`` …), because the index is a
parameter the abstract domain knows when the macro-action starts and the
physics can depend on it: a pass to TurtleBot 1 takes a tick longer than one
to TurtleBot 0 (its table spot is farther from the arm).  Each of those is
split again by the staging slot the tool is passed from or placed into, by
the number of tools staged when the macro-action starts and, for a pass, by the
number of tools already in the receiving basket (``per_slot`` → ``per_staged``
→ ``per_load``): the slot decides how far the arm reaches — a pass from slot 1,
on TurtleBot 1's side, to TurtleBot 0 takes 7–8 ticks against 4 from slot 0 —
and the load is recorded should a pile change a pass (it did not, up to two
tools, on the TurtleBot 2: benchmarks/RESULTS.md); the abstract domain
books the same slots and baskets
(:meth:`twin.domains.warehouse.Warehouse.staging_key`).  The abstract domain
draws from the most specific entry observed (at least ``calibration_min_count``
times, an option) and falls back to the less specific ones, then to the family's
pooled entry (files written before a split existed).

Policies: ``scripted`` (the scenario's scripted team), ``stocked`` (the same
team with a Fetch that searches whenever a slot is free, so passes also start
with both slots full and from slot 1, which the scripted team hardly does),
``piling`` (the stocked team with TurtleBots that wait at the table for three
tools while there are more, so passes also land on piles), ``random``
(uniform macro-actions), or a comma-separated mix played in turn.

A :class:`Calibration` is written as JSON (per family: count, success rate,
duration mean, quantiles and histogram, and for the Fetch the same per
macro-action) and read back by the abstract domains that take a
``calibration=PATH`` option.
"""

from __future__ import annotations

import json
import math
import os
import random
import re
import statistics
from dataclasses import dataclass, field
from pathlib import Path

from tqdm import tqdm

from twin.core import RUNNING, SUCCEEDED

MIN_TRAVEL = 0.3  # m
QUANTILES = (0.1, 0.25, 0.5, 0.75, 0.9)
# how a Fetch macro-action's entry splits, one level per element of its staging key: the staging slot, the tools
# staged, the tools in the receiving basket (passes only)
SPLITS = ("per_slot", "per_staged", "per_load")


def family(action_name: str) -> str:
    """``Search-Tool2`` → ``Search-Tool``: the macro-action without its index."""
    return re.sub(r"\d+$", "", action_name)


class CalibrationError(ValueError):
    """A calibration file that cannot be used."""


class StaleCalibrationWarning(UserWarning):
    """A calibration file measured on a twin whose scenes or scenario have changed since."""


@dataclass
class MacroStats:
    """Durations (ticks) and outcomes of one macro-action family."""

    durations: list[int] = field(default_factory=list)
    successes: int = 0

    @property
    def count(self) -> int:
        return len(self.durations)

    @property
    def success_rate(self) -> float:
        return self.successes / self.count if self.count else 1.0

    def histogram(self) -> tuple[list[int], list[int]]:
        ticks = sorted(set(self.durations))
        return ticks, [self.durations.count(t) for t in ticks]

    def to_json(self) -> dict:
        ticks, counts = self.histogram()
        q = statistics.quantiles(self.durations, n=20, method="inclusive") if self.count > 1 else self.durations * 19
        return {
            "count": self.count,
            "success_rate": round(self.success_rate, 4),
            "duration": {
                "mean": round(statistics.fmean(self.durations), 3),
                "quantiles": {str(p): q[round(p * 20) - 1] for p in QUANTILES},
                "histogram": {"ticks": ticks, "counts": counts},
            },
        }


@dataclass
class Calibration:
    """Per macro-action family: duration histogram (ticks) and success rate; the TurtleBots' speed."""

    scenario: str
    version: str
    macro_actions: dict[str, dict]
    speed: float | None  # metres per tick
    meta: dict = field(default_factory=dict)

    def entry(self, name: str, *key: int | None, min_count: int = 1) -> dict | None:
        """The statistics ``name`` is drawn from with staging ``key`` (slot, tools staged, tools in the receiving
        basket: a prefix of it, or none), the most specific observed at least ``min_count`` times of: its entry
        for the whole key, for shorter prefixes of it, its own; else its family's; ``None`` if never observed.

        A rare key's few samples are its whole distribution; ``min_count`` trades that specificity for the
        spread of the coarser entry that holds it."""
        pooled = self.macro_actions.get(family(name))
        if not pooled:
            return None
        node = pooled.get("per_action", {}).get(name) or {}
        chain = [node]
        for split, part in zip(SPLITS, key):
            if part is None:
                break
            node = node.get(split, {}).get(str(part)) or {}
            chain.append(node)
        for candidate in reversed(chain):
            if candidate and candidate["count"] >= min_count:
                return candidate
        return pooled if pooled["count"] else None

    def duration_sampler(self, name: str, *key: int | None, min_count: int = 1):
        """``rng -> ticks`` drawing from :meth:`entry`'s histogram, or ``None`` if it was never observed."""
        entry = self.entry(name, *key, min_count=min_count)
        if entry is None:
            return None
        hist = entry["duration"]["histogram"]
        ticks, counts = list(hist["ticks"]), list(hist["counts"])
        return lambda rng: rng.choices(ticks, weights=counts)[0]

    def success_rate(self, name: str, *key: int | None, min_count: int = 1) -> float:
        entry = self.entry(name, *key, min_count=min_count)
        return float(entry["success_rate"]) if entry else 1.0

    def twin_version_now(self) -> str | None:
        """The version the twin this file measured has today (its scenario, with the options it was measured
        with); ``None`` for a file that records no version or names no scenario with a twin."""
        from twin import registry

        if not self.version or self.scenario not in registry.entries():
            return None
        item = registry.entry(self.scenario)
        if "physics" not in item.fidelities:
            return None
        resolved = registry.resolve_options(item, dict(self.meta.get("options", {})), "physics")
        resolved.pop("horizon", None)
        return item.version_for("physics", resolved)

    def to_json(self) -> dict:
        return {"scenario": self.scenario, "version": self.version, **self.meta,
                "turtlebot_speed": self.speed, "macro_actions": self.macro_actions}

    def write(self, path: str | Path) -> Path:
        """Write atomically: an interrupted write leaves the old file, never half a new one."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(json.dumps(self.to_json(), indent=2) + "\n")
        os.replace(tmp, path)
        return path

    @classmethod
    def load(cls, path: str | Path) -> "Calibration":
        path = Path(path)
        try:
            raw = json.loads(path.read_text())
        except FileNotFoundError:
            raise CalibrationError(f"no calibration file {path}") from None
        except json.JSONDecodeError as exc:
            raise CalibrationError(f"{path} is not a calibration file (JSON): {exc}") from None
        if not isinstance(raw, dict):
            raise CalibrationError(f"{path}: a calibration file is a JSON object, got {type(raw).__name__}")
        for key in ("scenario", "macro_actions"):
            if key not in raw:
                raise CalibrationError(f"{path}: calibration file has no field {key!r}")
        if not isinstance(raw["macro_actions"], dict):
            raise CalibrationError(f"{path}: field 'macro_actions' must map macro-action families to statistics")
        for name, entry in raw["macro_actions"].items():
            _check_entry(path, f"macro_actions.{name}", entry)
            per_action = entry.get("per_action", {})
            if not isinstance(per_action, dict):
                raise CalibrationError(f"{path}: macro_actions.{name}.per_action must map macro-actions to statistics")
            for action, own in per_action.items():
                if family(action) != name:
                    raise CalibrationError(f"{path}: macro_actions.{name}.per_action.{action} is not a {name} "
                                           f"macro-action")
                where = f"macro_actions.{name}.per_action.{action}"
                _check_entry(path, where, own)
                _check_splits(path, where, own, SPLITS)
        speed = raw.get("turtlebot_speed")
        if speed is not None and not speed > 0:
            raise CalibrationError(f"{path}: turtlebot_speed must be positive, got {speed}")
        meta = {k: v for k, v in raw.items() if k not in ("scenario", "version", "macro_actions", "turtlebot_speed")}
        return cls(raw["scenario"], raw.get("version", ""), raw["macro_actions"], speed, meta)


def _check_entry(path: Path, where: str, entry) -> None:
    """One family's or macro-action's statistics: a count, a success rate and a histogram that agree."""
    try:
        hist = entry["duration"]["histogram"]
        ticks, counts = hist["ticks"], hist["counts"]
        ok = (len(ticks) == len(counts) and all(isinstance(t, int) and t >= 1 for t in ticks)
              and all(isinstance(c, int) and c >= 0 for c in counts) and sum(counts) == entry["count"]
              and 0.0 <= entry["success_rate"] <= 1.0)
    except (KeyError, TypeError):
        ok = False
    if not ok:
        raise CalibrationError(f"{path}: {where} needs count, success_rate in [0, 1] and duration.histogram with "
                               f"matching ticks (whole numbers >= 1) and counts (summing to count)")


def _check_splits(path: Path, where: str, entry: dict, splits: tuple[str, ...]) -> None:
    """``entry[splits[0]]`` splits ``entry``'s samples by a whole number (slot, tools staged, tools in the basket):
    every part a well-formed entry, split again by the next level; their counts sum to at most ``entry``'s at the
    first level (samples without a slot) and to exactly it below."""
    field_name = splits[0]
    parts = entry.get(field_name, {})
    if not isinstance(parts, dict):
        raise CalibrationError(f"{path}: {where}.{field_name} must map whole numbers to statistics")
    for key, part in parts.items():
        if not key.isdigit():
            raise CalibrationError(f"{path}: {where}.{field_name}.{key} is not a whole number")
        _check_entry(path, f"{where}.{field_name}.{key}", part)
        if splits[1:]:
            _check_splits(path, f"{where}.{field_name}.{key}", part, splits[1:])
    total = sum(part["count"] for part in parts.values())
    equal = field_name != SPLITS[0]
    if parts and (total != entry["count"] if equal else total > entry["count"]):
        raise CalibrationError(f"{path}: the counts of {where}.{field_name} sum to {total}, "
                               f"{'not' if equal else 'more than'} {where}'s count {entry['count']}")


def _policy(scenario_id: str, name: str, domain, seed: int):
    """The actor for one calibration episode."""
    from twin import registry
    from twin.policies import RandomPolicy

    if name == "random":
        return RandomPolicy(domain, seed)
    make = getattr(registry.entry(scenario_id).module, f"{name}_policy", None) if name in POLICIES else None
    if make is None:
        raise ValueError(f"unknown calibration policy {name!r}; choose from {', '.join(POLICIES)} "
                         f"(or a comma-separated mix)")
    return make(domain)


POLICIES = ("scripted", "stocked", "piling", "random")


def calibrate(scenario_id: str, trials: int, seed: int = 0, policy: str = "scripted", progress: bool = True,
              **options) -> Calibration:
    """Play ``trials`` episodes on the scenario's twin and summarise its macro-actions."""
    from twin import registry

    if trials < 1:
        raise ValueError(f"--trials must be at least 1, got {trials}")
    policies = policy.split(",")
    env = registry.make(scenario_id, fidelity="physics", **options)
    domain = env.domain
    stats: dict[str, MacroStats] = {}
    fetch_stats: dict[tuple, MacroStats] = {}  # the Fetch's: (Pass-to-M0,), (Pass-to-M0, slot), … every key prefix
    travel = [0.0, 0]  # metres, ticks
    rng = random.Random(seed)
    for trial in tqdm(range(trials), desc=f"calibrating {scenario_id}", disable=not progress):
        episode_seed = rng.getrandbits(31)
        actor = _policy(scenario_id, policies[trial % len(policies)], domain, episode_seed)
        decision = env.reset_decision(seed=episode_seed)
        distance = [0.0] * domain.n_tbs
        staging = None  # the staging key of the Fetch's running macro-action
        while not decision.done:
            actions = actor.act(decision)
            for i in range(domain.n_tbs):
                if decision.ready[i]:
                    tx, ty = domain.targets[i][actions[i]]
                    distance[i] = math.hypot(tx - domain.tb_x[i], ty - domain.tb_y[i])
            if decision.ready[domain.fetch]:
                staging = domain.staging_key(actions[domain.fetch])
            decision = env.step_decision(actions)
            for i, ready in enumerate(decision.ready):
                if not ready or decision.status[i] == RUNNING:
                    continue
                name = domain.action_names[i][decision.macro[i]]
                ok = decision.status[i] == SUCCEEDED
                entries = [stats.setdefault(family(name), MacroStats())]
                if i == domain.fetch and name != family(name):
                    keys = [(name, *(staging or ())[:depth]) for depth in range(len(staging or ()) + 1)]
                    entries += [fetch_stats.setdefault(key, MacroStats()) for key in keys]
                for entry in entries:
                    entry.durations.append(decision.agent_duration[i])
                    entry.successes += ok
                if ok and i < domain.n_tbs and family(name) in ("Go-W", "Go-TR") and distance[i] >= MIN_TRAVEL:
                    travel[0] += distance[i]
                    travel[1] += decision.agent_duration[i]
    speed = round(travel[0] / travel[1], 4) if travel[1] else None
    meta = {"fidelity": "physics", "options": options, "policy": policy, "trials": trials, "seed": seed,
            "tick_seconds": domain.team.tick_control * domain.arena.sim.control_dt}
    families = {k: v.to_json() for k, v in sorted(stats.items())}
    for key, entry in sorted(fetch_stats.items()):  # every key after its prefixes
        name, *parts = key
        node = families[family(name)].setdefault("per_action", {})
        if not parts:
            node[name] = entry.to_json()
            continue
        node = node[name]
        for split, part in zip(SPLITS, parts[:-1]):
            node = node[split][str(part)]
        node.setdefault(SPLITS[len(parts) - 1], {})[str(parts[-1])] = entry.to_json()
    return Calibration(scenario_id, env.version, families, speed, meta)
