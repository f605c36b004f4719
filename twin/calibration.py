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
to TurtleBot 0 (its table spot is farther from the arm).  The abstract domain
draws from the macro-action's own entry and falls back to the family's pooled
entry where there is none (files written before ``per_action`` existed).

A :class:`Calibration` is written as JSON (per family: count, success rate,
duration mean, quantiles and histogram, and for the Fetch the same per
macro-action) and read back by the abstract domains that take a
``calibration=PATH`` option.
"""

from __future__ import annotations

import json
import math
import random
import re
import statistics
from dataclasses import dataclass, field
from pathlib import Path

from tqdm import tqdm

from twin.core import RUNNING, SUCCEEDED

MIN_TRAVEL = 0.3  # m
QUANTILES = (0.1, 0.25, 0.5, 0.75, 0.9)


def family(action_name: str) -> str:
    """``Search-Tool2`` → ``Search-Tool``: the macro-action without its index."""
    return re.sub(r"\d+$", "", action_name)


class CalibrationError(ValueError):
    """A calibration file that cannot be used."""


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

    def entry(self, name: str) -> dict | None:
        """The statistics ``name`` is drawn from: its own entry if observed, else its family's, else ``None``."""
        pooled = self.macro_actions.get(family(name))
        if not pooled:
            return None
        own = pooled.get("per_action", {}).get(name)
        for candidate in (own, pooled):
            if candidate and candidate["count"]:
                return candidate
        return None

    def duration_sampler(self, name: str):
        """``rng -> ticks`` drawing from the macro-action's histogram, or ``None`` if it was never observed."""
        entry = self.entry(name)
        if entry is None:
            return None
        hist = entry["duration"]["histogram"]
        ticks, counts = list(hist["ticks"]), list(hist["counts"])
        return lambda rng: rng.choices(ticks, weights=counts)[0]

    def success_rate(self, name: str) -> float:
        entry = self.entry(name)
        return float(entry["success_rate"]) if entry else 1.0

    def to_json(self) -> dict:
        return {"scenario": self.scenario, "version": self.version, **self.meta,
                "turtlebot_speed": self.speed, "macro_actions": self.macro_actions}

    def write(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_json(), indent=2) + "\n")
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
                _check_entry(path, f"macro_actions.{name}.per_action.{action}", own)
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


def calibrate(scenario_id: str, trials: int, seed: int = 0, policy: str = "scripted", progress: bool = True,
              **options) -> Calibration:
    """Play ``trials`` episodes on the scenario's twin and summarise its macro-actions."""
    from twin import registry
    from twin.policies import RandomPolicy

    if trials < 1:
        raise ValueError(f"--trials must be at least 1, got {trials}")
    env = registry.make(scenario_id, fidelity="physics", **options)
    domain = env.domain
    stats: dict[str, MacroStats] = {}
    fetch_stats: dict[str, MacroStats] = {}  # per macro-action of the Fetch: Pass-to-M0, Pass-to-M1, ...
    travel = [0.0, 0]  # metres, ticks
    rng = random.Random(seed)
    for _ in tqdm(range(trials), desc=f"calibrating {scenario_id}", disable=not progress):
        episode_seed = rng.getrandbits(31)
        if policy == "scripted":
            actor = registry.entry(scenario_id).module.scripted_policy(domain)
        elif policy == "random":
            actor = RandomPolicy(domain, episode_seed)
        else:
            raise ValueError(f"unknown calibration policy {policy!r}; choose 'scripted' or 'random'")
        decision = env.reset_decision(seed=episode_seed)
        distance = [0.0] * domain.n_tbs
        while not decision.done:
            actions = actor.act(decision)
            for i in range(domain.n_tbs):
                if decision.ready[i]:
                    tx, ty = domain.targets[i][actions[i]]
                    distance[i] = math.hypot(tx - domain.tb_x[i], ty - domain.tb_y[i])
            decision = env.step_decision(actions)
            for i, ready in enumerate(decision.ready):
                if not ready or decision.status[i] == RUNNING:
                    continue
                name = domain.action_names[i][decision.macro[i]]
                ok = decision.status[i] == SUCCEEDED
                entries = [stats.setdefault(family(name), MacroStats())]
                if i == domain.fetch and name != family(name):
                    entries.append(fetch_stats.setdefault(name, MacroStats()))
                for entry in entries:
                    entry.durations.append(decision.agent_duration[i])
                    entry.successes += ok
                if ok and i < domain.n_tbs and family(name) in ("Go-W", "Go-TR") and distance[i] >= MIN_TRAVEL:
                    travel[0] += distance[i]
                    travel[1] += decision.agent_duration[i]
    speed = round(travel[0] / travel[1], 4) if travel[1] else None
    meta = {"fidelity": "physics", "policy": policy, "trials": trials, "seed": seed,
            "tick_seconds": domain.team.tick_control * domain.arena.sim.control_dt}
    families = {k: v.to_json() for k, v in sorted(stats.items())}
    for name, entry in sorted(fetch_stats.items()):
        families[family(name)].setdefault("per_action", {})[name] = entry.to_json()
    return Calibration(scenario_id, env.version, families, speed, meta)
