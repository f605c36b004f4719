"""The abstract Warehouse Tool Delivery (every variant) as numba kernels over B environments.

The same rules as :mod:`twin.domains.warehouse` (read its docstring for them),
written over arrays: TurtleBots move in index order, then the Fetch, then the
humans; the staging area is a FIFO of at most ``staging_capacity`` tools.
Every fact (map, waypoints, speeds, durations, human timings, supplies,
rewards) is copied from a built Python domain, so it comes from the same
scenario file.  Distances are rounded with :func:`python_round`, which is
Python's ``round`` exactly.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from twin.core import FAILED, RUNNING, SUCCEEDED, TIMED_OUT
from twin.domains.warehouse import NONE, Warehouse
from twin.kernels import engine
from twin.kernels.engine import helper
from twin.kernels.rounding import python_round
from twin.registry import OptionError


class Params(NamedTuple):
    n_tbs: int
    n_humans: int
    n_types: int
    staging_capacity: int
    per_type: int
    speed: float
    go_tool_wait: int
    go_tool: int            # TurtleBot macro-action index of Go-Tool
    go_tr: int              # ... and of Go-TR
    table_index: int        # the "Table" waypoint index (= go_tool)
    pass_offset: int        # Fetch macro-action index of Pass-to-M0
    search_offset: int      # ... and of Search-Tool0
    r_step: float
    r_delivery: float
    r_late_delivery: float
    r_failed_pass: float
    width: float
    height: float
    fetch_x: float
    fetch_y: float
    gamma: float
    horizon: int
    targets: np.ndarray        # [m, n + 2, 2] per TurtleBot, the target of each macro-action
    table_spots: np.ndarray    # [m, 2]
    starts: np.ndarray         # [m, 2]
    subtask_ticks: np.ndarray  # [n, k + 1]
    fetch_costs: np.ndarray    # [1 + m + k] ticks of each Fetch macro-action


class World(NamedTuple):
    tb_x: np.ndarray        # [B, m]
    tb_y: np.ndarray        # [B, m]
    tb_wp: np.ndarray       # [B, m] last waypoint reached (NONE at reset)
    tb_act: np.ndarray      # [B, m]
    tb_waited: np.ndarray   # [B, m] Go-Tool waiting ticks
    basket: np.ndarray      # [B, m, k]
    f_act: np.ndarray       # [B]
    f_left: np.ndarray      # [B] ticks left of the Fetch's macro-action
    f_new: np.ndarray       # [B] its macro-action has not ticked yet
    f_failed: np.ndarray    # [B] the pass's start condition failed
    staged: np.ndarray      # [B, capacity] FIFO of staged tool types
    n_staged: np.ndarray    # [B]
    found: np.ndarray       # [B, k]
    h_step: np.ndarray      # [B, n]
    h_left: np.ndarray      # [B, n]
    h_obtained: np.ndarray  # [B, n]
    h_finished: np.ndarray  # [B, n]
    n_served: np.ndarray    # [B]


def params_from(domain: Warehouse, horizon: int) -> Params:
    d = domain
    if d.calibration is not None:
        raise OptionError("the Warehouse kernel runs the nominal durations only; a warehouse with the "
                          "'calibration' option runs with twin.make")
    if d.basket_capacity is not None:
        raise OptionError("the Warehouse kernel has baskets without a capacity; a warehouse with the "
                          "'basket_capacity' option runs with twin.make")
    return Params(
        n_tbs=d.n_tbs, n_humans=d.n_humans, n_types=d.n_types, staging_capacity=d.staging_capacity,
        per_type=d.per_type, speed=d.speed, go_tool_wait=d.go_tool_wait, go_tool=d.go_tool, go_tr=d.go_tr,
        table_index=d.table_index, pass_offset=d.pass_offset, search_offset=d.search_offset,
        r_step=d._r_step, r_delivery=d._r_delivery, r_late_delivery=d._r_late_delivery,
        r_failed_pass=d.rewards["failed_pass"], width=d.map_size[0], height=d.map_size[1],
        fetch_x=d.fetch_position[0], fetch_y=d.fetch_position[1], gamma=d.gamma, horizon=horizon,
        targets=np.array(d.targets, np.float64), table_spots=np.array(d.table_spots, np.float64),
        starts=np.array(d.starts, np.float64), subtask_ticks=np.array(d.subtask_ticks, np.int64),
        fetch_costs=np.array(d.fetch_costs, np.int64),
    )


def new_world(num_envs: int, params: Params) -> World:
    b, m, n, k = num_envs, params.n_tbs, params.n_humans, params.n_types
    return World(
        tb_x=np.zeros((b, m)), tb_y=np.zeros((b, m)), tb_wp=np.zeros((b, m), np.int64),
        tb_act=np.zeros((b, m), np.int64), tb_waited=np.zeros((b, m), np.int64),
        basket=np.zeros((b, m, k), np.int64), f_act=np.zeros(b, np.int64), f_left=np.zeros(b, np.int64),
        f_new=np.zeros(b, np.bool_), f_failed=np.zeros(b, np.bool_),
        staged=np.zeros((b, params.staging_capacity), np.int64), n_staged=np.zeros(b, np.int64),
        found=np.zeros((b, k), np.int64), h_step=np.zeros((b, n), np.int64), h_left=np.zeros((b, n), np.int64),
        h_obtained=np.zeros((b, n), np.bool_), h_finished=np.zeros((b, n), np.bool_),
        n_served=np.zeros(b, np.int64),
    )


# -- the domain hooks, per environment ---------------------------------------------------


@helper
def _reset_world(p: Params, w: World, b: int) -> None:
    for i in range(p.n_tbs):
        w.tb_x[b, i] = p.starts[i, 0]
        w.tb_y[b, i] = p.starts[i, 1]
        w.tb_wp[b, i] = NONE
        w.tb_act[b, i] = p.go_tool
        w.tb_waited[b, i] = 0
        w.basket[b, i, :] = 0
    w.f_act[b] = 0
    w.f_left[b] = 0
    w.f_new[b] = False
    w.f_failed[b] = False
    w.n_staged[b] = 0
    w.found[b, :] = 0
    for h in range(p.n_humans):
        w.h_step[b, h] = 0
        w.h_left[b, h] = p.subtask_ticks[h, 0]
        w.h_obtained[b, h] = False
        w.h_finished[b, h] = False
    w.n_served[b] = 0


@helper
def _start(p: Params, w: World, b: int, agent: int, action: int) -> None:
    if agent == p.n_tbs:
        w.f_act[b] = action
        w.f_new[b] = True
    else:
        w.tb_act[b, agent] = action
        w.tb_waited[b, agent] = 0


@helper
def _waiting(p: Params, w: World, b: int, i: int) -> bool:
    """TurtleBot i is on Go-Tool at its table spot and has waited at least one tick."""
    return w.tb_act[b, i] == p.go_tool and w.tb_wp[b, i] == p.table_index and w.tb_waited[b, i] >= 1


@helper
def _complete(p: Params, w: World, status: np.ndarray, b: int, a: int) -> float:
    """End the Fetch's macro-action ``a``; return its reward."""
    f = p.n_tbs
    if a < p.pass_offset:
        status[b, f] = SUCCEEDED
        return 0.0
    if a < p.search_offset:
        i = a - p.pass_offset
        failed = w.f_failed[b]
        w.f_failed[b] = False
        if failed or not _waiting(p, w, b, i):
            status[b, f] = FAILED
            return p.r_failed_pass
        if w.n_staged[b] > 0:
            w.basket[b, i, w.staged[b, 0]] += 1
            for s in range(1, w.n_staged[b]):
                w.staged[b, s - 1] = w.staged[b, s]
            w.n_staged[b] -= 1
        status[b, i] = SUCCEEDED
        w.tb_waited[b, i] = 0
        status[b, f] = SUCCEEDED
        return 0.0
    j = a - p.search_offset
    if w.n_staged[b] < p.staging_capacity and w.found[b, j] < p.per_type:
        w.staged[b, w.n_staged[b]] = j
        w.n_staged[b] += 1
        w.found[b, j] += 1
        status[b, f] = SUCCEEDED
    else:
        status[b, f] = FAILED
    return 0.0


@helper
def _tick(p: Params, w: World, status: np.ndarray, b: int) -> tuple[float, bool]:
    reward = p.r_step
    # 1. TurtleBots, in index order: motion, then delivery.
    for i in range(p.n_tbs):
        if status[b, i] != RUNNING:
            continue
        a = w.tb_act[b, i]
        tx, ty = p.targets[i, a, 0], p.targets[i, a, 1]
        x, y = w.tb_x[b, i], w.tb_y[b, i]
        moved = x != tx or y != ty
        if moved:
            dx, dy = tx - x, ty - y
            d = python_round(math.sqrt(dx * dx + dy * dy), 2)
            if d > p.speed:
                f = p.speed / d
                w.tb_x[b, i] = x + f * dx
                w.tb_y[b, i] = y + f * dy
                continue
            w.tb_x[b, i] = tx
            w.tb_y[b, i] = ty
        w.tb_wp[b, i] = a
        if a == p.go_tool:
            if not moved:
                w.tb_waited[b, i] += 1
                if w.tb_waited[b, i] >= p.go_tool_wait:
                    status[b, i] = TIMED_OUT
            continue
        status[b, i] = SUCCEEDED
        if a < p.n_humans and not w.h_obtained[b, a]:
            tool = w.h_step[b, a]
            if tool < p.n_types and w.basket[b, i, tool] > 0:
                w.basket[b, i, tool] -= 1
                w.h_obtained[b, a] = True
                reward += p.r_delivery if w.h_left[b, a] > 0 else p.r_late_delivery
                if tool == p.n_types - 1:
                    w.n_served[b] += 1
    # 2. The Fetch (it sees the TurtleBots as moved this tick).
    f = p.n_tbs
    if status[b, f] == RUNNING:
        a = w.f_act[b]
        if w.f_new[b]:
            w.f_new[b] = False
            w.f_left[b] = p.fetch_costs[a]
            if p.pass_offset <= a < p.search_offset:
                w.f_failed[b] = not _waiting(p, w, b, a - p.pass_offset)
        w.f_left[b] -= 1
        if w.f_left[b] <= 0:
            reward += _complete(p, w, status, b, a)
    # 3. Humans.
    for h in range(p.n_humans):
        if w.h_finished[b, h]:
            continue
        w.h_left[b, h] -= 1
        if w.h_left[b, h] <= 0 and w.h_obtained[b, h]:
            step = w.h_step[b, h]
            if step == p.n_types:
                w.h_finished[b, h] = True
            else:
                step += 1
                w.h_step[b, h] = step
                w.h_left[b, h] = p.subtask_ticks[h, step]
                if step < p.n_types:
                    w.h_obtained[b, h] = False
    return reward, w.n_served[b] == p.n_humans


@helper
def _observe(p: Params, w: World, b: int, agent: int, out: np.ndarray) -> None:
    out[:] = 0.0
    k = p.n_types
    if agent == p.n_tbs:
        for s in range(w.n_staged[b]):
            out[w.staged[b, s]] += 1.0
        for i in range(p.n_tbs):
            if w.tb_x[b, i] == p.table_spots[i, 0] and w.tb_y[b, i] == p.table_spots[i, 1]:
                out[k + i] = 1.0
        return
    loc_size = p.n_humans + 3
    wp = w.tb_wp[b, agent]
    out[wp if wp != NONE else loc_size - 1] = 1.0
    base = loc_size
    if 0 <= wp < p.n_humans:
        out[base + wp * (k + 1) + w.h_step[b, wp]] = 1.0
    base += (k + 1) * p.n_humans
    for j in range(k):
        out[base + j] = w.basket[b, agent, j]
    base += k
    if wp == NONE or wp >= p.go_tr:
        staged = w.n_staged[b]
        if staged:
            out[base + staged - 1] = 1.0


@helper
def _write_state(p: Params, w: World, status: np.ndarray, b: int, out: np.ndarray) -> None:
    m, k = p.n_tbs, p.n_types
    q = 0
    for i in range(m):
        out[q] = w.tb_x[b, i] / p.width
        out[q + 1] = w.tb_y[b, i] / p.height
        q += 2
    out[q] = p.fetch_x / p.width
    out[q + 1] = p.fetch_y / p.height
    q += 2
    for i in range(m):
        for j in range(k):
            out[q] = w.basket[b, i, j]
            q += 1
    out[q:q + 2 * k] = 0.0
    for s in range(w.n_staged[b]):
        out[q + w.staged[b, s]] += 1.0
    q += k
    a = w.f_act[b]
    if p.pass_offset <= a < p.search_offset and status[b, m] == RUNNING and w.n_staged[b] > 0:
        out[q + w.staged[b, 0]] = 1.0
    q += k
    out[q] = w.f_left[b] / p.fetch_costs[a]
    q += 1
    for h in range(p.n_humans):
        step = w.h_step[b, h]
        for s in range(k + 1):
            out[q + s] = 1.0 if s == step else 0.0
        q += k + 1
        left = w.h_left[b, h]
        out[q] = 1.0 - left / p.subtask_ticks[h, step] if left >= 0 else -1.0
        q += 1


engine.register(Params, engine.Hooks(
    reset_world=_reset_world, start=_start, tick=_tick, observe=_observe, write_state=_write_state,
))
reset = engine.reset
step = engine.step
