"""Episodes recorded at decision points, and the thesis's trajectory *squeezing*.

An :class:`Episode` keeps what the core reports at each decision point
``k = 0 … T`` (``T`` = the last, where the episode ended and every agent is
ready): observations, state, who is ready, the joint macro-action run from
``k`` to ``k+1``, and the core's reward books.  Nothing here recomputes
rewards from ticks; the squeezing only *selects* the core's quantities:

* **Mac-CERTs** (per agent ``i``, thesis Fig. "Mac-IAC squeezing"): keep the
  decision points where agent ``i`` itself chose.  Each transition runs from
  one of them to the next and carries ``r^c_i`` (discounted within the
  macro-action) and ``tau_i``, so the bootstrap is discounted by ``gamma**tau_i``.
* **Mac-JERTs** (joint, Fig. "Mac-CAC squeezing"): keep every decision point —
  a joint macro-action ends when *any* agent's does — with the joint reward and
  the joint duration.
* **Mac-IAICC** (Fig. "Mac-IAICC squeezing"): agent ``i``'s Mac-CERTs, but
  expressed as indices into the joint sequence, because its centralized critic
  reads every joint decision point while its TD errors exist only at ``i``'s —
  and only where ``i``'s macro-action terminated: a last macro-action that the
  episode's end cut off (:attr:`Episode.cut`) is dropped, as the reference does.
  Every learner learns from terminated macro-actions only
  (:func:`terminated_mac_certs`, :func:`terminated_mac_jerts`).

Since transition boundaries are decision-point indices, one representation
(:class:`Transitions`: ``start``/``end`` indices plus reward and duration)
serves all three; a learner gathers inputs at those indices.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import torch

from twin.core import RUNNING, Decision


@dataclass
class Episode:
    """One episode at its decision points.  Per-point arrays have ``T+1`` rows, per-span ``T``."""

    obs: list[np.ndarray]        # per agent: (T+1, obs_size_i), held macro-observations
    state: np.ndarray            # (T+1, state_size)
    ready: np.ndarray            # (T+1, n) bool: agent chose at k (all True at k=0 and k=T)
    macro: np.ndarray            # (T, n) int: joint macro-action run from k to k+1
    agent_reward: np.ndarray     # (T+1, n): r^c_i of the macro-action that ended at k (where ready)
    agent_duration: np.ndarray   # (T+1, n): tau_i of that macro-action
    joint_reward: np.ndarray     # (T,): Mac-JERTs reward of span k -> k+1, discounted from its first tick
    joint_duration: np.ndarray   # (T,): its length in ticks
    reward: np.ndarray           # (T,): undiscounted team reward of span k -> k+1
    tick: np.ndarray             # (T+1,): tick of decision point k
    terminated: bool
    truncated: bool
    gamma: float
    cut: np.ndarray              # (n,) bool: agent's last macro-action was still running when the episode ended
    slot: int = 0                # the environment slot that ran it (which behaviour policy, for some learners)
    # squeezed transitions, computed once: a replayed episode is squeezed every time it is sampled
    squeezed: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def length(self) -> int:
        return len(self.macro)

    @property
    def n_agents(self) -> int:
        return self.ready.shape[1]

    @property
    def ret(self) -> float:
        return float(self.reward.sum())

    @property
    def discounted_return(self) -> float:
        """Sum over spans of gamma**(tick the span began) times its joint reward."""
        return float(np.sum(self.gamma ** self.tick[:-1] * self.joint_reward))


class EpisodeRecorder:
    """Accumulates decision points into an :class:`Episode`."""

    def __init__(self, first: Decision, gamma: float, slot: int = 0) -> None:
        self.gamma, self.slot = gamma, slot
        self.decisions = [first]
        self.macros: list[tuple[int, ...]] = []

    def add(self, next_decision: Decision) -> None:
        """Record the span that led to ``next_decision``; the macro-actions run are in its ``macro``."""
        self.macros.append(next_decision.macro)
        self.decisions.append(next_decision)

    def finish(self) -> Episode:
        d = self.decisions
        n = len(d[0].obs)
        last = d[-1]
        return Episode(
            obs=[np.stack([x.obs[i] for x in d]).astype(np.float32) for i in range(n)],
            state=np.stack([x.state for x in d]).astype(np.float32),
            ready=np.array([x.ready for x in d], dtype=bool),
            macro=np.array(self.macros, dtype=np.int64).reshape(len(self.macros), n),
            agent_reward=np.array([x.agent_reward for x in d], dtype=np.float64),
            agent_duration=np.array([x.agent_duration for x in d], dtype=np.int64),
            joint_reward=np.array([x.joint_reward for x in d[1:]], dtype=np.float64),
            joint_duration=np.array([x.joint_duration for x in d[1:]], dtype=np.int64),
            reward=np.array([x.reward for x in d[1:]], dtype=np.float64),
            tick=np.array([x.t for x in d], dtype=np.int64),
            terminated=bool(last.terminated),
            truncated=bool(last.truncated),
            gamma=self.gamma,
            cut=np.array([s == RUNNING for s in last.status], dtype=bool),
            slot=self.slot,
        )


@dataclass
class Transitions:
    """Squeezed macro-level transitions of one episode (one agent's, or the team's).

    Transition ``j`` starts at decision point ``start[j]`` and ends at ``end[j]``;
    ``reward[j]`` is discounted within it and ``duration[j]`` (ticks) discounts
    what follows.  ``terminal`` says the last transition ends the task, so it is
    not bootstrapped; a horizon cut (truncation) is bootstrapped.
    """

    start: np.ndarray
    end: np.ndarray
    action: np.ndarray
    reward: np.ndarray
    duration: np.ndarray
    start_tick: np.ndarray
    terminal: bool

    def __len__(self) -> int:
        return len(self.start)


def mac_certs(episode: Episode, agent: int) -> Transitions:
    """Agent ``agent``'s own macro-actions: from each of its decision points to its next one."""
    key = ("mac_certs", agent)
    if key not in episode.squeezed:
        episode.squeezed[key] = _mac_certs(episode, agent)
    return episode.squeezed[key]


def _mac_certs(episode: Episode, agent: int) -> Transitions:
    points = np.flatnonzero(episode.ready[:, agent])
    start, end = points[:-1], points[1:]
    return Transitions(
        start=start,
        end=end,
        action=episode.macro[start, agent],
        reward=episode.agent_reward[end, agent],
        duration=episode.agent_duration[end, agent],
        start_tick=episode.tick[start],
        terminal=episode.terminated,
    )


def mac_jerts(episode: Episode) -> Transitions:
    """Joint macro-actions: every span between consecutive decision points (any agent ready)."""
    if "mac_jerts" not in episode.squeezed:
        episode.squeezed["mac_jerts"] = _mac_jerts(episode)
    return episode.squeezed["mac_jerts"]


def _mac_jerts(episode: Episode) -> Transitions:
    T = episode.length
    start = np.arange(T)
    return Transitions(
        start=start,
        end=start + 1,
        action=episode.macro,
        reward=episode.joint_reward,
        duration=episode.joint_duration,
        start_tick=episode.tick[:-1],
        terminal=episode.terminated,
    )


@dataclass
class IndividualCentralized:
    """Mac-IAICC's view for one agent: its Mac-CERTs, indexed into the joint sequence.

    ``joint_length`` decision points (``T+1``) feed the centralized critic's
    recurrent layer; values are read at ``transitions.start`` (the agent's
    decision points) and bootstrapped at ``transitions.end``.
    """

    transitions: Transitions
    joint_length: int


def _without_the_cut_last(t: Transitions, cut: bool) -> Transitions:
    """``t`` less its last transition if the episode's end cut it off; the one before then did not end the task."""
    if not cut or not len(t):
        return t
    keep = slice(0, len(t) - 1)
    return Transitions(start=t.start[keep], end=t.end[keep], action=t.action[keep], reward=t.reward[keep],
                       duration=t.duration[keep], start_tick=t.start_tick[keep], terminal=False)


def terminated_mac_certs(episode: Episode, agent: int) -> Transitions:
    """Agent ``agent``'s Mac-CERTs over the macro-actions that terminated.

    The end of an episode cuts every running macro-action short (the task was
    done by a teammate, or the horizon came).  The reference's squeezing keeps
    a transition only where the agent's macro-action is done (``mac_done``), so
    such a last macro-action yields no TD error and no policy gradient, and the
    transition before it is bootstrapped (it did not end the task).
    """
    key = ("terminated_mac_certs", agent)
    if key not in episode.squeezed:
        episode.squeezed[key] = _without_the_cut_last(mac_certs(episode, agent), bool(episode.cut[agent]))
    return episode.squeezed[key]


def terminated_mac_jerts(episode: Episode) -> Transitions:
    """Mac-JERTs over the joint macro-actions that terminated: some agent's macro-action ended.

    The reference's joint squeezing keeps a tick where *any* agent's
    macro-action is done (``max(mac_done)``), so the last joint transition
    falls out only when the episode's end cut off every agent's macro-action.
    """
    if "terminated_mac_jerts" not in episode.squeezed:
        episode.squeezed["terminated_mac_jerts"] = _without_the_cut_last(mac_jerts(episode), bool(episode.cut.all()))
    return episode.squeezed["terminated_mac_jerts"]


def mac_iaicc(episode: Episode, agent: int) -> IndividualCentralized:
    return IndividualCentralized(terminated_mac_certs(episode, agent), episode.length + 1)


def joint_observations(episode: Episode) -> np.ndarray:
    """(T+1, sum of obs sizes): every agent's held macro-observation at each decision point."""
    return np.concatenate(episode.obs, axis=1)


def pad(rows: Sequence[np.ndarray], value: float = 0.0, dtype: torch.dtype = torch.float32) -> torch.Tensor:
    """Stack variable-length arrays (length, ...) into (batch, max length, ...), padding with ``value``."""
    lengths = np.array([len(r) for r in rows], dtype=np.int64)
    longest = int(lengths.max(initial=0))
    filled = [r for r in rows if len(r)]
    first = filled[0] if filled else np.asarray(rows[0]) if len(rows) else np.zeros(0)   # all empty: keep the row shape
    out = np.full((len(rows), longest, *np.shape(first)[1:]), value, dtype=np.asarray(first).dtype)
    for b, row in enumerate(rows):   # a slice copy per row: ≈ 3× faster than one boolean-mask copy of all rows
        if len(row):
            out[b, :len(row)] = row
    return torch.as_tensor(out, dtype=dtype)


def lengths_mask(lengths: Sequence[int], longest: int | None = None) -> torch.Tensor:
    """(batch, longest) bool: True on the real (unpadded) entries."""
    lengths_t = torch.as_tensor(np.asarray(lengths, dtype=np.int64))
    longest = int(lengths_t.max()) if longest is None else longest
    return torch.arange(longest)[None, :] < lengths_t[:, None]


def episode_state(episode: Episode) -> dict:
    """One episode as tensors and plain values: how checkpoints held replays before :func:`episodes_state`
    (what :func:`episode_from_state` reads back)."""
    out = {}
    for name, value in episode.__dict__.items():
        if name == "squeezed":
            continue
        if name == "obs":
            out[name] = [torch.from_numpy(o) for o in value]
        elif isinstance(value, np.ndarray):
            out[name] = torch.from_numpy(value)
        else:
            out[name] = value
    return out


_PER_POINT = ("state", "ready", "agent_reward", "agent_duration", "tick")     # T + 1 rows an episode
_PER_SPAN = ("macro", "joint_reward", "joint_duration", "reward")            # T rows
_PER_EPISODE = ("terminated", "truncated", "gamma", "cut", "slot")


def episodes_state(episodes: Sequence[Episode]) -> dict:
    """Episodes as a checkpoint holds them: each field concatenated over the episodes, with their lengths.

    A replay of 2 000 Warehouse episodes as one set of tensors per episode is ≈ 30 000 tensors, which took
    ≈ 1.5 CPU s to write and several to read; concatenated it is a few dozen.
    """
    if not episodes:
        return {"lengths": torch.zeros(0, dtype=torch.int64)}
    state = {"lengths": torch.tensor([e.length for e in episodes], dtype=torch.int64),
             "obs": [torch.from_numpy(np.concatenate([e.obs[i] for e in episodes]))
                     for i in range(len(episodes[0].obs))]}
    for name in _PER_POINT + _PER_SPAN:
        state[name] = torch.from_numpy(np.concatenate([getattr(e, name) for e in episodes]))
    for name in _PER_EPISODE:
        state[name] = torch.from_numpy(np.array([getattr(e, name) for e in episodes]))
    return state


def episodes_from_state(state: dict) -> list[Episode]:
    """The episodes of :func:`episodes_state`, each array its own copy, as recorded."""
    lengths = state["lengths"].numpy()
    if not len(lengths):
        return []
    points, spans = np.cumsum(lengths + 1)[:-1], np.cumsum(lengths)[:-1]

    def split(name: str, at: np.ndarray) -> list[np.ndarray]:
        return [part.copy() for part in np.split(state[name].numpy(), at)]

    fields = {name: split(name, points) for name in _PER_POINT}
    fields.update({name: split(name, spans) for name in _PER_SPAN})
    obs = [[part.copy() for part in np.split(o.numpy(), points)] for o in state["obs"]]
    per_episode = {name: state[name].numpy() for name in _PER_EPISODE}
    return [Episode(obs=[o[k] for o in obs], **{name: fields[name][k] for name in fields},
                    terminated=bool(per_episode["terminated"][k]), truncated=bool(per_episode["truncated"][k]),
                    gamma=float(per_episode["gamma"][k]), cut=per_episode["cut"][k].copy(),
                    slot=int(per_episode["slot"][k]))
            for k in range(len(lengths))]


def episode_from_state(state: dict) -> Episode:
    fields = {k: ([o.numpy() for o in v] if k == "obs" else v.numpy() if isinstance(v, torch.Tensor) else v)
              for k, v in state.items()}
    fields.setdefault("cut", np.zeros(fields["ready"].shape[1], dtype=bool))   # checkpoints from before it was kept
    return Episode(**fields)
