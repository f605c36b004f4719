"""Capture Target (macro and primitive) as numba kernels over B environments.

The same rules as :mod:`twin.domains.capture_target`, written over arrays, and
the same random numbers: each environment has its own copy of Python's
``random.Random`` (:mod:`twin.kernels.python_random`), seeded like
``MacroEngine.seed`` and drawn from in the domain's order, so a seeded kernel
environment follows the Python one draw for draw.  Grid, slip and flicker
probabilities, reward and gamma are copied from a built Python domain.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from twin.core import FAILED, SUCCEEDED
from twin.domains.capture_target import MOVE_TO_TARGET, STAY, CaptureTarget
from twin.kernels import engine
from twin.kernels import python_random as pyrandom
from twin.kernels.engine import entry_point, helper

MOVES = np.array([[0, 1], [0, -1], [-1, 0], [1, 0], [0, 0]], np.int64)         # N, S, W, E, Stay
PERPENDICULAR = np.array([[2, 3], [3, 2], [1, 0], [0, 1], [4, 4]], np.int64)   # where a slip goes
N_AGENTS = 2


class Params(NamedTuple):
    grid: int
    primitive: bool
    slip: float
    flicker: float
    capture_reward: float
    gamma: float
    horizon: int
    moves: np.ndarray          # [5, 2]
    perpendicular: np.ndarray  # [5, 2]


class World(NamedTuple):
    pos: np.ndarray          # [B, 2, 2]
    target: np.ndarray       # [B, 2]
    action: np.ndarray       # [B, 2]
    sees_target: np.ndarray  # [B, 2] this tick's flicker draw
    has_seen: np.ndarray     # [B, 2] saw the target at least once
    last_seen: np.ndarray    # [B, 2, 2] where
    mt: np.ndarray           # [B, 624] each environment's random.Random state
    mt_pos: np.ndarray       # [B]


def params_from(domain: CaptureTarget, horizon: int) -> Params:
    return Params(
        grid=domain.size, primitive=domain.primitive, slip=domain.slip, flicker=domain.flicker,
        capture_reward=domain.capture_reward, gamma=domain.gamma, horizon=horizon,
        moves=MOVES, perpendicular=PERPENDICULAR,
    )


def new_world(num_envs: int, params: Params) -> World:
    b = num_envs
    return World(
        pos=np.zeros((b, 2, 2), np.int64), target=np.zeros((b, 2), np.int64), action=np.zeros((b, 2), np.int64),
        sees_target=np.zeros((b, 2), np.bool_), has_seen=np.zeros((b, 2), np.bool_),
        last_seen=np.zeros((b, 2, 2), np.int64), mt=np.zeros((b, pyrandom.N), np.uint32),
        mt_pos=np.full(b, pyrandom.N, np.int64),
    )


# -- the domain hooks, per environment -------------------------------------------------------


@helper
def _sense(p: Params, w: World, b: int) -> None:
    """Draw this tick's flicker for each agent and remember where it saw the target."""
    for i in range(N_AGENTS):
        w.sees_target[b, i] = pyrandom.random(w.mt, w.mt_pos, b) >= p.flicker
    for i in range(N_AGENTS):
        if w.sees_target[b, i]:
            w.has_seen[b, i] = True
            w.last_seen[b, i, 0] = w.target[b, 0]
            w.last_seen[b, i, 1] = w.target[b, 1]


@helper
def _move(p: Params, w: World, b: int, i: int, direction: int) -> None:
    if direction != STAY and pyrandom.random(w.mt, w.mt_pos, b) < p.slip:
        direction = p.perpendicular[direction, 1 if pyrandom.random(w.mt, w.mt_pos, b) < 0.5 else 0]
    n = p.grid
    w.pos[b, i, 0] = (w.pos[b, i, 0] + p.moves[direction, 0] + n) % n
    w.pos[b, i, 1] = (w.pos[b, i, 1] + p.moves[direction, 1] + n) % n


@helper
def _distance(p: Params, w: World, b: int, i: int, d: int, gx: int, gy: int) -> int:
    """Squared straight-line distance to the goal after move d (on the torus's coordinates)."""
    n = p.grid
    dx = (w.pos[b, i, 0] + p.moves[d, 0] + n) % n - gx
    dy = (w.pos[b, i, 1] + p.moves[d, 1] + n) % n - gy
    return dx * dx + dy * dy


@helper
def _greedy_direction(p: Params, w: World, b: int, i: int, gx: int, gy: int) -> int:
    """The move (or Stay) closest to the goal in straight line, ties drawn like ``rng.choice``."""
    best, ties = _distance(p, w, b, i, 0, gx, gy), 1
    for d in range(1, 5):
        dist = _distance(p, w, b, i, d, gx, gy)
        if dist < best:
            best, ties = dist, 1
        elif dist == best:
            ties += 1
    pick = pyrandom.randbelow(w.mt, w.mt_pos, b, ties)
    for d in range(5):
        if _distance(p, w, b, i, d, gx, gy) == best:
            if pick == 0:
                return d
            pick -= 1
    return STAY


@helper
def _captured(w: World, b: int) -> bool:
    for i in range(N_AGENTS):
        if w.pos[b, i, 0] != w.target[b, 0] or w.pos[b, i, 1] != w.target[b, 1]:
            return False
    return True


@helper
def _reset_world(p: Params, w: World, b: int) -> None:
    for i in range(N_AGENTS):
        w.pos[b, i, 0] = pyrandom.randbelow(w.mt, w.mt_pos, b, p.grid)
        w.pos[b, i, 1] = pyrandom.randbelow(w.mt, w.mt_pos, b, p.grid)
        w.action[b, i] = STAY
        w.has_seen[b, i] = False
    w.target[b, 0] = pyrandom.randbelow(w.mt, w.mt_pos, b, p.grid)
    w.target[b, 1] = pyrandom.randbelow(w.mt, w.mt_pos, b, p.grid)
    _sense(p, w, b)


@helper
def _start(p: Params, w: World, b: int, i: int, action: int) -> None:
    w.action[b, i] = action


@helper
def _tick(p: Params, w: World, status: np.ndarray, b: int) -> tuple[float, bool]:
    for i in range(N_AGENTS):
        action = w.action[b, i]
        if p.primitive:
            _move(p, w, b, i, action)
            status[b, i] = SUCCEEDED
        elif action == MOVE_TO_TARGET:
            if not w.has_seen[b, i]:
                status[b, i] = FAILED
                continue
            gx, gy = w.last_seen[b, i, 0], w.last_seen[b, i, 1]
            _move(p, w, b, i, _greedy_direction(p, w, b, i, gx, gy))
            if w.pos[b, i, 0] == gx and w.pos[b, i, 1] == gy:
                status[b, i] = SUCCEEDED
        else:
            status[b, i] = SUCCEEDED
    captured = _captured(w, b)
    if not captured:
        d = pyrandom.randbelow(w.mt, w.mt_pos, b, 5)
        w.target[b, 0] = (w.target[b, 0] + p.moves[d, 0] + p.grid) % p.grid
        w.target[b, 1] = (w.target[b, 1] + p.moves[d, 1] + p.grid) % p.grid
        captured = _captured(w, b)
    _sense(p, w, b)
    return (p.capture_reward if captured else 0.0), captured


@helper
def _observe(p: Params, w: World, b: int, i: int, out: np.ndarray) -> None:
    n = p.grid
    out[0] = w.pos[b, i, 0] / n
    out[1] = w.pos[b, i, 1] / n
    if w.sees_target[b, i]:
        out[2] = w.target[b, 0] / n
        out[3] = w.target[b, 1] / n
    else:
        out[2] = -1.0
        out[3] = -1.0


@helper
def _write_state(p: Params, w: World, status: np.ndarray, b: int, out: np.ndarray) -> None:
    n = p.grid
    for i in range(N_AGENTS):
        out[2 * i] = w.pos[b, i, 0] / n
        out[2 * i + 1] = w.pos[b, i, 1] / n
    out[4] = w.target[b, 0] / n
    out[5] = w.target[b, 1] / n


@entry_point
def seed(w: World, mask: np.ndarray, keys: np.ndarray, key_lengths: np.ndarray) -> None:
    """Seed the random streams of the environments where ``mask`` is set (``random.seed``'s key words)."""
    for b in range(mask.shape[0]):
        if mask[b]:
            pyrandom.seed(w.mt, w.mt_pos, b, keys[b], key_lengths[b])


engine.register(Params, engine.Hooks(
    reset_world=_reset_world, start=_start, tick=_tick, observe=_observe, write_state=_write_state,
))
reset = engine.reset
step = engine.step
