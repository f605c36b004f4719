"""The asynchronous macro-action core (SPEC §2).

A :class:`Domain` owns the tick-level dynamics of one scenario: it starts
macro-actions, advances one tick and says which agents' macro-actions ended.
The core around it, :class:`MacroEngine`, is the single place where readiness,
macro-observations and the learners' reward quantities are computed:

* per agent, the discounted cumulative reward ``r^c_i`` over its own
  macro-action and that macro-action's duration ``tau_i`` (Mac-CERTs),
* jointly, the discounted cumulative reward ``r^c`` over a joint macro-action,
  which ends as soon as *any* agent's macro-action ends, and its duration
  (Mac-JERTs).

Observations follow the MacDec-POMDP definition: an agent receives a new
macro-observation on the tick its macro-action terminates; while it is busy it
keeps the last one.  Primitive-action domains terminate every action after one
tick, so there the observation is refreshed every tick.
"""

from __future__ import annotations

import random
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Mapping, Protocol, Sequence

import numpy as np

RUNNING, SUCCEEDED, FAILED, TIMED_OUT = 0, 1, 2, 3
STATUS_NAMES = ("running", "succeeded", "failed", "timed_out")
NO_MACRO = -1


class ActionError(ValueError):
    """A ready agent was given an action it cannot take."""


class Domain(ABC):
    """Tick-level dynamics of one scenario.

    Subclasses fill in the class-level description in ``__init__`` and implement
    the five hooks.  ``status[i]`` is the domain's report on agent ``i``'s current
    macro-action: it stays ``RUNNING`` until the macro-action ends, when the
    domain sets ``SUCCEEDED``, ``FAILED`` or ``TIMED_OUT``.  ``rng`` is the only
    source of randomness a domain may use (seeded by the core).
    """

    agents: tuple[str, ...]
    action_names: tuple[tuple[str, ...], ...]
    obs_sizes: tuple[int, ...]
    obs_bounds: tuple[float, float] = (0.0, 1.0)
    state_size: int
    state_bounds: tuple[float, float] = (-np.inf, np.inf)
    horizon: int
    gamma: float

    def __init__(self) -> None:
        self.status: list[int] = []
        self.rng = random.Random(0)

    @abstractmethod
    def reset(self) -> None:
        """Put the world in its initial state (drawing from ``self.rng``)."""

    @abstractmethod
    def start(self, agent: int, action: int) -> None:
        """Begin macro-action ``action`` for ``agent``, which is ready."""

    @abstractmethod
    def tick(self) -> tuple[float, bool]:
        """Advance one tick; return the team reward and whether the task ended."""

    @abstractmethod
    def observe(self, agent: int) -> np.ndarray:
        """The agent's observation of the current world (float32 vector)."""

    @abstractmethod
    def state(self) -> np.ndarray:
        """The global state (float32 vector) for centralized learners."""

    def action_mask(self, agent: int) -> np.ndarray | None:
        """Which macro-actions a ready agent may choose; ``None`` means all."""
        return None

    def succeeded(self) -> bool:
        """Whether the team accomplished the task (for success rates)."""
        return False

    def info(self, agent: int) -> dict:
        """Domain-specific extras for ``infos[agent]`` (e.g. simulated time)."""
        return {}


@dataclass
class Decision:
    """What the world looks like at a decision point (some agent is ready).

    Per-agent tuples are indexed by agent in ``Domain.agents`` order.  For an agent that
    is ready, ``agent_reward`` and ``agent_duration`` describe the macro-action
    that just ended (Mac-CERTs); for a busy agent they are the running totals of
    its unfinished macro-action.  ``joint_reward`` and ``joint_duration`` cover
    the ticks since the previous decision point (Mac-JERTs).  ``reward`` is the
    undiscounted team reward over those ticks.
    """

    obs: list[np.ndarray]
    state: np.ndarray
    ready: tuple[bool, ...]
    macro: tuple[int, ...]
    status: tuple[int, ...]
    agent_reward: tuple[float, ...]
    agent_duration: tuple[int, ...]
    joint_reward: float
    joint_duration: int
    reward: float
    terminated: bool
    truncated: bool
    t: int

    @property
    def done(self) -> bool:
        return self.terminated or self.truncated


class EngineObserver(Protocol):
    """Lifecycle hooks for watching an episode (recorders, loggers); all optional."""

    def episode_started(self, engine: "MacroEngine") -> None: ...

    def macro_started(self, engine: "MacroEngine", agent: int) -> None: ...

    def after_tick(self, engine: "MacroEngine", reward: float) -> None: ...


class MacroEngine:
    """Runs a :class:`Domain` tick by tick and keeps the macro-action books.

    ``observers`` receive the :class:`EngineObserver` hooks; with none attached
    the engine advances whole spans of ticks without per-tick Python calls.
    """

    def __init__(self, domain: Domain, horizon: int | None = None) -> None:
        self.domain = domain
        self.n = len(domain.agents)
        self.horizon = int(horizon if horizon is not None else domain.horizon)
        self.gamma = float(domain.gamma)
        self.observers: list[EngineObserver] = []
        self._seeded = False
        self._n_actions = [len(names) for names in domain.action_names]
        self._masked = type(domain).action_mask is not Domain.action_mask
        self.t = 0
        self.done = True

    def seed(self, seed: int | None) -> None:
        self.domain.rng.seed(seed if seed is not None else random.SystemRandom().getrandbits(64))
        self._seeded = True

    def reset(self, seed: int | None = None) -> Decision:
        if seed is not None or not self._seeded:
            self.seed(seed)
        d = self.domain
        d.status = [SUCCEEDED] * self.n
        d.reset()
        self.t = 0
        self.done = False
        self.terminated = self.truncated = False
        self.ready = [True] * self.n
        self.macro = [NO_MACRO] * self.n
        self.agent_reward = [0.0] * self.n
        self.agent_discount = [1.0] * self.n
        self.agent_duration = [0] * self.n
        self.episode_return = 0.0
        self.episode_discounted_return = 0.0
        self._episode_discount = 1.0
        self.obs = [d.observe(i) for i in range(self.n)]
        for observer in self.observers:
            observer.episode_started(self)
        return self._decision(0.0, 0, 0.0)

    def check_actions(self, actions: Sequence[int]) -> list[int]:
        """Validate the actions of ready agents; busy agents' entries are ignored."""
        if len(actions) != self.n:
            raise ActionError(f"expected {self.n} actions (one per agent {list(self.domain.agents)}), got {len(actions)}")
        chosen = list(self.macro)
        for i, ready in enumerate(self.ready):
            if ready:
                a = actions[i]
                fast = type(a) is int and 0 <= a < self._n_actions[i] and not self._masked
                chosen[i] = a if fast else self._checked(i, a)
        return chosen

    def _checked(self, i: int, a) -> int:
        n_actions = self._n_actions[i]
        agent = self.domain.agents[i]
        try:
            a_int = int(a)
        except (TypeError, ValueError):
            a_int = None
        if a_int is None or a_int != a or not 0 <= a_int < n_actions:
            raise ActionError(f"agent {agent!r} is ready and needs an action in 0..{n_actions - 1}, got {a!r}")
        mask = self.domain.action_mask(i)
        if mask is not None and not mask[a_int]:
            raise ActionError(
                f"agent {agent!r}: action {a_int} ({self.domain.action_names[i][a_int]}) is masked out in this state"
            )
        return a_int

    def _begin(self, actions: Sequence[int]) -> None:
        """Start the ready agents' new macro-actions (their Mac-CERTs books restart)."""
        if self.done:
            raise RuntimeError("the episode is over; call reset() first")
        chosen = self.check_actions(actions)
        d = self.domain
        for i, ready in enumerate(self.ready):
            if ready:
                a = chosen[i]
                self.macro[i] = a
                d.status[i] = RUNNING
                self.agent_reward[i] = 0.0
                self.agent_discount[i] = 1.0
                self.agent_duration[i] = 0
                d.start(i, a)
                for observer in self.observers:
                    observer.macro_started(self, i)

    def _advance(self, one_tick: bool = False) -> tuple[float, float, int]:
        """Tick until some agent is ready or the episode ends (or just once).

        Returns the span's discounted reward (from its first tick), undiscounted
        reward and length, and books the span into every agent's running
        Mac-CERTs totals: an agent whose macro-action began ``k`` ticks before
        the span gains ``gamma**k`` times the span's discounted reward.
        """
        d = self.domain
        status = d.status
        gamma = self.gamma
        horizon = self.horizon
        t = self.t
        discounted = undiscounted = 0.0
        discount = 1.0
        while True:
            reward, terminated = d.tick()
            discounted += discount * reward
            discount *= gamma
            undiscounted += reward
            t += 1
            if one_tick or terminated or t >= horizon or any(status):
                break
        span = t - self.t
        self.episode_discounted_return += self._episode_discount * discounted
        self._episode_discount *= discount
        self.episode_return += undiscounted
        for i in range(self.n):
            self.agent_reward[i] += self.agent_discount[i] * discounted
            self.agent_discount[i] *= discount
            self.agent_duration[i] += span
        self.t = t
        self.terminated = bool(terminated)
        self.truncated = not self.terminated and t >= horizon
        self.done = self.terminated or self.truncated
        self.ready = [True] * self.n if self.done else [s != RUNNING for s in status]
        for i in range(self.n):
            if self.ready[i]:
                self.obs[i] = d.observe(i)
        for observer in self.observers:
            observer.after_tick(self, undiscounted)
        return discounted, undiscounted, span

    def tick(self, actions: Sequence[int]) -> float:
        """Start the ready agents' macro-actions and advance exactly one tick.

        Returns the team reward of the tick.  Afterwards ``self.ready`` says
        which agents' macro-actions ended on this tick (all, if the episode did).
        """
        self._begin(actions)
        return self._advance(one_tick=True)[1]

    def step(self, actions: Sequence[int]) -> Decision:
        """Advance to the next decision point: the first tick where an agent is ready."""
        self._begin(actions)
        if not self.observers:
            discounted, undiscounted, span = self._advance()
            return self._decision(discounted, span, undiscounted)
        discounted = undiscounted = 0.0
        discount = 1.0
        span = 0
        while True:
            tick_reward = self._advance(one_tick=True)[1]
            discounted += discount * tick_reward
            discount *= self.gamma
            undiscounted += tick_reward
            span += 1
            if self.done or any(self.ready):
                return self._decision(discounted, span, undiscounted)

    def _decision(self, joint_reward: float, joint_duration: int, reward: float) -> Decision:
        return Decision(
            obs=list(self.obs),
            state=self.domain.state(),
            ready=tuple(self.ready),
            macro=tuple(self.macro),
            status=tuple(self.domain.status),
            agent_reward=tuple(self.agent_reward),
            agent_duration=tuple(self.agent_duration),
            joint_reward=joint_reward,
            joint_duration=joint_duration,
            reward=reward,
            terminated=self.terminated,
            truncated=self.truncated,
            t=self.t,
        )


def actions_from_mapping(agents: Sequence[str], actions: Mapping[str, int], ready: Sequence[bool]) -> list[int]:
    """Turn a PettingZoo action dict into a list; ready agents must be present."""
    unknown = set(actions) - set(agents)
    if unknown:
        raise ActionError(f"actions for unknown agents {sorted(unknown)}; agents are {list(agents)}")
    out = []
    for name, is_ready in zip(agents, ready):
        if name in actions:
            out.append(actions[name])
        elif is_ready:
            raise ActionError(f"agent {name!r} is ready and needs an action")
        else:
            out.append(NO_MACRO)
    return out
