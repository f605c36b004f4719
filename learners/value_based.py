"""What the macro-action Q-learners share (thesis Ch. 3–4): replay, sampled windows, double-Q targets.

Finished episodes go into a replay buffer (bounded in episodes and/or ticks).
Every ``train_every_ticks`` collected ticks ("Train freq (step)") the learner
samples ``batch_size`` whole episodes or traces of ``trace_ticks`` ticks
("Trace length"; histories start fresh at a trace's first transition),
squeezes them (Mac-CERTs or Mac-JERTs) and takes one step on the double-DQN
loss

    y = r^c + gamma^tau Q^-(h', argmax_m' Q(h', m'))    (0 after the terminal state)
    L = mean( max(beta * delta, delta)^2 ),  delta = y - Q(h, m)

where ``beta`` < 1 is the hysteretic learning rate for negative TD errors
(Dec-HDDRQN; ``beta`` = 1 is plain double DQN).  Training starts after
``start_train_episodes`` (the warm-up); ε and ``beta`` count their linear
schedules from its end, as the reference does.  Target networks are copied
every ``target_update_every_ticks`` ticks.  Training happens between batches
of episodes rather than between ticks (the reference interleaves it with
acting), with the same number of gradient steps per collected tick.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np
import torch
from torch import nn

from learners.actor_critic import TransitionBatch
from learners.base import adam, load_networks_state, networks_state
from learners.buffers import (Episode, Transitions, episode_from_state, episodes_from_state, episodes_state, pad,
                              terminated_mac_certs)
from learners.exploration import LinearSchedule
from learners.networks import NetGroup
from learners.targets import crossed, hard_update


@dataclass
class QConfig:
    """Hyper-parameters of the Q-learners (names follow the thesis's appendix tables)."""

    lr: float = 1e-3
    batch_size: int = 32
    replay_episodes: int = 1000            # "Replay-buffer size (episode)"; 0 = unbounded
    replay_ticks: int = 0                  # "Replay-buffer size (step)"; 0 = unbounded
    trace_ticks: int = 0                   # "Trace length (step)"; 0 = whole episodes
    train_every_ticks: int = 10            # "Train freq (step)"
    target_update_every_ticks: int = 5000  # "Target-net update freq (step)"
    start_train_episodes: int = 2
    hysteresis_start: float = 0.2          # beta for negative TD errors, linearly moving to ...
    hysteresis_end: float = 0.4
    hysteresis_decay_episodes: int = 4000  # counted from the end of the warm-up
    grad_clip_norm: float = 0.0
    explore_with_history: bool = True      # the reference's --h_explore: exploration acts on the history too
    mlp: list[int] = field(default_factory=lambda: [32, 32])
    gru: int = 32


class EpisodeReplay:
    """The most recent episodes, within an episode and a tick budget."""

    def __init__(self, max_episodes: int, max_ticks: int) -> None:
        self.max_episodes, self.max_ticks = max_episodes, max_ticks
        self.episodes: deque[Episode] = deque()
        self.ticks = 0

    def __len__(self) -> int:
        return len(self.episodes)

    def add(self, episode: Episode) -> None:
        self.episodes.append(episode)
        self.ticks += int(episode.tick[-1])
        while len(self.episodes) > 1 and (
                (self.max_episodes and len(self.episodes) > self.max_episodes)
                or (self.max_ticks and self.ticks > self.max_ticks)):
            self.ticks -= int(self.episodes.popleft().tick[-1])

    def state_dict(self) -> dict:
        return episodes_state(list(self.episodes))

    def load_state_dict(self, state: dict | list[dict]) -> None:
        """From :meth:`state_dict`, or from a checkpoint written before it packed the episodes (one dict each)."""
        self.episodes.clear()
        self.ticks = 0
        episodes = episodes_from_state(state) if isinstance(state, dict) else [episode_from_state(s) for s in state]
        for episode in episodes:
            self.add(episode)


@dataclass(frozen=True)
class Window:
    """Ticks ``first_tick … last_tick`` of one sampled episode (whole episode: 0 … its last tick)."""

    first_tick: int
    last_tick: int


def sample_episodes(replay: EpisodeReplay, n: int, trace_ticks: int,
                    rng: np.random.Generator) -> tuple[list[Episode], list[Window]]:
    """``n`` episodes (whole), or ``n`` traces of ``trace_ticks`` ticks, drawn uniformly from the replay.

    Traces follow the reference's trace replay: an episode of ``T`` ticks holds
    ``T + L - 1`` traces of ``L`` ticks — the windows ending at each of its
    ticks and the end-padded windows starting at its last ticks — so an
    episode's opening (whose history starts at the reset) is well represented.
    """
    episodes = list(replay.episodes)
    if trace_ticks <= 0:
        chosen = [episodes[i] for i in rng.integers(len(episodes), size=n)]
        return chosen, [Window(0, int(e.tick[-1]) - 1) for e in chosen]
    counts = np.array([int(e.tick[-1]) + trace_ticks - 1 for e in episodes], dtype=np.float64)
    chosen = [episodes[i] for i in rng.choice(len(episodes), size=n, p=counts / counts.sum())]
    windows = []
    for e in chosen:
        i = int(rng.integers(int(e.tick[-1]) + trace_ticks - 1))
        windows.append(Window(max(0, i - trace_ticks + 1), min(int(e.tick[-1]) - 1, i)))
    return chosen, windows


def within(transitions: Transitions, window: Window, episode: Episode) -> Transitions:
    """The transitions that end inside the window (their last tick in it), as the reference squeezes a trace.

    ``terminal`` only if the kept transitions reach the episode's end.
    """
    if window.first_tick == 0 and window.last_tick == int(episode.tick[-1]) - 1 and len(transitions):
        return transitions                # the whole episode: everything ends inside
    last_tick = episode.tick[transitions.end] - 1
    keep = (last_tick >= window.first_tick) & (last_tick <= window.last_tick)
    ends_episode = bool(keep.any()) and int(transitions.end[keep][-1]) == episode.length
    return Transitions(
        start=transitions.start[keep], end=transitions.end[keep], action=transitions.action[keep],
        reward=transitions.reward[keep], duration=transitions.duration[keep],
        start_tick=transitions.start_tick[keep], terminal=transitions.terminal and ends_episode,
    )


@dataclass(frozen=True)
class Rows:
    """One sample's transitions (an agent's Mac-CERTs or the team's Mac-JERTs in one window) as a Q-update
    reads them, ready to be stacked.

    ``columns`` (L, 7) float64: start, end, action (a joint action's flat
    index), reward, gamma**duration, gamma**start tick, 1 on a last
    transition that ended the task (integers and float32-rounded values
    survive the float64 round trip unchanged); ``history`` (L+1, obs): the
    observations at each start and at the last end; ``next_allowed`` (L, A)
    bool, for conditional targets: the joint actions possible at each end.
    """

    columns: np.ndarray
    history: np.ndarray
    next_allowed: np.ndarray | None = None

    @classmethod
    def of(cls, transitions: Transitions, obs: np.ndarray, gamma: float, action: np.ndarray | None = None,
           next_allowed: np.ndarray | None = None) -> "Rows":
        done = np.zeros(len(transitions))
        if transitions.terminal and len(transitions):
            done[-1] = 1.0
        columns = np.column_stack([
            transitions.start, transitions.end, transitions.action if action is None else action,
            transitions.reward, gamma ** transitions.duration.astype(np.float64),
            gamma ** transitions.start_tick.astype(np.float64), done]).astype(np.float64, copy=False)
        return cls(columns, obs[np.append(transitions.start, transitions.end[-1:])], next_allowed)


def window_rows(episode: Episode, window: Window, key: tuple, transitions: Transitions,
                build: Callable[[Transitions], Rows]) -> Rows:
    """``build`` of the ``transitions`` inside ``window``; a whole episode's rows are kept with it under ``key``.

    A replayed episode is sampled many times, and assembling it again each
    time was an eighth of a Mac-Dec-Q step.
    """
    if window.first_tick != 0 or window.last_tick != int(episode.tick[-1]) - 1:
        return build(within(transitions, window, episode))
    if key not in episode.squeezed:
        episode.squeezed[key] = build(transitions)
    return episode.squeezed[key]


def cert_rows(episode: Episode, window: Window, agent: int, gamma: float) -> Rows:
    """Agent ``agent``'s Mac-CERTs inside ``window`` (history starting at the window's first transition), over
    the macro-actions that terminated: as the reference squeezes, one the episode's end cut off is left out."""
    return window_rows(episode, window, ("cert_rows", agent, gamma), terminated_mac_certs(episode, agent),
                       lambda t: Rows.of(t, episode.obs[agent], gamma))


@dataclass(frozen=True)
class StackedRows:
    """Rows of a mini-batch stacked and padded: the transitions, the histories (and their lengths, to run them
    packed), the conditional masks if any."""

    batch: TransitionBatch
    history: torch.Tensor
    history_lengths: torch.Tensor
    next_allowed: torch.Tensor | None


def stacked_rows(rows: list[Rows]) -> StackedRows:
    """What ``TransitionBatch.of`` and ``pad`` give for the rows' transitions, in one copy per tensor kind."""
    lengths = np.array([len(r.columns) for r in rows], dtype=np.int64)
    real = np.arange(int(lengths.max(initial=0))) < lengths[:, None]
    columns = np.zeros((*real.shape, 7))
    for b, r in enumerate(rows):
        columns[b, :len(r.columns)] = r.columns
    c = torch.from_numpy(columns)
    batch = TransitionBatch(
        start=c[..., 0].long(), end=c[..., 1].long(), action=c[..., 2].long(),
        reward=c[..., 3].float(), discount=c[..., 4].float(), weight=c[..., 5].float(),
        mask=torch.from_numpy(real).float(), not_done=1.0 - c[..., 6].float(),
    )
    allowed = None
    if rows and rows[0].next_allowed is not None:
        allowed = pad([r.next_allowed for r in rows], value=True, dtype=torch.bool)
    history_lengths = torch.from_numpy(np.array([len(r.history) for r in rows], dtype=np.int64))
    return StackedRows(batch, pad([r.history for r in rows]), history_lengths, allowed)


def double_q_loss(q: torch.Tensor, q_target_next: torch.Tensor, batch, allowed_next: torch.Tensor | None,
                  beta: float, next_action: torch.Tensor | None = None) -> torch.Tensor:
    """Hysteretic double-DQN loss over a padded batch.

    ``q`` (B, L+1, A): the online network over the histories of each
    transition's start and, last, the end of the final transition;
    ``q_target_next`` (B, L, A): the target network at each transition's end.
    The next macro-action is the online argmax at the end — restricted by
    ``allowed_next`` (B, L, A) for conditional targets — unless ``next_action``
    (B, L) gives it (MacDec-DDRQN lets the centralized Q choose it).
    """
    q_taken = q[:, :-1].gather(-1, batch.action.unsqueeze(-1)).squeeze(-1)
    with torch.no_grad():
        if next_action is None:
            online_next = q[:, 1:]
            if allowed_next is not None:
                online_next = online_next.masked_fill(~allowed_next, -torch.inf)
            next_action = online_next.argmax(-1)
        value_next = q_target_next.gather(-1, next_action.unsqueeze(-1)).squeeze(-1)
        target = batch.reward + batch.discount * value_next * batch.not_done
    delta = target - q_taken
    delta = torch.maximum(beta * delta, delta)
    return (delta ** 2 * batch.mask).sum() / batch.mask.sum().clamp(min=1.0)


class ValueBasedLearner:
    """Replay, schedules and bookkeeping shared by the Q-learners; subclasses implement ``train_step``.

    ``replays`` maps names to buffers (one, ``"main"``, unless a learner keeps
    experience from different behaviour policies apart); ``store`` decides
    where episodes go and ``training_ticks`` which ticks count for the
    training and target-update cadence.
    """

    config: QConfig

    def __init__(self, replays: tuple[str, ...] = ("main",)) -> None:
        self.modules: dict[str, nn.Module] = {}
        self.optimizers: dict[str, torch.optim.Optimizer] = {}
        self.targets: list[tuple[nn.Module, nn.Module]] = []
        c = self.config
        self.replays = {name: EpisodeReplay(c.replay_episodes, c.replay_ticks) for name in replays}
        self.rng = np.random.default_rng(int(torch.randint(2**31, (1,))))
        self.hysteresis = LinearSchedule(c.hysteresis_start, c.hysteresis_end, c.hysteresis_decay_episodes)
        self.counters = {"episodes": 0, "ticks": 0, "untrained_ticks": 0}

    @property
    def policy(self):
        """What evaluation runs: the learner's acting controller unless a subclass says otherwise."""
        return self.controller

    @property
    def warm_up_episodes(self) -> int:
        """Episodes collected before training starts.  As in the reference, ε (the runner's) and the hysteresis
        β count their schedules from its end: the warm-up explores with ε = ``epsilon_start`` throughout."""
        return self.config.start_train_episodes

    def _q_net(self, name: str, net: nn.Module, target: nn.Module) -> nn.Module:
        hard_update(target, net)
        target.requires_grad_(False)   # bootstrap values only: no autograd graph on target forwards
        self.modules[name], self.modules[f"{name}_target"] = net, target
        self.optimizers[name] = adam(net, self.config.lr)
        self.targets.append((target, net))
        return net

    def q_values(self, names: list[str], stacks: list[StackedRows]) -> tuple[list[torch.Tensor], list[torch.Tensor]]:
        """The named Q-networks' and their target networks' outputs on the histories of ``stacks[k]`` for network ``k``.

        Each kind runs as one group (:class:`NetGroup`), packed: the padded
        steps of a history are mostly not computed (the loss masks them;
        packing the targets too is ≈ a quarter cheaper on Warehouse-A's long,
        unequal histories).  The targets run without autograd (on replayed
        batches of dozens of episodes, carrying them through the online
        networks' backward would cost more than their own pass).
        """
        inputs = [s.history for s in stacks]
        lengths = [s.history_lengths for s in stacks]
        q = NetGroup([self.modules[n] for n in names])(inputs, lengths)
        with torch.no_grad():
            q_target = NetGroup([self.modules[f"{n}_target"] for n in names])(inputs, lengths)
        return q, q_target

    def _optimize(self, name: str, loss: torch.Tensor) -> float:
        return self._optimize_each([name], [loss])[0]

    def _optimize_each(self, names: list[str], losses: list[torch.Tensor]) -> list[float]:
        """One step of each named network on its own loss (one backward through the sum: the losses are independent)."""
        for name in names:
            self.optimizers[name].zero_grad()
        torch.stack(losses).sum().backward()
        for name in names:
            if self.config.grad_clip_norm > 0:
                nn.utils.clip_grad_norm_(self.modules[name].parameters(), self.config.grad_clip_norm)
            self.optimizers[name].step()
        return [loss.item() for loss in losses]

    def sample(self, replay: str = "main") -> tuple[list[Episode], list[Window]]:
        """A mini-batch of episodes from a replay, each with the window it is trained on."""
        return sample_episodes(self.replays[replay], self.config.batch_size, self.config.trace_ticks, self.rng)

    def store(self, episodes: list[Episode]) -> None:
        for ep in episodes:
            self.replays["main"].add(ep)

    def training_ticks(self, episodes: list[Episode]) -> int:
        return sum(int(ep.tick[-1]) for ep in episodes)

    def train_step(self, beta: float) -> dict[str, float]:
        raise NotImplementedError

    def update(self, episodes: list[Episode], epsilon: float) -> dict[str, float]:
        c, n = self.config, self.counters
        self.store(episodes)
        ticks = self.training_ticks(episodes)
        before = n["ticks"]
        n["episodes"] += len(episodes)
        n["ticks"] += ticks
        stats: dict[str, float] = {}
        if n["episodes"] >= c.start_train_episodes and all(len(r) for r in self.replays.values()):
            n["untrained_ticks"] += ticks
            beta = self.hysteresis(n["episodes"] - c.start_train_episodes)
            while n["untrained_ticks"] >= c.train_every_ticks:
                n["untrained_ticks"] -= c.train_every_ticks
                stats = self.train_step(beta)
        if crossed(before, n["ticks"], c.target_update_every_ticks):
            for target, source in self.targets:
                hard_update(target, source)
        return stats

    def after_episodes(self, before: int, after: int) -> None:
        """Target networks follow ticks here (see ``update``)."""

    def state_dict(self) -> dict[str, Any]:
        return {
            **networks_state(self.modules, self.optimizers),
            "counters": dict(self.counters),
            "rng": self.rng.bit_generator.state,
            "replays": {k: r.state_dict() for k, r in self.replays.items()},
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        load_networks_state(state, self.modules, self.optimizers)
        self.counters = dict(state["counters"])
        self.rng.bit_generator.state = state["rng"]
        for k, r in self.replays.items():
            r.load_state_dict(state["replays"][k])
