"""The reference implementation's way of collecting a training batch: the episodes that finish first.

The reference (MacroMARL's ``EnvsRunner``) resets ``n_env`` environments,
steps them in tick lockstep, restarts each one as soon as its episode ends,
and stops after the tick on which the ``train_freq``-th episode finishes;
episodes still running are dropped.  Short episodes — those that end by
pushing a box to the goal — are therefore over-represented in every batch.
Its episode memory is a deque of ``train_freq`` episodes, appended in
finishing order (environment index order within a tick), so when more
episodes finish on that last tick than are needed, the *earliest* finished
ones fall out of the batch, not the last tick's.  That bias is what
lets the state-critic Mac-IAICC of the thesis escape Box Pushing's
small-box local optimum (without it every seed we ran settles on the two
small boxes), so it is available as ``collection = "first-finished"``.

The outcome equals stepping all environments tick by tick: an environment's
*clock* is the number of ticks it has run since the batch began; the last
tick is the ``n``-th earliest finishing clock, and the batch is the last
``n`` of the episodes finished by then, in (clock, slot) order.
Environments are advanced decision point by decision point, all together,
as long as their clock is before the ``n``-th earliest finish seen so far;
nothing after that can enter the batch.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from learners.actors import Controller
from learners.buffers import Episode, EpisodeRecorder
from learners.sources import EnvSlots, as_slots


def run_first_finished(envs: "EnvSlots | Sequence", controller: Controller, n: int, seed_of: Callable[[int], int],
                       mode: str, epsilon: float, rng: np.random.Generator) -> tuple[list[Episode], int]:
    """The reference's batch of ``n`` episodes from the environment slots run in lockstep; returns it and how many were started.

    Episode ``k`` started (counting from 0 in this call) runs with seed ``seed_of(k)``.
    """
    envs = as_slots(envs)
    memory = controller.initial_memory(len(envs))
    started = 0
    active: dict[int, list] = {}     # slot -> [recorder, decision, clock offset of the episode's start]
    finished: list[tuple[int, int, Episode]] = []   # (finishing clock, slot, episode)

    def start(offsets: dict[int, int]) -> None:
        nonlocal started
        seeds = {}
        for slot in offsets:
            seeds[slot] = seed_of(started)
            started += 1
        firsts = envs.reset(seeds)
        for slot, offset in offsets.items():
            controller.reset(memory, slot)
            active[slot] = [EpisodeRecorder(firsts[slot], envs.gamma, slot), firsts[slot], offset]

    def clock(slot: int) -> int:
        _, decision, offset = active[slot]
        return offset + decision.t

    start({slot: 0 for slot in range(len(envs))})
    cutoff = float("inf")
    while True:
        order = [s for s in sorted(active) if clock(s) < cutoff]
        if not order:
            break
        actions = controller.act(memory, order, [active[s][1] for s in order], mode, epsilon, rng)
        restarts = {}
        for slot, decision in zip(order, envs.step(order, actions)):
            entry = active[slot]
            entry[0].add(decision)
            entry[1] = decision
            if decision.done:
                end = clock(slot)
                finished.append((end, slot, entry[0].finish()))
                restarts[slot] = end
        start(restarts)
        if len(finished) >= n:
            cutoff = sorted(f[0] for f in finished)[n - 1]
    finished.sort(key=lambda f: (f[0], f[1]))
    by_last_tick = [episode for end, _, episode in finished if end <= cutoff]
    return by_last_tick[-n:], started
