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

A :class:`Calibration` is written as JSON (per family: count, success rate,
duration mean, quantiles and histogram) and read back by the abstract
domains that take a ``calibration=PATH`` option.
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

    def duration_sampler(self, name: str):
        """``rng -> ticks`` drawing from the family's histogram, or ``None`` if it was never observed."""
        entry = self.macro_actions.get(family(name))
        if not entry or not entry["count"]:
            return None
        hist = entry["duration"]["histogram"]
        ticks, counts = list(hist["ticks"]), list(hist["counts"])
        return lambda rng: rng.choices(ticks, weights=counts)[0]

    def success_rate(self, name: str) -> float:
        entry = self.macro_actions.get(family(name))
        return float(entry["success_rate"]) if entry and entry["count"] else 1.0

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
        for key in ("scenario", "macro_actions"):
            if key not in raw:
                raise CalibrationError(f"{path}: calibration file has no field {key!r}")
        for name, entry in raw["macro_actions"].items():
            try:
                hist = entry["duration"]["histogram"]
                ok = (len(hist["ticks"]) == len(hist["counts"]) and all(t >= 1 for t in hist["ticks"])
                      and 0.0 <= entry["success_rate"] <= 1.0)
            except (KeyError, TypeError):
                ok = False
            if not ok:
                raise CalibrationError(f"{path}: macro_actions.{name} needs success_rate in [0, 1] and "
                                       f"duration.histogram with matching ticks (>= 1) and counts")
        speed = raw.get("turtlebot_speed")
        if speed is not None and not speed > 0:
            raise CalibrationError(f"{path}: turtlebot_speed must be positive, got {speed}")
        meta = {k: v for k, v in raw.items() if k not in ("scenario", "version", "macro_actions", "turtlebot_speed")}
        return cls(raw["scenario"], raw.get("version", ""), raw["macro_actions"], speed, meta)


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
                entry = stats.setdefault(family(name), MacroStats())
                entry.durations.append(decision.agent_duration[i])
                entry.successes += ok
                if ok and i < domain.n_tbs and family(name) in ("Go-W", "Go-TR") and distance[i] >= MIN_TRAVEL:
                    travel[0] += distance[i]
                    travel[1] += decision.agent_duration[i]
    speed = round(travel[0] / travel[1], 4) if travel[1] else None
    meta = {"fidelity": "physics", "policy": policy, "trials": trials, "seed": seed,
            "tick_seconds": domain.team.tick_control * domain.arena.sim.control_dt}
    return Calibration(scenario_id, env.version, {k: v.to_json() for k, v in sorted(stats.items())}, speed, meta)
