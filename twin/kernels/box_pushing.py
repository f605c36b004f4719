"""Box Pushing (macro and primitive) as numba kernels over B environments.

The same rules as :mod:`twin.domains.box_pushing`, written over arrays: cells
are integer (col, row), orientation 0 = N, 1 = E, 2 = S, 3 = W, the agents act
in index order within a tick and the big box moves only under a joint push.
Every fact (grid, starts, boxes, waypoints, rewards, gamma) is copied from a
built Python domain, so it comes from the same scenario file.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from twin.core import FAILED, RUNNING, SUCCEEDED
from twin.domains.box_pushing import BB, FORWARD, PUSH, STAY, TURN_LEFT, TURN_RIGHT, BoxPushing
from twin.kernels import engine
from twin.kernels.engine import helper

STEP = np.array([[0, 1], [1, 0], [0, -1], [-1, 0]], np.int64)
N_AGENTS = 2


class Params(NamedTuple):
    grid: int
    primitive: bool
    r_step: float
    r_big_box: float
    r_small_box: float
    r_wall: float
    r_push_big_box_alone: float
    gamma: float
    horizon: int
    starts: np.ndarray     # [2, 3] col, row, orientation
    box_starts: np.ndarray  # [3, 2] left col, row (small 0, small 1, big)
    waypoints: np.ndarray  # [4, 2] the Move-to targets
    ahead: np.ndarray      # [4, 2] (dcol, drow) one cell ahead, per orientation


class World(NamedTuple):
    pos: np.ndarray         # [B, 2, 2]
    ori: np.ndarray         # [B, 2]
    boxes: np.ndarray       # [B, 3, 2]
    action: np.ndarray      # [B, 2]
    joint_push: np.ndarray  # [B]
    started: np.ndarray     # [B, 2] began a macro-action since the last tick


def params_from(domain: BoxPushing, horizon: int) -> Params:
    r = domain.rewards
    return Params(
        grid=domain.n, primitive=domain.primitive, r_step=r["step"], r_big_box=r["big_box"],
        r_small_box=r["small_box"], r_wall=r["wall"], r_push_big_box_alone=r["push_big_box_alone"],
        gamma=domain.gamma, horizon=horizon,
        starts=np.array(domain._starts, np.int64), box_starts=np.array(domain._box_starts, np.int64),
        waypoints=np.array(domain.waypoints, np.int64), ahead=STEP,
    )


def new_world(num_envs: int, params: Params) -> World:
    b = num_envs
    return World(
        pos=np.zeros((b, 2, 2), np.int64), ori=np.zeros((b, 2), np.int64), boxes=np.zeros((b, 3, 2), np.int64),
        action=np.zeros((b, 2), np.int64), joint_push=np.zeros(b, np.bool_), started=np.zeros((b, 2), np.bool_),
    )


# -- geometry ---------------------------------------------------------------------


@helper
def _box_at(w: World, b: int, col: int, row: int) -> int:
    for k in range(3):
        bc, br = w.boxes[b, k, 0], w.boxes[b, k, 1]
        if br == row and (bc == col or (k == BB and bc + 1 == col)):
            return k
    return -1


@helper
def _inside(p: Params, col: int, row: int) -> bool:
    return 0 <= col < p.grid and 0 <= row < p.grid


@helper
def _at(w: World, b: int, i: int, col: int, row: int) -> bool:
    return w.pos[b, i, 0] == col and w.pos[b, i, 1] == row


@helper
def _at_big_box_waypoints(w: World, b: int) -> bool:
    """Both agents face north on the two cells below the big box (one each)."""
    if w.ori[b, 0] != 0 or w.ori[b, 1] != 0:
        return False
    bc, below = w.boxes[b, BB, 0], w.boxes[b, BB, 1] - 1
    return (_at(w, b, 0, bc, below) and _at(w, b, 1, bc + 1, below)) or (
        _at(w, b, 0, bc + 1, below) and _at(w, b, 1, bc, below)
    )


# -- one agent's primitive effects ------------------------------------------------------


@helper
def _forward(p: Params, w: World, b: int, i: int) -> tuple[float, bool]:
    """Move one cell forward, pushing a small box north; (penalty, bumped)."""
    o = w.ori[b, i]
    col, row = w.pos[b, i, 0] + p.ahead[o, 0], w.pos[b, i, 1] + p.ahead[o, 1]
    if not _inside(p, col, row):
        return p.r_wall, True
    k = _box_at(w, b, col, row)
    if k >= 0:
        if k == BB or o != 0:
            return p.r_push_big_box_alone, True
        w.boxes[b, k, 1] += 1
    w.pos[b, i, 0] = col
    w.pos[b, i, 1] = row
    return 0.0, False


@helper
def _turn(w: World, b: int, i: int, action_turn: int) -> None:
    w.ori[b, i] = (w.ori[b, i] + (3 if action_turn == TURN_LEFT else 1)) % 4


@helper
def _move_towards(p: Params, w: World, b: int, i: int, goal_col: int, goal_row: int) -> bool:
    """One tick of greedy navigation; True when at the goal facing north."""
    col, row = w.pos[b, i, 0], w.pos[b, i, 1]
    o = w.ori[b, i]
    if col == goal_col and row == goal_row:
        w.ori[b, i] = 0
        return True
    best, best_cost = 0, np.inf
    for d in range(4):
        c, r = col + p.ahead[d, 0], row + p.ahead[d, 1]
        if _box_at(w, b, c, r) >= 0:
            continue
        turns = min((d - o + 4) % 4, (o - d + 4) % 4)
        cost = abs(goal_col - c) + abs(goal_row - r) + 0.1 * turns
        if cost < best_cost:
            best, best_cost = d, cost
    turns = (best - o + 4) % 4
    if turns == 0:
        w.pos[b, i, 0] = col + p.ahead[best, 0]
        w.pos[b, i, 1] = row + p.ahead[best, 1]
    elif turns == 2:
        w.ori[b, i] = (o + 1) % 4
    else:
        w.ori[b, i] = best
    return _at(w, b, i, goal_col, goal_row) and w.ori[b, i] == 0


@helper
def _macro_tick(p: Params, w: World, status: np.ndarray, b: int, i: int, action: int) -> float:
    if action < PUSH:
        if _move_towards(p, w, b, i, p.waypoints[action, 0], p.waypoints[action, 1]):
            status[b, i] = SUCCEEDED
        return 0.0
    if action == PUSH:
        o = w.ori[b, i]
        dc, dr = p.ahead[o, 0], p.ahead[o, 1]
        if not _inside(p, w.pos[b, i, 0] + dc, w.pos[b, i, 1] + dr):
            status[b, i] = FAILED
            return p.r_wall
        penalty, bumped = _forward(p, w, b, i)
        col, row = w.pos[b, i, 0], w.pos[b, i, 1]
        box_home = False
        for k in range(3):
            box_home = box_home or w.boxes[b, k, 1] == p.grid - 1
        if bumped:
            status[b, i] = FAILED
        elif box_home or not _inside(p, col + dc, row + dr):
            status[b, i] = SUCCEEDED
        return penalty
    if action == TURN_LEFT or action == TURN_RIGHT:
        _turn(w, b, i, action)
    status[b, i] = SUCCEEDED
    return 0.0


# -- the domain hooks, per environment ------------------------------------------------------


@helper
def _reset_world(p: Params, w: World, b: int) -> None:
    for i in range(N_AGENTS):
        w.pos[b, i, 0] = p.starts[i, 0]
        w.pos[b, i, 1] = p.starts[i, 1]
        w.ori[b, i] = p.starts[i, 2]
        w.action[b, i] = STAY
        w.started[b, i] = False
    for k in range(3):
        w.boxes[b, k, 0] = p.box_starts[k, 0]
        w.boxes[b, k, 1] = p.box_starts[k, 1]
    w.joint_push[b] = False


@helper
def _start(p: Params, w: World, b: int, i: int, action: int) -> None:
    w.action[b, i] = action
    w.started[b, i] = True


@helper
def _tick(p: Params, w: World, status: np.ndarray, b: int) -> tuple[float, bool]:
    reward = p.r_step
    pushing = FORWARD if p.primitive else PUSH
    a0, a1 = w.action[b, 0], w.action[b, 1]
    if p.primitive:
        w.joint_push[b] = a0 == FORWARD and a1 == FORWARD and _at_big_box_waypoints(w, b)
    elif not w.joint_push[b]:
        w.joint_push[b] = w.started[b, 0] and w.started[b, 1] and a0 == PUSH and a1 == PUSH and _at_big_box_waypoints(w, b)
    w.started[b, 0] = False
    w.started[b, 1] = False
    joint = w.joint_push[b]
    if joint:
        w.boxes[b, BB, 1] += 1
        for i in range(N_AGENTS):
            w.pos[b, i, 1] += 1
    for i in range(N_AGENTS):
        action = w.action[b, i]
        if joint and action == pushing:
            status[b, i] = SUCCEEDED if p.primitive or w.boxes[b, BB, 1] == p.grid - 1 else RUNNING
            continue
        if p.primitive:
            if action == FORWARD:
                reward += _forward(p, w, b, i)[0]
            elif action == 1 or action == 2:
                _turn(w, b, i, TURN_LEFT if action == 1 else TURN_RIGHT)
            status[b, i] = SUCCEEDED
        else:
            reward += _macro_tick(p, w, status, b, i, action)
    arrived = False
    for k in range(3):
        if w.boxes[b, k, 1] == p.grid - 1:
            reward += p.r_big_box if k == BB else p.r_small_box
            arrived = True
    return reward, arrived


@helper
def _observe(p: Params, w: World, b: int, i: int, out: np.ndarray) -> None:
    o = w.ori[b, i]
    col, row = w.pos[b, i, 0] + p.ahead[o, 0], w.pos[b, i, 1] + p.ahead[o, 1]
    k = _box_at(w, b, col, row)
    small = 0 <= k < BB
    big = k == BB
    wall = not _inside(p, col, row)
    mate = _at(w, b, 1 - i, col, row)
    out[0] = small
    out[1] = big
    out[2] = not (small or big or wall or mate)
    out[3] = wall
    out[4] = mate


@helper
def _write_state(p: Params, w: World, status: np.ndarray, b: int, out: np.ndarray) -> None:
    n = p.grid
    for i in range(N_AGENTS):
        base = 6 * i
        out[base] = (w.pos[b, i, 0] + 0.5) / n
        out[base + 1] = (w.pos[b, i, 1] + 0.5) / n
        for o in range(4):
            out[base + 2 + o] = 1.0 if w.ori[b, i] == o else 0.0
    for k in range(3):
        out[12 + 2 * k] = (w.boxes[b, k, 0] + (1.0 if k == BB else 0.5)) / n
        out[13 + 2 * k] = (w.boxes[b, k, 1] + 0.5) / n


engine.register(Params, engine.Hooks(
    reset_world=_reset_world, start=_start, tick=_tick, observe=_observe, write_state=_write_state,
))
reset = engine.reset
step = engine.step
