"""Overcooked-A/B (thesis Ch. 5; reference ``WeihaoTan/gym-macro-overcooked``).

Three agents in a 7 x 7 kitchen prepare a salad: fetch the vegetables, put
them on a cutting board, chop each three times, gather them in one plate and
bring the plate to the delivery star.  One class serves both maps and both
versions; the map, the task, the rewards, the view and the navigation quirks
come from the scenario file.

Coordinates follow the reference: a cell is ``(x, y)`` with ``x`` the row
(0 = top) and ``y`` the column (0 = left).  Items are listed in the reference's
``itemList`` order — tomato, lettuce, onion, plates, knives (cutting boards),
delivery, agents — each group in map scan order (row by row), which also fixes
``agent_0`` … ``agent_2``.

Primitive actions: 0 right (y + 1), 1 down (x + 1), 2 left, 3 up, 4 stay.  One
tick resolves the agents in passes, in index order, on the true map: a move
into free floor happens at once (so a follower may enter a cell vacated this
tick); a move into an agent that has not acted yet is retried after it, except
that two agents moving into each other swap; a move into an agent that has
acted is blocked; a move into anything else is an interaction (pick up, put
down, chop once, merge into a plate, deliver).  A correct dish gives the
``correct_dish`` reward and ends the episode; a wrong delivery (wrong dish,
empty plate or bare vegetable) gives ``wrong_delivery`` and puts the delivered
items back at their initial cells, unchopped.  The chop that completes a
vegetable of the task earns ``chop``; every tick costs ``step``.  Dishes are
compared with the task as sets of vegetables (the reference compares names
built in a fixed order, which is the same for its task list).

Observation (both versions): per item ``x / rows, y / cols`` (vegetables add
``chops / chops_needed``), in the order above, then the one-hot task — 32
values for 3 agents.  A held item reports its holder's cell, a vegetable in a
plate the plate's cell, an item on a board the board's cell.  Each agent sees
the (2r + 1) x (2r + 1) square around it (r = ``view_radius``; 0 means
everything).

* Every agent keeps a *belief* (the reference's memory observation): what it
  sees is updated; an unseen item keeps its believed cell, unless that cell is
  now in view (the item is visibly gone), when the belief falls back to the
  item's initial cell.  The believed grid built from it (``pomap``: static
  counters, then the items painted at their believed cells in list order, then
  the agent itself) drives all navigation and target look-ups.
* The macro version's policy-facing observation is the reference's macro
  observation: items outside the view read zeros.  The primitive version's is
  the belief.  ``state()`` is the same vector with true values.

Macro-actions, in the reference's index order — map A (14): Stay, Get-Tomato,
Get-Lettuce, Get-Onion, Get-Plate-1, Get-Plate-2, Go-Cut-Board-1,
Go-Cut-Board-2, Deliver, Chop, Right, Down, Left, Up; map B (15) inserts
Go-Counter at index 10.  Each takes at least one tick, and one tick per step;
termination follows the reference code (compute-phase rules before the tick,
post-tick checks after it), navigation is the reference's best-first search
on the believed grid (same expansion order and the same heap tie-breaking, so
the same paths), re-planned every tick.

Statuses: a macro-action ends SUCCEEDED when it does what it is for (arrived,
picked up, placed, chopped, delivered, moved, stayed); FAILED when it cannot
proceed: no path, the target is gone, moved out of reach, inside a plate or
held by a teammate, nothing to chop (Chop that never landed a chop) or chops
that cannot land because the agent holds something, a move macro into a cell
that is not believed free or that was blocked, Go-Counter with no empty
counter, Get-Plate while holding an unchopped vegetable.

Defects of the reference NOT reproduced (on purpose):

* It silently builds 2 agents when 3 are asked for; here the agents are those
  of the map (3 on both maps).
* Go-Counter's post-tick check never fires (a typo in the action name); here
  an empty-handed Go-Counter ends when adjacent to its target counter (the
  first believed-empty counter of ``counter_sequence``), or at once when no
  counter is believed empty.
* The chop counter is not reset when Chop ends early; here it restarts at
  every Chop.
* The primitive memory observation divides an unseen vegetable's chop progress
  by 3 every tick; here the last-seen value is carried.

Documented deviations from the thesis that ARE kept (code-faithful):

* Chop while holding something is not rejected: its "chops" do nothing for up
  to three ticks; Get-X while holding something else is not rejected early.
* Chopping a vegetable someone already partly chopped ends with one extra
  "stay" tick; Go-Cut-Board with empty hands stops next to the board.
* Blocked paths do not end a macro-action: the search walks through agents'
  cells, so a blocked agent keeps trying; the "lower priority in a collision"
  and "teammate already at the board" terminations are never triggered.
* Move macro-actions only enter cells believed free (never interact); the
  primitive moves interact.
* Empty-handed Go-Counter only walks to the counter (it never picks up).
* The macro observation zero-masks unseen items (the thesis says it equals the
  primitive observation).
* Two hard-coded detours of the reference (7 x 7 coordinates) are kept, as
  data in the scenario file (``navigation.detours``).
* Get-X and Get-Plate end as soon as the believed target differs from the
  item's true cell (the reference consults the true state there).

The dynamics are deterministic (fixed starts, no noise, deterministic
search), so the seed of ``reset`` changes nothing, as in the reference.

Checked against a transcription of the reference (with the four fixes above
applied to it): identical world states, rewards, terminations and
observations, tick for tick, over random and scripted episodes on both maps
and both versions.

``scripted_policy`` is a hand-written team plan (see :class:`ScriptedPolicy`)
for both versions; on the primitive version it runs the same macro-action plan
through emulated macro-actions, so both versions play the same episode
(A: 35 ticks, return 226.5; B: 51 ticks, return 224.9).
"""

from __future__ import annotations

import numpy as np

from twin.core import FAILED, RUNNING, SUCCEEDED, Domain
from twin.scenario import Scenario, ScenarioFileError

VERSION = 1
OPTIONS = {"primitive": bool}

# Map codes of the reference (ITEMIDX).
SPACE, COUNTER, AGENT, TOMATO, LETTUCE, PLATE, KNIFE, DELIVERY, ONION = range(9)
VEGETABLES = ("tomato", "lettuce", "onion")  # observation order
VEGETABLE_CODES = (TOMATO, LETTUCE, ONION)
KINDS = ("counter", "floor", "agent", "tomato", "lettuce", "onion", "plate", "knife", "delivery")
KIND_CODES = {
    "counter": COUNTER, "floor": SPACE, "agent": AGENT, "tomato": TOMATO, "lettuce": LETTUCE,
    "onion": ONION, "plate": PLATE, "knife": KNIFE, "delivery": DELIVERY,
}

RIGHT, DOWN, LEFT, UP, STAY = range(5)
DIRECTIONS = ((0, 1), (1, 0), (0, -1), (-1, 0))  # right, down, left, up
DIRECTION_NAMES = ("right", "down", "left", "up")
PRIMITIVE_ACTIONS = ("Right", "Down", "Left", "Up", "Stay")
ASTAR_ORDER = (RIGHT, LEFT, DOWN, UP)  # the reference search expands y+1, y-1, x+1, x-1

# Macro-action kinds.
M_STAY, M_GET, M_KNIFE, M_DELIVER, M_CHOP, M_COUNTER, M_MOVE = range(7)

_NAV_CACHE_LIMIT = 100_000
_NAV_CACHES: dict[tuple[int, int], dict] = {}  # per grid shape: (passable, agents, start, target) -> action


def _sift_towards_root(heap: list, pos: int, node: tuple) -> None:
    """Place ``node`` at ``pos`` or above, moving parents with a key >= its own down."""
    key = node[0]
    while pos > 0:
        parent_pos = (pos - 1) >> 1
        parent = heap[parent_pos]
        if not key <= parent[0]:
            break
        heap[pos] = parent
        pos = parent_pos
    heap[pos] = node


def _heap_push(heap: list, node: tuple) -> None:
    """heapq.heappush with the reference's node order (``a < b`` iff ``key_a <= key_b``)."""
    heap.append(node)
    _sift_towards_root(heap, len(heap) - 1, node)


def _heap_pop(heap: list) -> tuple:
    """heapq.heappop with the same order (sift-up to a leaf, then sift-down)."""
    last = heap.pop()
    if not heap:
        return last
    top = heap[0]
    end = len(heap)
    pos = 0
    child = 1
    while child < end:
        right = child + 1
        if right < end and not heap[child][0] <= heap[right][0]:
            child = right
        heap[pos] = heap[child]
        pos = child
        child = 2 * pos + 1
    _sift_towards_root(heap, pos, last)
    return top


class Layout:
    """The static kitchen: grid, stations, item starts (from the scenario file)."""

    def __init__(self, kinds: list[list[str]]) -> None:
        self.rows = len(kinds)
        self.cols = len(kinds[0])
        self.kinds = kinds
        cells = [(x, y) for x in range(self.rows) for y in range(self.cols)]
        cell = lambda x, y: x * self.cols + y  # noqa: E731
        self.vegetables = {v: [cell(x, y) for x, y in cells if kinds[x][y] == v] for v in VEGETABLES}
        self.plates = [cell(x, y) for x, y in cells if kinds[x][y] == "plate"]
        self.knives = [cell(x, y) for x, y in cells if kinds[x][y] == "knife"]
        self.deliveries = [cell(x, y) for x, y in cells if kinds[x][y] == "delivery"]
        self.agents = [cell(x, y) for x, y in cells if kinds[x][y] == "agent"]
        self.codes = [KIND_CODES[kinds[x][y]] for x, y in cells]


class Overcooked(Domain):
    """Three cooks on a 7 x 7 grid chop vegetables and deliver a salad (macro or primitive actions)."""

    obs_bounds = (0.0, 1.0)
    state_bounds = (0.0, 1.0)

    def __init__(self, layout: Layout, tasks: list[frozenset], task: int, chops_needed: int,
                 rewards: dict[str, float], view_radius: int, counter_sequence: list[int],
                 detours: list[dict], primitive: bool, horizon: int, gamma: float) -> None:
        super().__init__()
        self.layout = layout
        self.primitive = primitive
        self.horizon = horizon
        self.gamma = gamma
        self.task_foods = tasks[task]
        self.one_hot = [1.0 if k == task else 0.0 for k in range(len(tasks))]
        self.chops_needed = chops_needed
        self.r_step = rewards["step"]
        self.r_chop = rewards["chop"]
        self.r_correct = rewards["correct_dish"]
        self.r_wrong = rewards["wrong_delivery"]
        self.view_radius = view_radius
        self.counter_sequence = list(counter_sequence)
        self.detours = detours

        H, W = layout.rows, layout.cols
        self.H, self.W = H, W
        n_cells = H * W
        # Items in the reference's itemList order.
        self.init = [layout.vegetables[v][0] for v in VEGETABLES] + layout.plates + layout.knives \
            + layout.deliveries + layout.agents
        self.n_food = 3
        self.P0 = 3
        self.K0 = self.P0 + len(layout.plates)
        self.D0 = self.K0 + len(layout.knives)
        self.A0 = self.D0 + 1
        self.n_items = len(self.init)
        self.n_agents = len(layout.agents)
        self.item_code = list(VEGETABLE_CODES) + [PLATE] * len(layout.plates) + [KNIFE] * len(layout.knives) \
            + [DELIVERY] + [AGENT] * self.n_agents
        self.movable = [j for j in range(self.n_items) if not self.K0 <= j < self.A0]
        self.knife_at = {c: k for k, c in enumerate(layout.knives)}
        self.delivery_cell = layout.deliveries[0]

        self.agents = tuple(f"agent_{i}" for i in range(self.n_agents))
        macro_names = ["Stay", "Get-Tomato", "Get-Lettuce", "Get-Onion"]
        kinds: list[tuple[int, int]] = [(M_STAY, -1), (M_GET, 0), (M_GET, 1), (M_GET, 2)]
        for p in range(len(layout.plates)):
            macro_names.append(f"Get-Plate-{p + 1}")
            kinds.append((M_GET, self.P0 + p))
        for k in range(len(layout.knives)):
            macro_names.append(f"Go-Cut-Board-{k + 1}")
            kinds.append((M_KNIFE, self.K0 + k))
        macro_names += ["Deliver", "Chop"]
        kinds += [(M_DELIVER, self.D0), (M_CHOP, -1)]
        if self.counter_sequence:
            macro_names.append("Go-Counter")
            kinds.append((M_COUNTER, -1))
        for d, name in enumerate(DIRECTION_NAMES):
            macro_names.append(name.capitalize())
            kinds.append((M_MOVE, d))
        self.macro_names = tuple(macro_names)
        self.macro_kinds = tuple(kinds)
        names = PRIMITIVE_ACTIONS if primitive else self.macro_names
        self.action_names = (names,) * self.n_agents
        self.obs_size = 3 * 3 + 2 * (self.n_items - 3) + len(tasks)
        self.obs_sizes = (self.obs_size,) * self.n_agents
        self.state_size = self.obs_size

        # Static geometry.
        self.delta = [dx * W + dy for dx, dy in DIRECTIONS]
        self.xy = [(c // W, c % W) for c in range(n_cells)]
        self.norm = [(c // W / H, c % W / W) for c in range(n_cells)]
        # view[c][c2]: an agent at c sees cell c2 (the (2r + 1)^2 square; r = 0: everything).
        self.view = [[view_radius == 0 or (abs(x2 - x) <= view_radius and abs(y2 - y) <= view_radius)
                      for x2, y2 in self.xy] for x, y in self.xy]
        self.base_free = 0  # believed-grid floor (the reference's static pomap: everything else is counter)
        for c, code in enumerate(layout.codes):
            if code in (SPACE, AGENT):
                self.base_free |= 1 << c
        self.everything = [True] * n_cells
        self.adjacent = [[abs(ax - bx) + abs(ay - by) == 1 for bx, by in self.xy] for ax, ay in self.xy]
        self.astar_steps = [(self.delta[a], a) for a in ASTAR_ORDER]
        self._nav_cache = _NAV_CACHES.setdefault((H, W), {})

    # -- world state --------------------------------------------------------------

    def reset(self) -> None:
        n = self.n_agents
        self.map = list(self.layout.codes)
        self.pos = list(self.init)
        self.chops = [0, 0, 0]
        self.contents: list[list[int]] = [[] for _ in range(self.K0 - self.P0)]  # foods in each plate
        self.on_knife = [-1] * (self.D0 - self.K0)
        self.on_delivery = -1
        self.hold = [-1] * n
        self.delivered = False
        self.macro = [0] * n
        self.chop_count = [0] * n
        self.chop_hits = [0] * n
        self.action = [STAY] * n
        self.belief = [list(self.pos) for _ in range(n)]
        self.belief_chops = [[0, 0, 0] for _ in range(n)]
        self.grid = [(0, 0)] * n  # per agent: bit masks (painted cells, agent cells) of its believed grid
        self._seen_pos: list[int] = []
        self._seen_chops: list[int] = []
        self._update_beliefs()
        self._ticks = 0
        self._state_tick = -1

    def start(self, agent: int, action: int) -> None:
        self.action[agent] = action
        if not self.primitive:
            self.macro[agent] = action
            self.chop_count[agent] = 0
            self.chop_hits[agent] = 0

    def _move_item(self, j: int, cell: int) -> None:
        self.pos[j] = cell
        if self.P0 <= j < self.K0:
            for f in self.contents[j - self.P0]:
                self.pos[f] = cell

    def _move_agent(self, i: int, cell: int) -> None:
        self.pos[self.A0 + i] = cell
        h = self.hold[i]
        if h >= 0:
            self._move_item(h, cell)

    def _pick(self, i: int, j: int) -> None:
        self.hold[i] = j
        self._move_item(j, self.pos[self.A0 + i])

    def _put(self, i: int, cell: int) -> int:
        j = self.hold[i]
        self._move_item(j, cell)
        self.hold[i] = -1
        return j

    def _find(self, first: int, last: int, cell: int) -> int:
        for j in range(first, last):
            if self.pos[j] == cell:
                return j
        return -1

    def _refresh(self, j: int) -> None:
        """Put an item back at its initial cell (a vegetable also unchopped)."""
        c = self.init[j]
        self.pos[j] = c
        self.map[c] = self.item_code[j]
        if j < 3:
            self.chops[j] = 0

    def is_chopped(self, f: int) -> bool:
        return self.chops[f] >= self.chops_needed

    # -- one primitive tick (the reference's step) ---------------------------------

    def _step(self, actions: list[int]) -> tuple[float, bool]:
        reward = self.r_step
        n = self.n_agents
        moved = [False] * n
        mp, pos, A0, delta = self.map, self.pos, self.A0, self.delta
        while not all(moved):
            for i in range(n):
                if moved[i]:
                    continue
                moved[i] = True
                a = actions[i]
                if a >= 4:
                    continue
                here = pos[A0 + i]
                t = here + delta[a]
                code = mp[t]
                if code == AGENT:
                    j = self._find(A0, A0 + n, t) - A0
                    if not moved[j]:
                        moved[i] = False
                        b = actions[j]
                        if b < 4 and t + delta[b] == here:
                            self._move_agent(j, here)
                            self._move_agent(i, t)
                            moved[i] = moved[j] = True
                elif code == SPACE:
                    mp[here] = SPACE
                    self._move_agent(i, t)
                    mp[t] = AGENT
                else:
                    reward += self._interact(i, t, code)
        return reward, self.delivered

    def _interact(self, i: int, t: int, code: int) -> float:
        mp = self.map
        h = self.hold[i]
        P0, K0 = self.P0, self.K0
        if h < 0:
            if code in VEGETABLE_CODES:
                self._pick(i, VEGETABLE_CODES.index(code))
                mp[t] = COUNTER
            elif code == PLATE:
                self._pick(i, self._find(P0, K0, t))
                mp[t] = COUNTER
            elif code == KNIFE:
                k = self.knife_at[t]
                j = self.on_knife[k]
                if j >= 3 or (0 <= j and self.is_chopped(j)):
                    self.on_knife[k] = -1
                    self._pick(i, j)
                elif j >= 0:
                    self.chops[j] += 1
                    self.chop_hits[i] += 1
                    if self.chops[j] == self.chops_needed and VEGETABLES[j] in self.task_foods:
                        return self.r_chop
            return 0.0
        if code == COUNTER:
            mp[t] = self.item_code[h]
            self._put(i, t)
        elif code == PLATE:
            if h < 3 and self.is_chopped(h):
                p = self._find(P0, K0, t)
                self._put(i, t)
                self.contents[p - P0].append(h)
        elif code == KNIFE:
            k = self.knife_at[t]
            j = self.on_knife[k]
            if j < 0:
                self._put(i, t)
                self.on_knife[k] = h
            elif j < 3 and P0 <= h < K0:
                if self.is_chopped(j):
                    self.on_knife[k] = -1
                    self.contents[h - P0].append(j)
                    self.pos[j] = self.pos[h]
            elif P0 <= j < K0 and h < 3:
                if self.is_chopped(h):
                    self.on_knife[k] = -1
                    self._pick(i, j)
                    self.contents[j - P0].append(h)
                    self.pos[h] = self.pos[j]
        elif code == DELIVERY:
            self._put(i, t)
            if P0 <= h < K0:
                foods = self.contents[h - P0]
                if foods and frozenset(VEGETABLES[f] for f in foods) == self.task_foods:
                    self.on_delivery = h
                    self.delivered = True
                    return self.r_correct
                self.contents[h - P0] = []
                self._refresh(h)
                for f in foods:
                    self._refresh(f)
            else:
                self._refresh(h)
            return self.r_wrong
        elif code in VEGETABLE_CODES:
            f = VEGETABLE_CODES.index(code)
            if P0 <= h < K0 and self.pos[f] == t and self.is_chopped(f):
                self.contents[h - P0].append(f)
                self.pos[f] = self.pos[h]
                mp[t] = COUNTER
        return 0.0

    # -- beliefs (the reference's memory observation and pomap) ------------------

    def _update_beliefs(self) -> None:
        """One tick of every agent's memory; also rebuilds the believed grids' bit masks.

        The update is idempotent for an item that did not move, seen by an agent that did not move, so
        only those pairs where something moved are recomputed.
        """
        pos, chops = self.pos, self.chops
        last = self._seen_pos
        if pos == last and chops == self._seen_chops:
            return
        movable = self.movable
        changed = [j for j in movable if pos[j] != last[j]] if last else movable
        self._seen_pos = list(pos)
        self._seen_chops = list(chops)
        init, view, A0 = self.init, self.view, self.A0
        for a in range(self.n_agents):
            me = pos[A0 + a]
            vis = view[me]
            bel = self.belief[a]
            for j in (movable if not last or last[A0 + a] != me else changed):
                c = pos[j]
                if vis[c]:
                    bel[j] = c
                elif vis[bel[j]]:
                    bel[j] = init[j]
            painted = 0
            for c in bel:
                painted |= 1 << c
            agents = 0
            for c in bel[A0:]:
                agents |= 1 << c
            self.grid[a] = (painted, agents)
            seen = self.belief_chops[a]
            for f in range(3):
                if vis[pos[f]]:
                    seen[f] = chops[f]

    def _navigate(self, start: int, tgt: int, painted: int, agents: int) -> int:
        """First primitive action of the reference's best-first search on the believed grid."""
        passable = (self.base_free & ~painted) | agents
        key = (passable, agents, start, tgt)
        cache = self._nav_cache
        action = cache.get(key)
        if action is not None:
            return action
        xy = self.xy
        tx, ty = xy[tgt]
        sx, sy = xy[start]
        heap = [((abs(sx - tx) + abs(sy - ty)) * 2, start, 0, -1)]
        visited = 1 << start
        action = STAY
        steps = self.astar_steps
        while heap and action == STAY:
            _, cell, g, first = _heap_pop(heap)
            for off, a in steps:
                c = cell + off
                if visited >> c & 1:
                    continue
                init_action = a if first < 0 else first
                if passable >> c & 1:
                    cx, cy = xy[c]
                    f = g + 1 + abs(cx - tx) + abs(cy - ty)
                    _heap_push(heap, (f * 2 + (agents >> c & 1), c, g + 1, init_action))
                    visited |= 1 << c
                if c == tgt:
                    action = init_action
                    break
        if len(cache) >= _NAV_CACHE_LIMIT:
            cache.clear()
        cache[key] = action
        return action

    def _counter_target(self, painted: int) -> int:
        for c in self.counter_sequence:
            if not painted >> c & 1:
                return c
        return -1

    # -- macro-actions (the reference's compute phase and post-tick checks) -------

    def _end(self, i: int, status: int) -> None:
        self.status[i] = status
        if self.macro_kinds[self.macro[i]][0] == M_CHOP:
            self.chop_count[i] = 0

    def _compute(self, i: int) -> int:
        kind, j = self.macro_kinds[self.macro[i]]
        me = self.pos[self.A0 + i]
        if kind == M_STAY:
            self._end(i, SUCCEEDED)
            return STAY
        if kind == M_CHOP:
            for d in range(4):
                c = me + self.delta[d]
                if self.map[c] == KNIFE:
                    f = self.on_knife[self.knife_at[c]]
                    if 0 <= f < 3 and not self.is_chopped(f):
                        self.chop_count[i] += 1
                        if self.chop_count[i] >= self.chops_needed:
                            self._end(i, FAILED if self.hold[i] >= 0 else SUCCEEDED)
                        return d
            self._end(i, SUCCEEDED if self.chop_hits[i] else FAILED)
            return STAY
        painted, agents = self.grid[i]
        if kind == M_MOVE:
            self._end(i, SUCCEEDED)
            c = me + self.delta[j]
            if self.base_free >> c & 1 and not painted >> c & 1:
                return j
            self.status[i] = FAILED
            return STAY
        if kind == M_COUNTER:
            tgt = self._counter_target(painted)
            if tgt < 0:
                self._end(i, FAILED)
                return STAY
            action = self._navigate(me, tgt, painted, agents)
            if self.adjacent[me][tgt]:
                self._end(i, SUCCEEDED)
            return action
        # Get-X, Get-Plate, Go-Cut-Board, Deliver: head for the believed cell of item j.
        tgt = self.belief[i][j]
        in_view = self.view[me][tgt]
        is_food = j < 3
        if kind == M_GET and is_food and in_view and self._find(self.P0, self.K0, tgt) >= 0:
            self._end(i, FAILED)  # the vegetable is already in a plate
            return STAY
        for detour in self.detours:
            if (detour["macro"] < 0 or detour["macro"] == self.macro[i]) and (detour["target"] < 0 or detour["target"] == tgt) \
                    and me == detour["at"] and agents >> detour["blocked"] & 1:
                return detour["move"]
        if agents >> tgt & 1 and in_view:
            self._end(i, SUCCEEDED if tgt == me else FAILED)  # held by itself / by a teammate
            return STAY
        action = self._navigate(me, tgt, painted, agents)
        if action == STAY:
            self._end(i, FAILED)  # no path
        if self.adjacent[me][tgt]:
            self._end(i, SUCCEEDED)
            h = self.hold[i]
            if kind == M_GET and not is_food and 0 <= h < 3:
                if self.is_chopped(h):
                    self.status[i] = RUNNING  # put it into the plate, then pick the plate up
                else:
                    action = STAY
                    self.status[i] = FAILED
            if kind == M_KNIFE and h < 0:
                action = STAY
            if kind == M_GET and is_food and tgt in self.knife_at:
                f = self.on_knife[self.knife_at[tgt]]
                if 0 <= f < 3 and not self.is_chopped(f):
                    action = STAY
            if kind == M_GET and tgt != self.pos[j]:
                action = STAY
                self.status[i] = FAILED
        return action

    def _check_done(self, i: int) -> None:
        """Post-tick terminations of a still-running macro-action (after the beliefs were updated)."""
        kind, j = self.macro_kinds[self.macro[i]]
        me = self.pos[self.A0 + i]
        empty = self.hold[i] < 0
        if kind == M_KNIFE and empty:
            if self.adjacent[me][self.belief[i][j]]:
                self._end(i, SUCCEEDED)
        elif kind == M_GET and j < 3:
            tgt = self.belief[i][j]
            if self.adjacent[me][tgt] and tgt in self.knife_at and self.pos[j] == tgt and not self.is_chopped(j):
                self._end(i, SUCCEEDED)
        elif kind == M_DELIVER and empty:
            if self.adjacent[me][self.belief[i][j]]:
                self._end(i, SUCCEEDED)
        elif kind == M_COUNTER and empty:
            tgt = self._counter_target(self.grid[i][0])
            if tgt < 0:
                self._end(i, FAILED)
            elif self.adjacent[me][tgt]:
                self._end(i, SUCCEEDED)
        if kind == M_GET and self.status[i] == RUNNING and self.belief[i][j] != self.pos[j]:
            self._end(i, FAILED)  # the target is not where it was believed to be

    def tick(self) -> tuple[float, bool]:
        n = self.n_agents
        self._ticks += 1
        if self.primitive:
            reward, done = self._step(self.action)
            self._update_beliefs()
            for i in range(n):
                self.status[i] = SUCCEEDED
            return reward, done
        before = list(self.pos[self.A0:])
        actions = [self._compute(i) for i in range(n)]
        reward, done = self._step(actions)
        self._update_beliefs()
        status = self.status
        for i in range(n):
            if status[i] == RUNNING:
                self._check_done(i)
            elif self.macro_kinds[self.macro[i]][0] == M_MOVE and self.pos[self.A0 + i] == before[i]:
                status[i] = FAILED  # blocked
        return reward, done

    # -- observations ---------------------------------------------------------------

    def _vector(self, cells: list[int], chops: list[int], visible: list[bool]) -> np.ndarray:
        out: list[float] = []
        norm = self.norm
        need = self.chops_needed
        for j in range(3):
            c = cells[j]
            if visible[c]:
                out += norm[c]
                out.append(chops[j] / need)
            else:
                out += (0.0, 0.0, 0.0)
        for c in cells[3:]:
            out += norm[c] if visible[c] else (0.0, 0.0)
        out += self.one_hot
        return np.array(out, np.float32)

    def observe(self, agent: int) -> np.ndarray:
        if self.primitive:
            return self._vector(self.belief[agent], self.belief_chops[agent], self.everything)
        return self._vector(self.pos, self.chops, self.view[self.pos[self.A0 + agent]])

    def state(self) -> np.ndarray:
        if self._state_tick != self._ticks:
            self._state = self._vector(self.pos, self.chops, self.everything)
            self._state_tick = self._ticks
        return self._state.copy()

    def succeeded(self) -> bool:
        return self.delivered

    def info(self, agent: int) -> dict:
        h = self.hold[agent]
        return {"holding": self.item_name(h) if h >= 0 else ""}

    def item_name(self, j: int) -> str:
        if j < 3:
            return VEGETABLES[j] + ("(chopped)" if self.is_chopped(j) else "")
        if j < self.K0:
            return f"plate{j - self.P0 + 1}" + "".join(f"+{VEGETABLES[f]}" for f in self.contents[j - self.P0])
        return "?"

    def render_text(self) -> str:
        """The true grid as text (for debugging): agents as digits, items as letters."""
        chars = {SPACE: ".", COUNTER: "#", TOMATO: "t", LETTUCE: "l", ONION: "o", PLATE: "p", KNIFE: "K", DELIVERY: "D"}
        grid = [chars.get(code, "?") for code in self.map]
        for i in range(self.n_agents):
            grid[self.pos[self.A0 + i]] = str(i)
        return "\n".join("".join(grid[x * self.W:(x + 1) * self.W]) for x in range(self.H))


# -- building from the scenario file ---------------------------------------------------


def _parse_map(scenario: Scenario) -> Layout:
    f = scenario.fields.section("map")
    where = f"{scenario.path}: field 'map"
    rows = f.get("rows", list)
    legend_table = f.section("legend")
    legend = {}
    for ch in legend_table.keys():
        if len(ch) != 1:
            raise ScenarioFileError(f"{where}.legend' keys must be single characters, got {ch!r}")
        legend[ch] = legend_table.choice(ch, KINDS)
    if not rows or not all(isinstance(r, str) for r in rows):
        raise ScenarioFileError(f"{where}.rows' must be a non-empty list of strings")
    width = len(rows[0])
    kinds: list[list[str]] = []
    n_agents = 0
    for x, row in enumerate(rows):
        if len(row) != width:
            raise ScenarioFileError(f"{where}.rows[{x}]' has {len(row)} cells, row 0 has {width}")
        line = []
        for y, ch in enumerate(row):
            if ch not in legend:
                raise ScenarioFileError(f"{where}.rows[{x}]' column {y}: unknown map character {ch!r} "
                                        f"(legend: {''.join(sorted(legend))})")
            kind = legend[ch]
            if kind in ("floor", "agent") and (x in (0, len(rows) - 1) or y in (0, width - 1)):
                raise ScenarioFileError(f"{where}.rows[{x}]' column {y}: the border must be counters or stations")
            if kind == "agent":
                if ch.isdigit() and int(ch) != n_agents:
                    raise ScenarioFileError(f"{where}.rows[{x}]' column {y}: agent {ch!r} is agent {n_agents} "
                                            "in scan order (row by row); number the agents in that order")
                n_agents += 1
            line.append(kind)
        kinds.append(line)
    layout = Layout(kinds)
    for v in VEGETABLES:
        if len(layout.vegetables[v]) != 1:
            raise ScenarioFileError(f"{where}.rows' must hold exactly one {v}, found {len(layout.vegetables[v])}")
    if len(layout.deliveries) != 1:
        raise ScenarioFileError(f"{where}.rows' must hold exactly one delivery, found {len(layout.deliveries)}")
    for name, found in (("plate", layout.plates), ("knife", layout.knives), ("agent", layout.agents)):
        if not found:
            raise ScenarioFileError(f"{where}.rows' must hold at least one {name}")
    return layout


def _cell(scenario: Scenario, field: str, value, layout: Layout) -> int:
    if not (isinstance(value, list) and len(value) == 2 and all(isinstance(v, int) and not isinstance(v, bool)
                                                                  for v in value)):
        raise ScenarioFileError(f"{scenario.path}: field '{field}' must be an [x, y] pair of integers, got {value!r}")
    x, y = value
    if not (0 <= x < layout.rows and 0 <= y < layout.cols):
        raise ScenarioFileError(f"{scenario.path}: field '{field}' = {value} lies outside the {layout.rows}x{layout.cols} map")
    return x * layout.cols + y


def build(scenario: Scenario, options: dict) -> Overcooked:
    fields = scenario.fields
    path = scenario.path
    layout = _parse_map(scenario)

    task = fields.section("task")
    names = task.get("names", list)
    tasks = []
    for k, name in enumerate(names):
        if not isinstance(name, str) or not name.endswith(" salad"):
            raise ScenarioFileError(f"{path}: field 'task.names[{k}]' must be a string like 'lettuce-tomato salad', got {name!r}")
        foods = name[: -len(" salad")].split("-")
        if not all(v in VEGETABLES for v in foods) or len(set(foods)) != len(foods):
            raise ScenarioFileError(f"{path}: field 'task.names[{k}]' must name distinct vegetables of {list(VEGETABLES)}, got {name!r}")
        tasks.append(frozenset(foods))
    index = task.integer("index", minimum=0)
    if index >= len(tasks):
        raise ScenarioFileError(f"{path}: field 'task.index' must be below {len(tasks)} (the number of task names), got {index}")
    chops_needed = task.integer("chops_needed", minimum=1)

    rewards_f = fields.section("rewards")
    rewards = {k: rewards_f.number(k) for k in ("step", "chop", "correct_dish", "wrong_delivery")}
    gamma = rewards_f.number("gamma")
    if not 0.0 < gamma <= 1.0:
        raise ScenarioFileError(f"{path}: field 'rewards.gamma' must be in (0, 1], got {gamma}")
    view_radius = fields.section("observation").integer("view_radius", minimum=0)
    horizon = fields.section("horizon").integer("default", minimum=1)

    nav = fields.section("navigation")
    counters = []
    for k, value in enumerate(nav.get("counter_sequence", list, [])):
        c = _cell(scenario, f"navigation.counter_sequence[{k}]", value, layout)
        if layout.codes[c] != COUNTER:
            raise ScenarioFileError(f"{path}: field 'navigation.counter_sequence[{k}]' = {value} is not a counter cell")
        counters.append(c)
    probe = Overcooked(layout, tasks, index, chops_needed, rewards, view_radius, counters, [], False, horizon, gamma)
    detours = []
    for k, d in enumerate(nav.sections("detours") if "detours" in nav else []):
        prefix = f"navigation.detours[{k}]"
        macro = d.get("macro", str, "")
        seeking = [name for name, (kind, _) in zip(probe.macro_names, probe.macro_kinds)
                   if kind in (M_GET, M_KNIFE, M_DELIVER)]
        if macro and macro not in seeking:
            raise ScenarioFileError(f"{path}: field '{prefix}.macro' must be one of {seeking}, got {macro!r}")
        target = d.get("target", list, None)
        detours.append({
            "macro": probe.macro_names.index(macro) if macro else -1,
            "target": -1 if target is None else _cell(scenario, f"{prefix}.target", target, layout),
            "at": _cell(scenario, f"{prefix}.at", d.get("at", list), layout),
            "blocked": _cell(scenario, f"{prefix}.blocked", d.get("blocked", list), layout),
            "move": DIRECTION_NAMES.index(d.choice("move", DIRECTION_NAMES)),
        })
    return Overcooked(layout, tasks, index, chops_needed, rewards, view_radius, counters, detours,
                      options["primitive"], horizon, gamma)


# -- the scripted team ---------------------------------------------------------------------


class ScriptedPolicy:
    """A hand-written macro-action team plan that reads the world's state.

    Each ready agent, in turn, takes the first useful job (claims of busy
    agents and of agents already served are respected, so no two agents go for
    the same item or board):

    * holding the finished dish: Deliver (or pass it over a counter);
    * holding a plate: collect a chopped vegetable from a board (or a counter);
    * holding an unchopped vegetable: put it on a free board (or pass it over a
      counter when no board is reachable);
    * holding a chopped vegetable: put it into the dish plate;
    * empty-handed: Chop next to an unchopped vegetable; go to a board where one
      waits; fetch the dish plate; fetch a vegetable still needed (the closest
      agent gets it; an agent that cannot reach a board only fetches what the
      others cannot reach, and passes it with Go-Counter);
    * otherwise step off the cells next to the stations and wait.

    The primitive version is driven by the same plan: the policy runs the
    domain's own macro-action rules (``Domain._compute`` / ``_check_done``) on
    its behalf and returns their primitive actions, so the primitive episode is
    tick for tick the macro episode.
    """

    def __init__(self, domain: Overcooked) -> None:
        self.d = domain
        d = domain
        n_cells = d.H * d.W
        floor = [code in (SPACE, AGENT) for code in d.layout.codes]
        self.floor = floor
        # All-pairs walking distances on the static floor (agents ignored).
        inf = 10 ** 6
        self.dist = []
        for src in range(n_cells):
            dist = [inf] * n_cells
            if floor[src]:
                dist[src] = 0
                queue = [src]
                for c in queue:
                    for off in d.delta:
                        c2 = c + off
                        if floor[c2] and dist[c2] == inf:
                            dist[c2] = dist[c] + 1
                            queue.append(c2)
            self.dist.append(dist)
        self.inf = inf
        stations = set(d.init[: d.A0]) | set(d.counter_sequence)
        self.access = [floor[c] and any(c + off in stations for off in d.delta) for c in range(n_cells)]
        names = d.macro_names
        self.get_macro = {}
        self.knife_macro = {}
        for m, (kind, j) in enumerate(d.macro_kinds):
            if kind == M_GET:
                self.get_macro[j] = m
            elif kind == M_KNIFE:
                self.knife_macro[j - d.K0] = m
        self.STAY = names.index("Stay")
        self.DELIVER = names.index("Deliver")
        self.CHOP = names.index("Chop")
        self.COUNTER = names.index("Go-Counter") if "Go-Counter" in names else -1
        self.MOVE = [m for m, (kind, _) in enumerate(d.macro_kinds) if kind == M_MOVE]
        self.task = [f for f in range(3) if VEGETABLES[f] in d.task_foods]
        # Emulated macro-actions for the primitive version.
        self.macro = [self.STAY] * d.n_agents
        self.running = [False] * d.n_agents

    def reset(self) -> None:
        self.macro = [self.STAY] * self.d.n_agents
        self.running = [False] * self.d.n_agents

    # -- geometry ----------------------------------------------------------------------

    def reach(self, i: int, cell: int) -> int:
        """Walking distance from agent i to the floor next to ``cell`` (+1 for the interaction)."""
        d = self.d
        dist = self.dist[d.pos[d.A0 + i]]
        return min(dist[cell + off] for off in d.delta if 0 <= cell + off < len(dist)) + 1

    def reachable(self, i: int, cell: int) -> bool:
        return self.reach(i, cell) < self.inf

    # -- the world as the plan sees it ----------------------------------------------------

    def holder(self, j: int) -> int:
        for a, h in enumerate(self.d.hold):
            if h == j:
                return a
        return -1

    def knife_of(self, j: int) -> int:
        for k, f in enumerate(self.d.on_knife):
            if f == j:
                return k
        return -1

    def plate_of(self, f: int) -> int:
        for p, foods in enumerate(self.d.contents):
            if f in foods:
                return p
        return -1

    def dish_plate(self) -> int:
        """The plate the salad is built in: the fullest one (first on ties)."""
        d = self.d
        sizes = [len(foods) for foods in d.contents]
        return d.P0 + sizes.index(max(sizes))

    def claims(self, i: int, m: int) -> tuple[int, int]:
        """(item, board) that agent i's macro-action m is after (-1 for none)."""
        d = self.d
        kind, j = d.macro_kinds[m]
        if kind == M_GET:
            return j, -1
        if kind == M_KNIFE:
            return -1, j - d.K0
        if kind == M_CHOP:
            me = d.pos[d.A0 + i]
            for off in d.delta:
                if me + off in d.knife_at:
                    return -1, d.knife_at[me + off]
        return -1, -1

    # -- choosing -----------------------------------------------------------------------------

    def act(self, decision) -> list[int]:
        d = self.d
        if d.primitive:
            return self._primitive()
        ready = list(decision.ready)
        return self._plan(ready, list(d.macro))

    def _plan(self, ready: list[bool], current: list[int]) -> list[int]:
        d = self.d
        n = d.n_agents
        items: set[int] = set()
        knives: set[int] = set()
        for i in range(n):
            if not ready[i]:
                j, k = self.claims(i, current[i])
                items.add(j)
                knives.add(k)
        actions = list(current)
        todo = [i for i in range(n) if ready[i]]

        def assign(i: int, m: int) -> None:
            j, k = self.claims(i, m)
            items.add(j)
            knives.add(k)
            actions[i] = m
            todo.remove(i)

        # 1. Whoever stands next to an unchopped vegetable on a board chops it.
        for i in list(todo):
            me = d.pos[d.A0 + i]
            if d.hold[i] >= 0:
                continue
            for off in d.delta:
                k = d.knife_at.get(me + off, -1)
                if k >= 0 and k not in knives and 0 <= d.on_knife[k] < 3 and not d.is_chopped(d.on_knife[k]):
                    assign(i, self.CHOP)
                    break
        # 2. Agents holding something, in index order.
        for i in list(todo):
            if d.hold[i] >= 0:
                assign(i, self._carry(i, knives))
        # 3. Empty-handed agents: the cheapest (agent, job) pair first.
        offers = []
        for i in todo:
            offers += [(cost, i, m) for cost, m in self._jobs(i, items, knives)]
        offers.sort()
        taken: set[int] = set()
        for cost, i, m in offers:
            if i not in todo or m in taken:
                continue
            assign(i, m)
            taken.add(m)
        for i in list(todo):
            assign(i, self._park(i))
        return actions

    def _carry(self, i: int, knives: set[int]) -> int:
        """The job of agent i, which holds something."""
        d = self.d
        h = d.hold[i]
        board_ok = [self.reachable(i, c) for c in d.layout.knives]
        can_chop = any(board_ok)
        if d.P0 <= h < d.K0:  # a plate
            foods = d.contents[h - d.P0]
            if foods and frozenset(VEGETABLES[f] for f in foods) == d.task_foods:
                if self.reachable(i, d.delivery_cell):
                    return self.DELIVER
                return self.COUNTER if self.COUNTER >= 0 else self._park(i)
            if not can_chop:
                return self.COUNTER if self.COUNTER >= 0 else self._park(i)
            for k, f in enumerate(d.on_knife):
                if board_ok[k] and 0 <= f < 3 and d.is_chopped(f) and f in self.task and k not in knives:
                    return self.knife_macro[k]
            for f in self.task:
                if d.is_chopped(f) and self._loose(f) and self.reachable(i, d.pos[f]) and self._believed(i, f):
                    return self.get_macro[f]
            return self._park(i)
        if d.is_chopped(h):  # a chopped vegetable: into the dish plate
            dish = self.dish_plate()
            if self.holder(dish) < 0 and self.knife_of(dish) < 0 and self.reachable(i, d.pos[dish]) \
                    and self._believed(i, dish):
                return self.get_macro[dish]
            return self._park(i)
        if not can_chop:  # an unchopped vegetable
            return self.COUNTER if self.COUNTER >= 0 else self._park(i)
        free = [k for k in range(len(board_ok)) if board_ok[k] and d.on_knife[k] < 0 and k not in knives]
        if free:
            return self.knife_macro[min(free, key=lambda k: self.reach(i, d.layout.knives[k]))]
        return self._park(i)

    def _jobs(self, i: int, items: set[int], knives: set[int]) -> list[tuple[int, int]]:
        """(cost, macro-action) of the useful jobs for empty-handed agent i."""
        d = self.d
        board_ok = [self.reachable(i, c) for c in d.layout.knives]
        can_chop = any(board_ok)
        jobs = []
        for k, f in enumerate(d.on_knife):  # an unchopped vegetable waits on a board
            if board_ok[k] and 0 <= f < 3 and not d.is_chopped(f) and k not in knives:
                jobs.append((self.reach(i, d.layout.knives[k]), self.knife_macro[k]))
        dish = self.dish_plate()
        dish_free = dish not in items and self.holder(dish) < 0 and self.knife_of(dish) < 0 \
            and self.reachable(i, d.pos[dish]) and self._believed(i, dish)
        if can_chop and dish_free:
            jobs.append((self.reach(i, d.pos[dish]), self.get_macro[dish]))
        others = {d.pos[d.A0 + a] for a in range(d.n_agents) if a != i}
        for f in self.task:
            if f in items or d.is_chopped(f) or not self._loose(f) or not self.reachable(i, d.pos[f]):
                continue
            if not can_chop and (self._chopper_can_reach(d.pos[f]) or not self._counter_free(i)):
                continue
            if not self._believed(i, f):
                continue
            cost = self.reach(i, d.pos[f])
            if all(d.pos[f] + off in others or not self.floor[d.pos[f] + off] for off in d.delta):
                cost += 3  # every access cell is taken right now
            jobs.append((cost, self.get_macro[f]))
        if not can_chop and self.COUNTER >= 0 and dish_free and not self._chopper_can_reach(d.pos[dish]) \
                and self._counter_free(i) and any(not self._loose(f) or self._chopper_can_reach(d.pos[f])
                                                  for f in self.task):
            jobs.append((self.reach(i, d.pos[dish]) + 20, self.get_macro[dish]))
        return jobs

    def _loose(self, f: int) -> bool:
        """The vegetable lies on a counter by itself (not held, not on a board, not in a plate)."""
        return self.holder(f) < 0 and self.knife_of(f) < 0 and self.plate_of(f) < 0

    def _believed(self, i: int, j: int) -> bool:
        return self.d.belief[i][j] == self.d.pos[j]

    def _chopper_can_reach(self, cell: int) -> bool:
        d = self.d
        return any(self.reachable(a, cell) and any(self.reachable(a, c) for c in d.layout.knives)
                   for a in range(d.n_agents))

    def _counter_free(self, i: int) -> bool:
        return self.d._counter_target(self.d.grid[i][0]) >= 0

    def _next_cell(self, b: int) -> int:
        """The cell agent b's running macro-action is about to step into (-1 if none)."""
        d = self.d
        kind, j = d.macro_kinds[d.macro[b]] if not d.primitive else d.macro_kinds[self.macro[b]]
        me = d.pos[d.A0 + b]
        painted, agents = d.grid[b]
        if kind in (M_GET, M_KNIFE, M_DELIVER):
            tgt = d.belief[b][j]
        elif kind == M_COUNTER:
            tgt = d._counter_target(painted)
        else:
            return -1
        if tgt < 0 or tgt == me:
            return -1
        a = d._navigate(me, tgt, painted, agents)
        return me + d.delta[a] if a < 4 else -1

    def _park(self, i: int) -> int:
        """Make way for a busy teammate, step off the cells next to stations, else Stay."""
        d = self.d
        me = d.pos[d.A0 + i]
        occupied = set(d.pos[d.A0:])
        blocked = [b for b in range(d.n_agents) if b != i and self._busy(b) and self._next_cell(b) == me]
        if blocked:
            # Step to a free neighbour, preferring cells away from the teammate's way and off station cells.
            best, best_key = self.STAY, None
            for a, off in enumerate(d.delta):
                c = me + off
                if self.floor[c] and c not in occupied and all(self._next_cell(b) != c for b in blocked):
                    key = (self.access[c], -min(self.dist[c][d.pos[d.A0 + b]] for b in blocked))
                    if best_key is None or key < best_key:
                        best, best_key = self.MOVE[a], key
            return best
        if not self.access[me]:
            return self.STAY
        # Breadth-first over free floor to the closest cell that is not next to a station.
        first = {me: -1}
        queue = [me]
        for c in queue:
            if not self.access[c]:
                return self.MOVE[first[c]] if first[c] >= 0 else self.STAY
            for a, off in enumerate(d.delta):
                c2 = c + off
                if self.floor[c2] and c2 not in occupied and c2 not in first:
                    first[c2] = a if first[c] < 0 else first[c]
                    queue.append(c2)
        return self.STAY

    def _busy(self, b: int) -> bool:
        return self.running[b] if self.d.primitive else self.d.status[b] == RUNNING

    # -- the primitive version: the same plan through emulated macro-actions --------------------

    def _primitive(self) -> list[int]:
        d = self.d
        n = d.n_agents
        saved = (list(d.macro), list(d.status))
        for i in range(n):  # the post-tick checks of the emulated macro-actions
            if self.running[i]:
                d.macro[i] = self.macro[i]
                d.status[i] = RUNNING
                d._check_done(i)
                self.running[i] = d.status[i] == RUNNING
        ready = [not r for r in self.running]
        plan = self._plan(ready, self.macro)
        actions = []
        for i in range(n):
            if ready[i]:
                self.macro[i] = plan[i]
                d.chop_count[i] = d.chop_hits[i] = 0
            d.macro[i] = self.macro[i]
            d.status[i] = RUNNING
            actions.append(d._compute(i))
            self.running[i] = d.status[i] == RUNNING
        d.macro[:], d.status[:] = saved
        return actions


def scripted_policy(domain: Overcooked) -> ScriptedPolicy:
    return ScriptedPolicy(domain)
