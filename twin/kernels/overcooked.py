"""Overcooked-A/B (macro and primitive) as numba kernels over B environments.

The same rules as :mod:`twin.domains.overcooked` (read its docstring for
them), written over arrays: the reference's passes of agent moves and
interactions on the true map, every agent's belief and believed grid (as bit
masks over the cells, so maps have at most 62 cells), the compute phase and
post-tick checks of the macro-actions, and the best-first search with the
reference's heap order.  The map, task, rewards, view and detours are copied
from a built Python domain.  The domain draws no random numbers.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from twin.core import FAILED, RUNNING, SUCCEEDED
from twin.domains.overcooked import (
    AGENT, ASTAR_ORDER, COUNTER, DELIVERY, KNIFE, LETTUCE, M_CHOP, M_COUNTER, M_DELIVER, M_GET, M_KNIFE, M_MOVE,
    M_STAY, ONION, PLATE, SPACE, STAY, TOMATO, VEGETABLES, Overcooked,
)
from twin.kernels import engine
from twin.kernels.engine import helper

MAX_CELLS = 62  # cells are bits of an int64


class Params(NamedTuple):
    n_cells: int
    n_agents: int
    n_items: int
    P0: int                  # first plate item
    K0: int                  # first knife (cutting board) item
    A0: int                  # first agent item
    chops_needed: int
    primitive: bool
    r_step: float
    r_chop: float
    r_correct: float
    r_wrong: float
    gamma: float
    horizon: int
    base_free: int           # bit mask of the believed grid's floor
    task_foods: int          # bit mask of the task's vegetables
    init: np.ndarray         # [items] initial cell of each item
    item_code: np.ndarray    # [items] map code of each item
    movable: np.ndarray      # [items]
    knife_index: np.ndarray  # [cells] which knife stands there, or -1
    codes: np.ndarray        # [cells] the initial map
    delta: np.ndarray        # [4] cell offset of right, down, left, up
    xy: np.ndarray           # [cells, 2]
    norm: np.ndarray         # [cells, 2] observation coordinates
    sees: np.ndarray         # [cells, cells] an agent at c sees c2
    adjacent: np.ndarray     # [cells, cells]
    astar_order: np.ndarray  # [4] the search's expansion order
    macro_kind: np.ndarray   # [macros]
    macro_item: np.ndarray   # [macros] the item (or direction) a macro-action is about
    counters: np.ndarray     # [k] Go-Counter's counter sequence
    detours: np.ndarray      # [d, 5] macro (-1 any), target (-1 any), at, blocked, move
    in_task: np.ndarray      # [3] the vegetable is part of the task
    one_hot: np.ndarray      # [tasks]


class World(NamedTuple):
    map: np.ndarray           # [B, cells] true map codes
    pos: np.ndarray           # [B, items]
    chops: np.ndarray         # [B, 3]
    contents: np.ndarray      # [B, plates, 3] vegetables in each plate, in order
    n_contents: np.ndarray    # [B, plates]
    on_knife: np.ndarray      # [B, knives] item on each board, or -1
    hold: np.ndarray          # [B, agents] held item, or -1
    delivered: np.ndarray     # [B]
    macro: np.ndarray         # [B, agents]
    chop_count: np.ndarray    # [B, agents]
    chop_hits: np.ndarray     # [B, agents]
    action: np.ndarray        # [B, agents] chosen (primitive or macro) action
    belief: np.ndarray        # [B, agents, items] believed cell of each item
    belief_chops: np.ndarray  # [B, agents, 3]
    painted: np.ndarray       # [B, agents] believed grid: cells with an item
    agents: np.ndarray        # [B, agents] believed grid: cells with an agent
    heap: np.ndarray          # [cells + 1, 4] search scratch (key, cell, g, first action)
    moved: np.ndarray         # [agents] scratch of one tick's passes
    tick_actions: np.ndarray  # [agents] scratch: this tick's primitive actions
    before: np.ndarray        # [agents] scratch: agent cells before the tick


def params_from(domain: Overcooked, horizon: int) -> Params:
    d = domain
    if d.H * d.W > MAX_CELLS:
        raise ValueError(f"the Overcooked kernel handles maps of at most {MAX_CELLS} cells, got {d.H}x{d.W}")
    knife_index = np.full(d.H * d.W, -1, np.int64)
    for cell, k in d.knife_at.items():
        knife_index[cell] = k
    detours = np.array([[t["macro"], t["target"], t["at"], t["blocked"], t["move"]] for t in d.detours], np.int64)
    return Params(
        n_cells=d.H * d.W, n_agents=d.n_agents, n_items=d.n_items, P0=d.P0, K0=d.K0, A0=d.A0,
        chops_needed=d.chops_needed, primitive=d.primitive, r_step=d.r_step, r_chop=d.r_chop,
        r_correct=d.r_correct, r_wrong=d.r_wrong, gamma=d.gamma, horizon=horizon, base_free=d.base_free,
        task_foods=sum(1 << f for f, v in enumerate(VEGETABLES) if v in d.task_foods),
        init=np.array(d.init, np.int64), item_code=np.array(d.item_code, np.int64),
        movable=np.array([j in d.movable for j in range(d.n_items)], np.bool_), knife_index=knife_index,
        codes=np.array(d.layout.codes, np.int64), delta=np.array(d.delta, np.int64),
        xy=np.array(d.xy, np.int64), norm=np.array(d.norm, np.float64), sees=np.array(d.view, np.bool_),
        adjacent=np.array(d.adjacent, np.bool_), astar_order=np.array(ASTAR_ORDER, np.int64),
        macro_kind=np.array([k for k, _ in d.macro_kinds], np.int64),
        macro_item=np.array([j for _, j in d.macro_kinds], np.int64),
        counters=np.array(d.counter_sequence, np.int64).reshape(-1),
        detours=detours.reshape(-1, 5), in_task=np.array([v in d.task_foods for v in VEGETABLES], np.bool_),
        one_hot=np.array(d.one_hot, np.float64),
    )


def new_world(num_envs: int, params: Params) -> World:
    b, n, cells = num_envs, params.n_agents, params.n_cells
    plates, knives = params.K0 - params.P0, params.A0 - 1 - params.K0
    i64 = np.int64
    return World(
        map=np.zeros((b, cells), i64), pos=np.zeros((b, params.n_items), i64), chops=np.zeros((b, 3), i64),
        contents=np.zeros((b, plates, 3), i64), n_contents=np.zeros((b, plates), i64),
        on_knife=np.zeros((b, knives), i64), hold=np.zeros((b, n), i64), delivered=np.zeros(b, np.bool_),
        macro=np.zeros((b, n), i64), chop_count=np.zeros((b, n), i64), chop_hits=np.zeros((b, n), i64),
        action=np.zeros((b, n), i64), belief=np.zeros((b, n, params.n_items), i64),
        belief_chops=np.zeros((b, n, 3), i64), painted=np.zeros((b, n), i64), agents=np.zeros((b, n), i64),
        heap=np.zeros((cells + 1, 4), i64), moved=np.zeros(n, np.bool_), tick_actions=np.zeros(n, i64),
        before=np.zeros(n, i64),
    )


# -- items ----------------------------------------------------------------------------------


@helper
def _food_of(code: int) -> int:
    """The vegetable index (observation order) of a map code, or -1."""
    if code == TOMATO:
        return 0
    if code == LETTUCE:
        return 1
    if code == ONION:
        return 2
    return -1


@helper
def _chopped(p: Params, w: World, b: int, f: int) -> bool:
    return w.chops[b, f] >= p.chops_needed


@helper
def _find(w: World, b: int, first: int, last: int, cell: int) -> int:
    for j in range(first, last):
        if w.pos[b, j] == cell:
            return j
    return -1


@helper
def _move_item(p: Params, w: World, b: int, j: int, cell: int) -> None:
    w.pos[b, j] = cell
    if p.P0 <= j < p.K0:
        plate = j - p.P0
        for k in range(w.n_contents[b, plate]):
            w.pos[b, w.contents[b, plate, k]] = cell


@helper
def _move_agent(p: Params, w: World, b: int, i: int, cell: int) -> None:
    w.pos[b, p.A0 + i] = cell
    h = w.hold[b, i]
    if h >= 0:
        _move_item(p, w, b, h, cell)


@helper
def _pick(p: Params, w: World, b: int, i: int, j: int) -> None:
    w.hold[b, i] = j
    _move_item(p, w, b, j, w.pos[b, p.A0 + i])


@helper
def _put(p: Params, w: World, b: int, i: int, cell: int) -> int:
    j = w.hold[b, i]
    _move_item(p, w, b, j, cell)
    w.hold[b, i] = -1
    return j


@helper
def _add_to_plate(p: Params, w: World, b: int, plate_item: int, f: int) -> None:
    plate = plate_item - p.P0
    w.contents[b, plate, w.n_contents[b, plate]] = f
    w.n_contents[b, plate] += 1


@helper
def _refresh(p: Params, w: World, b: int, j: int) -> None:
    """Put an item back at its initial cell (a vegetable also unchopped)."""
    c = p.init[j]
    w.pos[b, j] = c
    w.map[b, c] = p.item_code[j]
    if j < 3:
        w.chops[b, j] = 0


# -- one primitive tick (the reference's step) ----------------------------------------------


@helper
def _interact(p: Params, w: World, b: int, i: int, t: int, code: int) -> float:
    h = w.hold[b, i]
    P0, K0 = p.P0, p.K0
    if h < 0:
        food = _food_of(code)
        if food >= 0:
            _pick(p, w, b, i, food)
            w.map[b, t] = COUNTER
        elif code == PLATE:
            _pick(p, w, b, i, _find(w, b, P0, K0, t))
            w.map[b, t] = COUNTER
        elif code == KNIFE:
            k = p.knife_index[t]
            j = w.on_knife[b, k]
            if j >= 3 or (0 <= j and _chopped(p, w, b, j)):
                w.on_knife[b, k] = -1
                _pick(p, w, b, i, j)
            elif j >= 0:
                w.chops[b, j] += 1
                w.chop_hits[b, i] += 1
                if w.chops[b, j] == p.chops_needed and p.in_task[j]:
                    return p.r_chop
        return 0.0
    if code == COUNTER:
        w.map[b, t] = p.item_code[h]
        _put(p, w, b, i, t)
    elif code == PLATE:
        if h < 3 and _chopped(p, w, b, h):
            plate = _find(w, b, P0, K0, t)
            _put(p, w, b, i, t)
            _add_to_plate(p, w, b, plate, h)
    elif code == KNIFE:
        k = p.knife_index[t]
        j = w.on_knife[b, k]
        if j < 0:
            _put(p, w, b, i, t)
            w.on_knife[b, k] = h
        elif j < 3 and P0 <= h < K0:
            if _chopped(p, w, b, j):
                w.on_knife[b, k] = -1
                _add_to_plate(p, w, b, h, j)
                w.pos[b, j] = w.pos[b, h]
        elif P0 <= j < K0 and h < 3:
            if _chopped(p, w, b, h):
                w.on_knife[b, k] = -1
                _pick(p, w, b, i, j)
                _add_to_plate(p, w, b, j, h)
                w.pos[b, h] = w.pos[b, j]
    elif code == DELIVERY:
        _put(p, w, b, i, t)
        if P0 <= h < K0:
            plate = h - P0
            foods = 0
            for k in range(w.n_contents[b, plate]):
                foods |= 1 << w.contents[b, plate, k]
            if w.n_contents[b, plate] > 0 and foods == p.task_foods:
                w.delivered[b] = True
                return p.r_correct
            n_foods = w.n_contents[b, plate]
            w.n_contents[b, plate] = 0
            _refresh(p, w, b, h)
            for k in range(n_foods):
                _refresh(p, w, b, w.contents[b, plate, k])
        else:
            _refresh(p, w, b, h)
        return p.r_wrong
    else:
        f = _food_of(code)
        if f >= 0 and P0 <= h < K0 and w.pos[b, f] == t and _chopped(p, w, b, f):
            _add_to_plate(p, w, b, h, f)
            w.pos[b, f] = w.pos[b, h]
            w.map[b, t] = COUNTER
    return 0.0


@helper
def _step(p: Params, w: World, b: int, actions: np.ndarray) -> tuple[float, bool]:
    reward = p.r_step
    n = p.n_agents
    moved = w.moved
    moved[:] = False
    while True:
        everyone = True
        for i in range(n):
            everyone = everyone and moved[i]
        if everyone:
            break
        for i in range(n):
            if moved[i]:
                continue
            moved[i] = True
            a = actions[i]
            if a >= 4:
                continue
            here = w.pos[b, p.A0 + i]
            t = here + p.delta[a]
            code = w.map[b, t]
            if code == AGENT:
                j = _find(w, b, p.A0, p.A0 + n, t) - p.A0
                if not moved[j]:
                    moved[i] = False
                    c = actions[j]
                    if c < 4 and t + p.delta[c] == here:
                        _move_agent(p, w, b, j, here)
                        _move_agent(p, w, b, i, t)
                        moved[i] = True
                        moved[j] = True
            elif code == SPACE:
                w.map[b, here] = SPACE
                _move_agent(p, w, b, i, t)
                w.map[b, t] = AGENT
            else:
                reward += _interact(p, w, b, i, t, code)
    return reward, w.delivered[b]


# -- beliefs and navigation -------------------------------------------------------------------


@helper
def _update_beliefs(p: Params, w: World, b: int) -> None:
    """One tick of every agent's memory, and its believed grid's bit masks."""
    for a in range(p.n_agents):
        me = w.pos[b, p.A0 + a]
        for j in range(p.n_items):
            if not p.movable[j]:
                continue
            c = w.pos[b, j]
            if p.sees[me, c]:
                w.belief[b, a, j] = c
            elif p.sees[me, w.belief[b, a, j]]:
                w.belief[b, a, j] = p.init[j]
        painted = 0
        agents = 0
        for j in range(p.n_items):
            painted |= 1 << w.belief[b, a, j]
            if j >= p.A0:
                agents |= 1 << w.belief[b, a, j]
        w.painted[b, a] = painted
        w.agents[b, a] = agents
        for f in range(3):
            if p.sees[me, w.pos[b, f]]:
                w.belief_chops[b, a, f] = w.chops[b, f]


@helper
def _copy_node(heap: np.ndarray, src: int, dst: int) -> None:
    for k in range(4):
        heap[dst, k] = heap[src, k]


@helper
def _sift_towards_root(heap: np.ndarray, pos: int, key: int, cell: int, g: int, first: int) -> None:
    """Place a node at ``pos`` or above, moving parents with a key >= its own down."""
    while pos > 0:
        parent = (pos - 1) >> 1
        if not key <= heap[parent, 0]:
            break
        _copy_node(heap, parent, pos)
        pos = parent
    heap[pos, 0] = key
    heap[pos, 1] = cell
    heap[pos, 2] = g
    heap[pos, 3] = first


@helper
def _navigate(p: Params, w: World, start: int, tgt: int, painted: int, agents: int) -> int:
    """First primitive action of the reference's best-first search on the believed grid."""
    passable = (p.base_free & ~painted) | agents
    heap = w.heap
    tx, ty = p.xy[tgt, 0], p.xy[tgt, 1]
    sx, sy = p.xy[start, 0], p.xy[start, 1]
    size = 1
    heap[0, 0] = (abs(sx - tx) + abs(sy - ty)) * 2
    heap[0, 1] = start
    heap[0, 2] = 0
    heap[0, 3] = -1
    visited = 1 << start
    action = STAY
    while size > 0 and action == STAY:
        # pop (heapq's order: sift the hole down to a leaf, then the last node up)
        cell, g, first = heap[0, 1], heap[0, 2], heap[0, 3]
        size -= 1
        if size > 0:
            lk, lc, lg, lf = heap[size, 0], heap[size, 1], heap[size, 2], heap[size, 3]
            pos = 0
            child = 1
            while child < size:
                right = child + 1
                if right < size and not heap[child, 0] <= heap[right, 0]:
                    child = right
                _copy_node(heap, child, pos)
                pos = child
                child = 2 * pos + 1
            _sift_towards_root(heap, pos, lk, lc, lg, lf)
        for s in range(4):
            a = p.astar_order[s]
            c = cell + p.delta[a]
            if visited >> c & 1:
                continue
            init_action = a if first < 0 else first
            if passable >> c & 1:
                f = g + 1 + abs(p.xy[c, 0] - tx) + abs(p.xy[c, 1] - ty)
                _sift_towards_root(heap, size, f * 2 + (agents >> c & 1), c, g + 1, init_action)
                size += 1
                visited |= 1 << c
            if c == tgt:
                action = init_action
                break
    return action


@helper
def _counter_target(p: Params, painted: int) -> int:
    for k in range(p.counters.shape[0]):
        c = p.counters[k]
        if not painted >> c & 1:
            return c
    return -1


# -- macro-actions (the reference's compute phase and post-tick checks) -----------------------


@helper
def _end(p: Params, w: World, status: np.ndarray, b: int, i: int, result: int) -> None:
    status[b, i] = result
    if p.macro_kind[w.macro[b, i]] == M_CHOP:
        w.chop_count[b, i] = 0


@helper
def _compute(p: Params, w: World, status: np.ndarray, b: int, i: int) -> int:
    m = w.macro[b, i]
    kind, j = p.macro_kind[m], p.macro_item[m]
    me = w.pos[b, p.A0 + i]
    if kind == M_STAY:
        _end(p, w, status, b, i, SUCCEEDED)
        return STAY
    if kind == M_CHOP:
        for d in range(4):
            c = me + p.delta[d]
            if w.map[b, c] == KNIFE:
                f = w.on_knife[b, p.knife_index[c]]
                if 0 <= f < 3 and not _chopped(p, w, b, f):
                    w.chop_count[b, i] += 1
                    if w.chop_count[b, i] >= p.chops_needed:
                        _end(p, w, status, b, i, FAILED if w.hold[b, i] >= 0 else SUCCEEDED)
                    return d
        _end(p, w, status, b, i, SUCCEEDED if w.chop_hits[b, i] else FAILED)
        return STAY
    painted, agents = w.painted[b, i], w.agents[b, i]
    if kind == M_MOVE:
        _end(p, w, status, b, i, SUCCEEDED)
        c = me + p.delta[j]
        if p.base_free >> c & 1 and not painted >> c & 1:
            return j
        status[b, i] = FAILED
        return STAY
    if kind == M_COUNTER:
        tgt = _counter_target(p, painted)
        if tgt < 0:
            _end(p, w, status, b, i, FAILED)
            return STAY
        action = _navigate(p, w, me, tgt, painted, agents)
        if p.adjacent[me, tgt]:
            _end(p, w, status, b, i, SUCCEEDED)
        return action
    # Get-X, Get-Plate, Go-Cut-Board, Deliver: head for the believed cell of item j.
    tgt = w.belief[b, i, j]
    in_view = p.sees[me, tgt]
    is_food = j < 3
    if kind == M_GET and is_food and in_view and _find(w, b, p.P0, p.K0, tgt) >= 0:
        _end(p, w, status, b, i, FAILED)  # the vegetable is already in a plate
        return STAY
    for k in range(p.detours.shape[0]):
        macro, target, at, blocked = p.detours[k, 0], p.detours[k, 1], p.detours[k, 2], p.detours[k, 3]
        if (macro < 0 or macro == m) and (target < 0 or target == tgt) and me == at and agents >> blocked & 1:
            return p.detours[k, 4]
    if agents >> tgt & 1 and in_view:
        _end(p, w, status, b, i, SUCCEEDED if tgt == me else FAILED)  # held by itself / by a teammate
        return STAY
    action = _navigate(p, w, me, tgt, painted, agents)
    if action == STAY:
        _end(p, w, status, b, i, FAILED)  # no path
    if p.adjacent[me, tgt]:
        _end(p, w, status, b, i, SUCCEEDED)
        h = w.hold[b, i]
        if kind == M_GET and not is_food and 0 <= h < 3:
            if _chopped(p, w, b, h):
                status[b, i] = RUNNING  # put it into the plate, then pick the plate up
            else:
                action = STAY
                status[b, i] = FAILED
        if kind == M_KNIFE and h < 0:
            action = STAY
        if kind == M_GET and is_food and p.knife_index[tgt] >= 0:
            f = w.on_knife[b, p.knife_index[tgt]]
            if 0 <= f < 3 and not _chopped(p, w, b, f):
                action = STAY
        if kind == M_GET and tgt != w.pos[b, j]:
            action = STAY
            status[b, i] = FAILED
    return action


@helper
def _check_done(p: Params, w: World, status: np.ndarray, b: int, i: int) -> None:
    """Post-tick terminations of a still-running macro-action (after the beliefs were updated)."""
    m = w.macro[b, i]
    kind, j = p.macro_kind[m], p.macro_item[m]
    me = w.pos[b, p.A0 + i]
    empty = w.hold[b, i] < 0
    if kind == M_KNIFE and empty:
        if p.adjacent[me, w.belief[b, i, j]]:
            _end(p, w, status, b, i, SUCCEEDED)
    elif kind == M_GET and j < 3:
        tgt = w.belief[b, i, j]
        if p.adjacent[me, tgt] and p.knife_index[tgt] >= 0 and w.pos[b, j] == tgt and not _chopped(p, w, b, j):
            _end(p, w, status, b, i, SUCCEEDED)
    elif kind == M_DELIVER and empty:
        if p.adjacent[me, w.belief[b, i, j]]:
            _end(p, w, status, b, i, SUCCEEDED)
    elif kind == M_COUNTER and empty:
        tgt = _counter_target(p, w.painted[b, i])
        if tgt < 0:
            _end(p, w, status, b, i, FAILED)
        elif p.adjacent[me, tgt]:
            _end(p, w, status, b, i, SUCCEEDED)
    if kind == M_GET and status[b, i] == RUNNING and w.belief[b, i, j] != w.pos[b, j]:
        _end(p, w, status, b, i, FAILED)  # the target is not where it was believed to be


# -- the domain hooks, per environment ---------------------------------------------------------


@helper
def _reset_world(p: Params, w: World, b: int) -> None:
    for c in range(p.n_cells):
        w.map[b, c] = p.codes[c]
    for j in range(p.n_items):
        w.pos[b, j] = p.init[j]
    w.chops[b, :] = 0
    w.n_contents[b, :] = 0
    w.on_knife[b, :] = -1
    w.delivered[b] = False
    for i in range(p.n_agents):
        w.hold[b, i] = -1
        w.macro[b, i] = 0
        w.chop_count[b, i] = 0
        w.chop_hits[b, i] = 0
        w.action[b, i] = STAY
        for j in range(p.n_items):
            w.belief[b, i, j] = p.init[j]
        w.belief_chops[b, i, :] = 0
    _update_beliefs(p, w, b)


@helper
def _start(p: Params, w: World, b: int, i: int, action: int) -> None:
    w.action[b, i] = action
    if not p.primitive:
        w.macro[b, i] = action
        w.chop_count[b, i] = 0
        w.chop_hits[b, i] = 0


@helper
def _tick(p: Params, w: World, status: np.ndarray, b: int) -> tuple[float, bool]:
    n = p.n_agents
    if p.primitive:
        reward, done = _step(p, w, b, w.action[b])
        _update_beliefs(p, w, b)
        for i in range(n):
            status[b, i] = SUCCEEDED
        return reward, done
    for i in range(n):
        w.before[i] = w.pos[b, p.A0 + i]
    for i in range(n):
        w.tick_actions[i] = _compute(p, w, status, b, i)
    reward, done = _step(p, w, b, w.tick_actions)
    _update_beliefs(p, w, b)
    for i in range(n):
        if status[b, i] == RUNNING:
            _check_done(p, w, status, b, i)
        elif p.macro_kind[w.macro[b, i]] == M_MOVE and w.pos[b, p.A0 + i] == w.before[i]:
            status[b, i] = FAILED  # blocked
    return reward, done


@helper
def _write_vector(p: Params, w: World, b: int, cells: np.ndarray, chops: np.ndarray, viewer: int, out: np.ndarray) -> None:
    """Item coordinates (and vegetables' chop progress) visible from ``viewer`` (-1: everything), then the task."""
    q = 0
    for j in range(p.n_items):
        c = cells[j]
        visible = viewer < 0 or p.sees[viewer, c]
        out[q] = p.norm[c, 0] if visible else 0.0
        out[q + 1] = p.norm[c, 1] if visible else 0.0
        q += 2
        if j < 3:
            out[q] = chops[j] / p.chops_needed if visible else 0.0
            q += 1
    for k in range(p.one_hot.shape[0]):
        out[q + k] = p.one_hot[k]


@helper
def _observe(p: Params, w: World, b: int, i: int, out: np.ndarray) -> None:
    if p.primitive:
        _write_vector(p, w, b, w.belief[b, i], w.belief_chops[b, i], -1, out)
    else:
        _write_vector(p, w, b, w.pos[b], w.chops[b], w.pos[b, p.A0 + i], out)


@helper
def _write_state(p: Params, w: World, status: np.ndarray, b: int, out: np.ndarray) -> None:
    _write_vector(p, w, b, w.pos[b], w.chops[b], -1, out)


engine.register(Params, engine.Hooks(
    reset_world=_reset_world, start=_start, tick=_tick, observe=_observe, write_state=_write_state,
))
reset = engine.reset
step = engine.step
