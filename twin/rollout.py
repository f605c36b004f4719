"""Running a policy for whole episodes and summarising what happened."""

from __future__ import annotations

from dataclasses import dataclass
from statistics import mean

from twin.env import MacroParallelEnv
from twin.policies import Policy


@dataclass(frozen=True)
class EpisodeResult:
    ret: float
    discounted_return: float
    success: bool
    ticks: int
    decisions: int


def run_episode(env: MacroParallelEnv, policy: Policy, seed: int | None = None) -> EpisodeResult:
    decision = env.reset_decision(seed)
    policy.reset()
    decisions = 0
    while not decision.done:
        decision = env.step_decision(policy.act(decision))
        decisions += 1
    engine = env.engine
    return EpisodeResult(
        engine.episode_return, engine.episode_discounted_return, env.domain.succeeded(), engine.t, decisions
    )


@dataclass(frozen=True)
class Summary:
    episodes: int
    mean_return: float
    mean_discounted_return: float
    success_rate: float
    mean_ticks: float


def summarise(results: list[EpisodeResult]) -> Summary:
    return Summary(
        episodes=len(results),
        mean_return=mean(r.ret for r in results),
        mean_discounted_return=mean(r.discounted_return for r in results),
        success_rate=mean(float(r.success) for r in results),
        mean_ticks=mean(r.ticks for r in results),
    )
