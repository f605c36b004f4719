"""Warehouse Tool Delivery (thesis Ch. 3 and 5; reference ``yuchen-x/MacroMARL``).

Humans at workshops work through ``n_types + 1`` sub-tasks; sub-task k lasts
``subtask_ticks[k]`` ticks and the human needs tool k to start sub-task k + 1.
A Fetch arm searches the tools on a table and places them in a FIFO staging
area; it passes the first staged tool to a TurtleBot waiting at that
TurtleBot's table spot; TurtleBots deliver the tools to the workshops.  One
class serves every variant (single, A, A-fast, B, C, D, E): all facts — map,
waypoints, speeds, durations, human timings, supplies, rewards — come from the
scenario file.  Units are metres; one tick is one primitive step.

Agents: ``turtlebot_0`` … ``turtlebot_{m-1}``, then ``fetch`` last.

Macro-actions (indices as in the reference):

* TurtleBot: ``Go-W0`` … ``Go-W{n-1}`` (to workshop i's waypoint), ``Go-TR``
  (tool-room wait spot), ``Go-Tool`` (to its own table spot, then wait until
  the Fetch passes it a tool or ``go_tool_wait`` waiting ticks have passed).
* Fetch: ``Wait-M`` (1 tick), ``Pass-to-M0`` … ``Pass-to-M{m-1}``, then
  ``Search-Tool0`` … ``Search-Tool{n_types-1}``.

One tick, in the reference order: reward = step penalty; each TurtleBot in
index order advances its macro-action (motion, then delivery); the Fetch
advances (it sees the TurtleBots as moved this tick); the humans advance.

* Motion: ``d = round(|P - pos|, 2)``; if ``d <= speed`` the robot snaps to P
  (P becomes its last waypoint reached), else it moves ``speed / d`` of the way.
  Go-W and Go-TR end on the arrival tick (1 tick if already there).
* Go-Tool: the arrival tick at the table spot is not a waiting tick; every
  later tick is.  After ``go_tool_wait`` waiting ticks it ends TIMED_OUT.  A
  TurtleBot is *waiting* once it has done at least one waiting tick.
* Search-Tool(j), ``search_ticks`` ticks: at the end, tool j is appended to the
  staging list if it holds fewer than ``staging_capacity`` tools and fewer than
  ``per_type`` tools of type j were ever found; otherwise the Fetch idled and
  the macro-action ends FAILED (no penalty).  The domain also books the
  staging slot each staged tool lies in, as the twin places them (the lowest
  slot no staged tool lies in); only calibrated durations read it.
* Pass-to-M(i), ``pass_ticks`` ticks: succeeds iff TurtleBot i is waiting at its
  table spot both on the first tick (after the TurtleBots moved) and on the
  last tick of the pass (its Go-Tool may have timed out on that very tick).
  Success moves the first staged tool (FIFO) into its basket and ends its
  Go-Tool (SUCCEEDED); with nothing staged the TurtleBot is released
  empty-handed, without penalty.  Failure costs ``failed_pass`` (given on the
  last tick), leaves the staging as it was, and ends the pass FAILED.
* Delivery: on a Go-W(i) tick that ends at workshop i, if human i has not yet
  got the tool it needs next and the basket holds one of that type, one tool
  leaves the basket: ``delivery`` reward, plus ``late_delivery_penalty`` when
  the human's sub-task time has already run out (it is waiting).  Wrong tools
  stay in the basket.  Baskets have no capacity limit (the reference's), unless
  the ``basket_capacity`` option sets one: a pass starting into a basket that
  holds that many tools fails (the twin's 7 cm basket loses tools from piles of
  four or five, benchmarks/RESULTS.md).
* Humans: each tick the current sub-task's time runs down; when it has run out
  and the needed tool was obtained, the human starts the next sub-task.
* The episode ends (terminated) on the tick every human has received its last
  tool (the last sub-task need not be finished); otherwise at the horizon.

Observations (float32, reference layouts):

* TurtleBot: location one-hot ``[W0..W{n-1}, TR, Table, none]`` from the last
  waypoint reached ("none" = never reached one, i.e. at reset); human block
  ``(n_types + 1) x n`` with the one-hot sub-task of human i only when standing
  at workshop i; basket counts per tool type; "tools ready": one-hot of the
  staged count (``staging_capacity`` bits, all zero when nothing is staged; the
  reference's ``ready_objs``), visible only at the wait spot, the table or
  "none".  The core freezes each agent's observation between the ends of its
  macro-actions.
* Fetch: staged count per tool type, then one bit per TurtleBot standing
  exactly on its table spot.

Global state (the same generalised layout for every variant):
``(x / map_width, y / map_height)`` per agent (TurtleBots, then the Fetch);
basket counts per TurtleBot (``n_types`` each); staged counts (``n_types``);
the tool in the Fetch's hand (one-hot of the first staged tool while a pass is
running, ``n_types``); the Fetch's progress (remaining ticks / duration of its
current macro-action, 0 when done); per human the one-hot sub-task
(``n_types + 1``) and its progress ``1 - time_left / subtask_ticks`` (or -1
while the human waits for a tool).  Sizes: single 24, A/B 29, C 34, D 39, E 44.

Calibrated durations (option ``calibration=PATH``, a file written by ``twin
calibrate``, :mod:`twin.calibration`): the TurtleBots move at the calibrated
speed (straight-line metres per tick on the twin); each Search-Tool and
Pass-to-M lasts a number of ticks drawn from the twin's histogram for that
macro-action, staging slot, number of tools staged when it starts and, for a
pass, number of tools already in the receiving basket (``Pass-to-M0`` from
slot 1, on TurtleBot 1's side, with one tool staged, onto an empty basket:
:meth:`Warehouse.staging_key`), falling back to the less specific entries,
then to the macro-action's over every slot and to its family's, for keys
never observed (or, with ``calibration_min_count=N``, observed fewer than N
times) and older files; and one that would succeed here fails with the twin's failure rate
(a fumbled pass costs ``failed_pass`` and keeps the tool staged; a fumbled
search stages nothing) — all drawn from the domain's rng.  Wait-M and Go-Tool's
wait keep their nominal ticks.  Without the option nothing is drawn and the
dynamics are the reference's.

Departures from the reference, on purpose:

* E's TurtleBot tests the wrong action index for the Go-Tool arrival tick (so
  its Go-TR costs an extra tick and its Go-Tool counts the arrival tick as a
  waiting tick); every variant here uses the A–D rule.
* D/E never check the start condition of a pass to the third TurtleBot; it is
  checked for every TurtleBot.
* Re-issuing Go-Tool after a time-out waits 9 ticks in the reference, and the
  single-room variant waits 11; here Go-Tool always waits exactly
  ``go_tool_wait`` ticks after arrival (a re-issue at the spot waits that many
  ticks from its first tick).
* The global state divides x by the map width (the reference divides by 7 on
  the 9-m maps too) and is defined for D and E as well.
* The late-delivery test is ``time_left <= 0`` in every variant (the single-room
  reference uses ``< 0``, which only matters with a non-zero penalty there).
"""

from __future__ import annotations

import copy
import hashlib
import math
import warnings
from pathlib import Path

import numpy as np

from twin.calibration import Calibration, StaleCalibrationWarning
from twin.core import FAILED, RUNNING, SUCCEEDED, TIMED_OUT, Domain
from twin.registry import OptionError
from twin.scenario import Fields, Scenario, ScenarioFileError

VERSION = 1
OPTIONS: dict[str, type] = {"calibration": str, "calibration_min_count": int, "basket_capacity": int}
PHYSICS_MODULE = "twin.domains.warehouse_twin"  # fidelity="physics" (twin/domains/warehouse_twin.py)

NONE = -1  # "never reached a waypoint"


class Warehouse(Domain):
    """A Fetch arm and TurtleBots deliver tools to humans working through sub-tasks."""

    def __init__(
        self,
        *,
        map_size: tuple[float, float],
        fetch_position: tuple[float, float],
        workshops: list[tuple[float, float]],
        wait_spot: tuple[float, float],
        table_spots: list[tuple[float, float]],
        starts: list[tuple[float, float]],
        subtask_ticks: list[list[int]],
        tool_types: list[str],
        per_type: int,
        speed: float,
        go_tool_wait: int,
        search_ticks: int,
        pass_ticks: int,
        wait_ticks: int,
        staging_capacity: int,
        rewards: dict[str, float],
        horizon: int,
        layout: dict | None = None,
        calibration: Calibration | None = None,
        calibration_min_count: int = 1,
        basket_capacity: int | None = None,
    ) -> None:
        super().__init__()
        self.map_size = map_size
        self.fetch_position = fetch_position
        self.workshops = list(workshops)
        self.wait_spot = wait_spot
        self.table_spots = list(table_spots)
        self.starts = list(starts)
        self.subtask_ticks = [list(s) for s in subtask_ticks]
        self.tool_types = list(tool_types)
        self.per_type = per_type
        self.speed = speed
        self.go_tool_wait = go_tool_wait
        self.staging_capacity = staging_capacity
        self.basket_capacity = basket_capacity
        self.rewards = dict(rewards)
        self._r_step = rewards["step"]
        self._r_delivery = rewards["delivery"]
        self._r_late_delivery = rewards["delivery"] + rewards["late_delivery_penalty"]
        self.layout = dict(layout or {})
        self.horizon = horizon
        self.gamma = rewards["gamma"]

        self.n_humans = n = len(workshops)
        self.n_tbs = m = len(table_spots)
        self.n_types = k = len(tool_types)
        self.go_tr = n
        self.go_tool = n + 1
        self.table_index = n + 1
        # Per TurtleBot, the target of each macro-action: W0..W(n-1), TR, own table spot.
        self.targets = [[*self.workshops, wait_spot, table_spots[i]] for i in range(m)]
        self.fetch = m
        self.pass_offset = 1
        self.search_offset = 1 + m
        self.fetch_costs = [wait_ticks] + [pass_ticks] * m + [search_ticks] * k

        self.agents = tuple(f"turtlebot_{i}" for i in range(m)) + ("fetch",)
        tb_actions = tuple(f"Go-W{i}" for i in range(n)) + ("Go-TR", "Go-Tool")
        fetch_actions = ("Wait-M",) + tuple(f"Pass-to-M{i}" for i in range(m)) + tuple(
            f"Search-Tool{j}" for j in range(k)
        )
        self.action_names = (tb_actions,) * m + (fetch_actions,)
        self.calibration = calibration
        self.calibration_min_count = calibration_min_count
        self._draws = None  # with a calibration: per Fetch macro-action, per staging key, (duration draw, success)
        self._f_success = None  # the success rate drawn for the Fetch's running macro-action
        if calibration is not None:
            if calibration.speed is not None:
                self.speed = calibration.speed
            self._draws = [{} for _ in fetch_actions]  # filled as staging keys come up
        self.n_subtasks = k + 1
        self._loc_size = n + 3
        self._human_size = self.n_subtasks * n
        tb_obs = self._loc_size + self._human_size + k + staging_capacity
        self.obs_sizes = (tb_obs,) * m + (k + m,)
        top = float(max(per_type, staging_capacity, 1))
        self.obs_bounds = (0.0, top)
        self.state_size = 2 * (m + 1) + k * m + k + k + 1 + (self.n_subtasks + 1) * n
        self.state_bounds = (-1.0, top)

    # -- the Domain hooks ---------------------------------------------------------

    def reset(self) -> None:
        m, n, k = self.n_tbs, self.n_humans, self.n_types
        self.tb_x = [float(p[0]) for p in self.starts]
        self.tb_y = [float(p[1]) for p in self.starts]
        self.tb_wp = [NONE] * m
        self.tb_act = [self.go_tool] * m
        self.tb_waited = [0] * m
        self.basket = [[0] * k for _ in range(m)]
        self.f_act = 0
        self.f_left = 0
        self.f_cost = self.fetch_costs[0]
        self.f_new = False
        self.f_failed = False
        self.staged: list[int] = []
        self.staged_slots: list[int] = []  # the staging slot each staged tool lies in (the twin's slots)
        self.found = [0] * k
        self.h_step = [0] * n
        self.h_left = [s[0] for s in self.subtask_ticks]
        self.h_obtained = [False] * n
        self.h_finished = [False] * n
        self.served = [False] * n
        self.n_served = 0

    def start(self, agent: int, action: int) -> None:
        if agent == self.fetch:
            self.f_act = action
            self.f_new = True
        else:
            self.tb_act[agent] = action
            self.tb_waited[agent] = 0

    def tick(self) -> tuple[float, bool]:
        # Plain floats and lists only: this runs ~10^5 times per second.
        reward = self._r_step
        status = self.status
        speed = self.speed
        go_tool = self.go_tool
        n_humans = self.n_humans
        n_types = self.n_types
        tb_x, tb_y, tb_act = self.tb_x, self.tb_y, self.tb_act
        h_step, h_obtained = self.h_step, self.h_obtained
        # 1. TurtleBots, in index order: motion, then delivery.
        for i in range(self.n_tbs):
            if status[i]:  # not RUNNING (only after the episode ended)
                continue
            a = tb_act[i]
            tx, ty = self.targets[i][a]
            x, y = tb_x[i], tb_y[i]
            moved = x != tx or y != ty
            if moved:
                dx, dy = tx - x, ty - y
                d = round(math.sqrt(dx * dx + dy * dy), 2)
                if d > speed:
                    f = speed / d
                    tb_x[i] = x + f * dx
                    tb_y[i] = y + f * dy
                    continue
                tb_x[i], tb_y[i] = tx, ty
            self.tb_wp[i] = a
            if a == go_tool:
                if not moved:
                    waited = self.tb_waited[i] + 1
                    self.tb_waited[i] = waited
                    if waited >= self.go_tool_wait:
                        status[i] = TIMED_OUT
                continue
            status[i] = SUCCEEDED
            if a < n_humans and not h_obtained[a]:
                tool = h_step[a]
                basket = self.basket[i]
                if tool < n_types and basket[tool] > 0:
                    basket[tool] -= 1
                    reward += self._hand_over(a)
        # 2. The Fetch (it sees the TurtleBots as moved this tick).
        f = self.fetch
        if not status[f]:
            a = self.f_act
            if self.f_new:
                self.f_new = False
                if self._draws is None:
                    self.f_left = self.fetch_costs[a]
                else:
                    draw, self._f_success = self._draw(a, self.staging_key(a))
                    self.f_left = draw(self.rng)
                self.f_cost = self.f_left
                if self.pass_offset <= a < self.search_offset:
                    self.f_failed = not self._waiting(a - self.pass_offset) or self._basket_full(a - self.pass_offset)
            self.f_left -= 1
            if self.f_left <= 0:
                reward += self._complete(a)
        # 3. Humans.
        self._advance_humans()
        return reward, self.n_served == n_humans

    def _hand_over(self, h: int) -> float:
        """Human h obtains the tool it needs next (already taken from a basket); return the reward."""
        self.h_obtained[h] = True
        if self.h_step[h] == self.n_types - 1:
            self.served[h] = True
            self.n_served += 1
        return self._r_delivery if self.h_left[h] > 0 else self._r_late_delivery

    def _advance_humans(self) -> None:
        """One tick of every human's sub-task timer; a human with its tool starts the next sub-task."""
        n_types = self.n_types
        h_left, h_step, h_obtained = self.h_left, self.h_step, self.h_obtained
        h_finished = self.h_finished
        for h in range(self.n_humans):
            if h_finished[h]:
                continue
            left = h_left[h] - 1
            h_left[h] = left
            if left <= 0 and h_obtained[h]:
                step = h_step[h]
                if step == n_types:
                    h_finished[h] = True
                else:
                    step += 1
                    h_step[h] = step
                    h_left[h] = self.subtask_ticks[h][step]
                    if step < n_types:
                        h_obtained[h] = False

    def _waiting(self, i: int) -> bool:
        """TurtleBot i is on Go-Tool at its table spot and has waited at least one tick."""
        return self.tb_act[i] == self.go_tool and self.tb_wp[i] == self.table_index and self.tb_waited[i] >= 1

    def _basket_full(self, i: int) -> bool:
        """With the ``basket_capacity`` option: TurtleBot i's basket holds as many tools as it can carry."""
        return self.basket_capacity is not None and sum(self.basket[i]) >= self.basket_capacity

    def _complete(self, a: int) -> float:
        """End the Fetch's macro-action ``a``; return its reward."""
        f = self.fetch
        if a < self.pass_offset:
            self.status[f] = SUCCEEDED
            return 0.0
        if a < self.search_offset:
            i = a - self.pass_offset
            failed, self.f_failed = self.f_failed, False
            if failed or not self._waiting(i) or (self.staged and self._fumbled()):
                self.status[f] = FAILED
                return self.rewards["failed_pass"]
            if self.staged:
                self.basket[i][self.staged.pop(0)] += 1
                self.staged_slots.pop(0)
            self.status[i] = SUCCEEDED
            self.tb_waited[i] = 0
            self.status[f] = SUCCEEDED
            return 0.0
        j = a - self.search_offset
        if len(self.staged) < self.staging_capacity and self.found[j] < self.per_type and not self._fumbled():
            self.staged_slots.append(self.free_slot())
            self.staged.append(j)
            self.found[j] += 1
            self.status[f] = SUCCEEDED
        else:
            self.status[f] = FAILED
        return 0.0

    def at_table_spot(self, i: int) -> bool:
        """TurtleBot i stands on its table spot (the Fetch's observation bit)."""
        spot = self.table_spots[i]
        return self.tb_x[i] == spot[0] and self.tb_y[i] == spot[1]

    def planning_copy(self) -> "Warehouse":
        """A fresh abstract world with the same parameters, for planning by simulation."""
        return copy.deepcopy(self)

    def _draw(self, a: int, key: tuple[int, ...] | None):
        """The calibrated (duration draw, success rate) of the Fetch's macro-action ``a`` with staging ``key``
        (Wait-M keeps its nominal tick), looked up once per key."""
        draws = self._draws[a]
        if key not in draws:
            name = self.action_names[self.fetch][a]
            at_least = self.calibration_min_count
            drawn = self.calibration.duration_sampler(name, *(key or ()), min_count=at_least) if a else None
            draws[key] = (drawn or (lambda rng, c=self.fetch_costs[a]: c),
                          self.calibration.success_rate(name, *(key or ()), min_count=at_least) if a else 1.0)
        return draws[key]

    def _fumbled(self) -> bool:
        """With a calibration: the Fetch's running macro-action fails as often as on the twin."""
        return self._f_success is not None and self.rng.random() >= self._f_success

    def free_slot(self) -> int:
        """The staging slot a Search-Tool places into: the lowest one no staged tool lies in (as on the twin)."""
        return next(k for k in range(self.staging_capacity) if k not in self.staged_slots)

    def staging_key(self, a: int) -> tuple[int, ...] | None:
        """``(slot, tools staged)`` for the Fetch's macro-action ``a`` starting now, and for a pass the tools
        already in the receiving basket; ``None`` if it moves no tool.

        A pass hands over the first staged tool, from its slot; a search that
        can succeed places its tool into :meth:`free_slot`.  On the twin the
        slot decides how far the arm reaches (slot 1 lies on TurtleBot 1's
        side), so calibrated durations are drawn per key; the receiving basket's
        load is kept in the key too, should a twin's passes depend on it (the
        TurtleBot 2's do not up to two tools: benchmarks/RESULTS.md)."""
        staged = len(self.staged)
        if self.pass_offset <= a < self.search_offset:
            return (self.staged_slots[0], staged, sum(self.basket[a - self.pass_offset])) if staged else None
        if a >= self.search_offset and staged < self.staging_capacity and self.found[a - self.search_offset] < self.per_type:
            return (self.free_slot(), staged)
        return None

    def _staged_counts(self) -> list[int]:
        counts = [0] * self.n_types
        for j in self.staged:
            counts[j] += 1
        return counts

    def observe(self, agent: int) -> np.ndarray:
        obs = np.zeros(self.obs_sizes[agent], np.float32)
        k = self.n_types
        if agent == self.fetch:
            obs[:k] = self._staged_counts()
            for i in range(self.n_tbs):
                if self.at_table_spot(i):
                    obs[k + i] = 1.0
            return obs
        wp = self.tb_wp[agent]
        obs[wp if wp != NONE else self._loc_size - 1] = 1.0
        base = self._loc_size
        if 0 <= wp < self.n_humans:
            obs[base + wp * self.n_subtasks + self.h_step[wp]] = 1.0
        base += self._human_size
        obs[base:base + k] = self.basket[agent]
        base += k
        if wp == NONE or wp >= self.go_tr:
            staged = len(self.staged)
            if staged:
                obs[base + staged - 1] = 1.0
        return obs

    def state(self) -> np.ndarray:
        width, height = self.map_size
        k = self.n_types
        out: list[float] = []
        for i in range(self.n_tbs):
            out += (self.tb_x[i] / width, self.tb_y[i] / height)
        out += (self.fetch_position[0] / width, self.fetch_position[1] / height)
        for basket in self.basket:
            out += basket
        out += self._staged_counts()
        hand = [0.0] * k
        passing = self.pass_offset <= self.f_act < self.search_offset
        if passing and self.status[self.fetch] == RUNNING and self.staged:
            hand[self.staged[0]] = 1.0
        out += hand
        out.append(self.f_left / self.f_cost)
        for h in range(self.n_humans):
            onehot = [0.0] * self.n_subtasks
            step = self.h_step[h]
            onehot[step] = 1.0
            out += onehot
            left = self.h_left[h]
            out.append(1.0 - left / self.subtask_ticks[h][step] if left >= 0 else -1.0)
        return np.array(out, np.float32)

    def succeeded(self) -> bool:
        return self.n_served == self.n_humans


# -- building from a scenario file ------------------------------------------------


def _point(fields: Fields, name: str) -> tuple[float, float]:
    value = fields.numbers(name, length=2)
    return (value[0], value[1])


def _points(fields: Fields, name: str, count: int | None = None) -> list[tuple[float, float]]:
    value = fields.points(name)
    if count is not None and len(value) != count:
        raise ScenarioFileError(
            f"{fields._where(name)} must have {count} entries (one per TurtleBot), got {len(value)}"
        )
    if not value:
        raise ScenarioFileError(f"{fields._where(name)} must not be empty")
    return value


def _ticks(fields: Fields, name: str, length: int) -> list[int]:
    values = fields.numbers(name, length=length)
    if not all(v == int(v) and v >= 1 for v in values):
        raise ScenarioFileError(f"{fields._where(name)} must hold whole numbers of ticks >= 1, got {values}")
    return [int(v) for v in values]


def parameters(scenario: Scenario) -> dict:
    """The :class:`Warehouse` constructor's arguments, read and checked from a scenario file."""
    f = scenario.fields
    path = scenario.path
    world = f.section("map")
    width, height = world.number("width"), world.number("height")
    if width <= 0 or height <= 0:
        raise ScenarioFileError(f"{path}: fields 'map.width' and 'map.height' must be positive")
    room_boundary = world.number("room_boundary_x")
    table = f.section("table")
    fetch = f.section("fetch")
    bots = f.section("turtlebots")
    tools = f.section("tools")
    tool_types = tools.get("types", list)
    if not tool_types or not all(isinstance(t, str) for t in tool_types):
        raise ScenarioFileError(f"{path}: field 'tools.types' must be a non-empty list of names")
    shops = f.sections("workshops")
    if not shops:
        raise ScenarioFileError(f"{path}: field 'workshops' must list at least one workshop")
    workshops = [_point(w, "waypoint") for w in shops]
    subtask_ticks = [_ticks(w, "human_subtask_ticks", len(tool_types) + 1) for w in shops]
    table_spots = _points(bots, "table_spots")
    starts = _points(bots, "starts", len(table_spots))
    speed = bots.number("speed")
    if speed <= 0:
        raise ScenarioFileError(f"{path}: field 'turtlebots.speed' must be positive, got {speed}")
    rew = f.section("rewards")
    rewards = {k: rew.number(k) for k in ("step", "delivery", "late_delivery_penalty", "failed_pass", "gamma")}
    if not 0.0 < rewards["gamma"] <= 1.0:
        raise ScenarioFileError(f"{path}: field 'rewards.gamma' must be in (0, 1], got {rewards['gamma']}")
    return dict(
        map_size=(width, height),
        fetch_position=_point(fetch, "position"),
        workshops=workshops,
        wait_spot=_point(bots, "tool_room_wait_spot"),
        table_spots=table_spots,
        starts=starts,
        subtask_ticks=subtask_ticks,
        tool_types=tool_types,
        per_type=tools.integer("per_type", minimum=1),
        speed=speed,
        go_tool_wait=bots.integer("go_tool_wait", minimum=1),
        search_ticks=fetch.integer("search_ticks", minimum=1),
        pass_ticks=fetch.integer("pass_ticks", minimum=1),
        wait_ticks=fetch.integer("wait_ticks", minimum=1),
        staging_capacity=fetch.integer("staging_capacity", minimum=1),
        rewards=rewards,
        horizon=f.section("horizon").integer("default", minimum=1),
        layout={
            "room_boundary_x": room_boundary,
            "table_centre": _point(table, "centre"),
            "table_size": _point(table, "size"),
        },
    )


def build(scenario: Scenario, options: dict) -> Warehouse:
    path = options.get("calibration")
    calibration = Calibration.load(path) if path else None
    if calibration is not None:
        _warn_if_stale(calibration, path)
    capacity = options.get("basket_capacity")
    if capacity is not None and capacity < 1:
        raise OptionError(f"option 'basket_capacity' must be at least 1 tool, got {capacity}")
    min_count = options.get("calibration_min_count")
    if min_count is not None and calibration is None:
        raise OptionError("option 'calibration_min_count' needs option 'calibration' (a file written by twin calibrate)")
    if min_count is not None and min_count < 1:
        raise OptionError(f"option 'calibration_min_count' must be at least 1 sample, got {min_count}")
    return Warehouse(**parameters(scenario), calibration=calibration, calibration_min_count=min_count or 1,
                     basket_capacity=capacity)


def options_digest(options: dict) -> str:
    """The calibration file's content in the scenario version (``+calibration.<digest>``): a policy trained on
    one file is checked against the file a later evaluation reads, which ``twin calibrate`` may have rewritten."""
    path = options.get("calibration")
    if not path:
        return ""
    try:
        return f"+calibration.{hashlib.sha256(Path(path).read_bytes()).hexdigest()[:8]}"
    except OSError:
        return ""  # build names the missing file


def _warn_if_stale(calibration: Calibration, path: str) -> None:
    """Training on durations of a twin that has since changed is allowed, but not silently."""
    now = calibration.twin_version_now()
    if now is not None and now != calibration.version:
        warnings.warn(f"{path} was measured on the twin version {calibration.version}; {calibration.scenario}'s "
                      f"twin is now {now}: re-run `twin calibrate {calibration.scenario}` for durations of "
                      f"today's twin", StaleCalibrationWarning, stacklevel=4)


# -- the scripted baseline ----------------------------------------------------------


class ScriptedPolicy:
    """A hand-written team plan that reads the world's state.

    The Fetch keeps the staging area stocked and passes a staged tool whenever
    a TurtleBot waits at its table spot.  The order in which it finds the tools
    (which human gets served first when the Fetch is the bottleneck) is chosen
    once, before the first decision, by trying every interleaving of the
    humans' tool sequences (thinned out for four humans) and the on-line
    earliest-due-first order on a copy of the world; the dynamics are
    deterministic, so the best trial is what the episode does.  A TurtleBot
    carries each basket tool to the most urgent human that needs that type
    next: at once if the human can take it now (after collecting one more staged
    tool when there is time to spare), else it waits at the workshop until the
    human can.  Without a deliverable tool it waits at its table spot; with
    ``pile`` it also waits there, while tools are staged or still to be found,
    until its basket holds ``pile`` tools.
    """

    def __init__(
        self, domain: Warehouse, spare: int = -8, hold: int = 1, plan: list[int] | None = None,
        choose_plan: bool = True, max_plans: int = 60, pile: int = 0,
    ) -> None:
        self.domain = domain
        self.spare = spare
        self.hold = hold
        self.pile = pile
        self.plan = plan
        self.choose_plan = choose_plan
        self.max_plans = max_plans

    def reset(self) -> None:
        pass

    # -- choosing the order in which the Fetch finds the tools -----------------------

    def candidate_plans(self) -> list[list[int] | None]:
        """Search orders to try: every order in which the humans' tool sequences can
        interleave (types only; thinned out evenly when there are too many), plus
        ``None``, the on-line earliest-due-first order."""
        d = self.domain
        n, k = d.n_humans, d.n_types
        plans: list[list[int]] = []

        def extend(prefix: list[int], counts: list[int]) -> None:
            if len(prefix) == n * k:
                plans.append(list(prefix))
                return
            for j in range(k):
                if counts[j] < n and (j == 0 or counts[j] < counts[j - 1]):
                    counts[j] += 1
                    prefix.append(j)
                    extend(prefix, counts)
                    prefix.pop()
                    counts[j] -= 1

        extend([], [0] * k)
        if len(plans) > self.max_plans:
            step = len(plans) / self.max_plans
            plans = [plans[int(q * step)] for q in range(self.max_plans)] + [plans[-1]]
        return [None, *plans]

    def _choose(self) -> None:
        """Try each candidate search order on a copy of the world; keep the best."""
        from twin.core import MacroEngine

        best, best_return = None, -math.inf
        for plan in self.candidate_plans():
            world = self.domain.planning_copy()
            engine = MacroEngine(world)
            trial = ScriptedPolicy(world, self.spare, self.hold, plan, choose_plan=False)
            decision = engine.reset(0)
            while not decision.done:
                decision = engine.step(trial.act(decision))
            score = engine.episode_return - (0.0 if world.succeeded() else 1e6)
            if score > best_return:
                best, best_return = plan, score
        self.plan = best
        self.choose_plan = False

    def _travel(self, i: int, a: int) -> int:
        """Ticks TurtleBot i needs to reach the target of its macro-action a."""
        d = self.domain
        tx, ty = d.targets[i][a]
        dist = round(math.hypot(tx - d.tb_x[i], ty - d.tb_y[i]), 2)
        return max(1, math.ceil(dist / d.speed - 1e-9))

    def _next_need(self, h: int) -> tuple[int, int] | None:
        """Human h's next tool not yet obtained and the ticks until it can take it (0 = now)."""
        d = self.domain
        k = d.h_step[h]
        if not d.h_obtained[h]:
            return k, 0
        if k + 1 < d.n_types:
            return k + 1, max(d.h_left[h], 1)
        return None

    def _search_order(self) -> list[int]:
        """Tool types still to be found, in plan order or by when they will be needed."""
        d = self.domain
        if self.plan is not None:
            seen = [0] * d.n_types
            order = []
            for k in self.plan:
                seen[k] += 1
                if seen[k] > d.found[k]:
                    order.append(k)
            return order
        needs = []
        for h in range(d.n_humans):
            for k in range(d.h_step[h], d.n_types):
                if not self._received(h, k):
                    needs.append((self._due(h, k), h, k))
        needs.sort()
        # tools found but not yet delivered cover the earliest needs of their type
        covered = [d.found[k] - sum(self._received(h, k) for h in range(d.n_humans)) for k in range(d.n_types)]
        order = []
        for _, _, k in needs:
            if covered[k] > 0:
                covered[k] -= 1
            else:
                order.append(k)
        return order

    def _due(self, h: int, k: int) -> int:
        """Ticks until human h needs tool k, if every earlier tool arrives in time."""
        d = self.domain
        due = d.h_left[h]
        for j in range(d.h_step[h] + 1, k + 1):
            due += d.subtask_ticks[h][j]
        return due

    def _received(self, h: int, k: int) -> bool:
        d = self.domain
        return d.h_step[h] > k or (d.h_step[h] == k and d.h_obtained[h])

    def _tool_eta(self, i: int) -> float:
        """Ticks until the Fetch could hand TurtleBot i a tool at its table spot (inf: none coming)."""
        d = self.domain
        f = d.fetch
        busy = d.f_left if d.status[f] == RUNNING else 0
        a = d.f_act if busy else 0
        staged = len(d.staged)
        if busy and d.search_offset <= a:
            j = a - d.search_offset
            if staged < d.staging_capacity and d.found[j] < d.per_type:
                staged += 1
        elif busy and d.pass_offset <= a < d.search_offset and a - d.pass_offset != i:
            staged -= 1
        ahead = sum(
            1 for j in range(d.n_tbs)
            if j != i and j < i and d.tb_act[j] == d.go_tool and d.status[j] == RUNNING and d.tb_waited[j] >= 1
        )
        if staged - ahead <= 0:
            return math.inf
        return busy + (ahead + 1) * d.fetch_costs[d.pass_offset]

    def act(self, decision) -> list[int]:
        if self.choose_plan:
            self._choose()
        d = self.domain
        actions = [int(a) if a >= 0 else 0 for a in decision.macro]
        waiting_next, arriving = [], []
        for i in range(d.n_tbs):
            if decision.ready[i]:
                actions[i] = self._turtlebot(i)
            if actions[i] != d.go_tool:
                continue
            if d.at_table_spot(i):
                if decision.ready[i] or d.tb_waited[i] >= 1:
                    waiting_next.append(i)
                else:
                    arriving.append(1)
            else:
                arriving.append(self._travel(i, d.go_tool))
        if decision.ready[d.fetch]:
            actions[d.fetch] = self._fetch(waiting_next, min(arriving, default=math.inf))
        return actions

    def _claimed(self, i: int) -> set[int]:
        """Humans another TurtleBot is already driving to with the tool they need next."""
        d = self.domain
        out = set()
        for j in range(d.n_tbs):
            h = d.tb_act[j]
            if j != i and h < d.n_humans and d.status[j] == RUNNING:
                need = self._next_need(h)
                if need is not None and d.basket[j][need[0]] > 0:
                    out.add(h)
        return out

    def _turtlebot(self, i: int) -> int:
        d = self.domain
        if d.status[d.fetch] == RUNNING and d.f_act == d.pass_offset + i:
            return d.go_tool  # a pass to this TurtleBot is under way: stay for it
        if sum(d.basket[i]) < self.pile and d.at_table_spot(i) and (
                d.staged or any(n < d.per_type for n in d.found)):
            return d.go_tool  # piling: wait for another tool while any is staged or still to be found
        claimed = self._claimed(i)
        by_type: dict[int, list[tuple[int, int, int, int]]] = {}
        for h in range(d.n_humans):
            need = self._next_need(h)
            if need is None or h in claimed or d.basket[i][need[0]] == 0:
                continue
            k, opens = need
            by_type.setdefault(k, []).append((opens, self._due(h, k), self._travel(i, h), h))
        # each tool in the basket serves the most urgent human that needs it next
        targets = []
        for k, cands in by_type.items():
            targets += sorted(cands, key=lambda c: c[1])[: d.basket[i][k]]
        at_spot = d.at_table_spot(i)
        eta = self._tool_eta(i) if at_spot else math.inf
        for group in ([t for t in targets if t[0] == 0], [t for t in targets if t[0] > 0]):
            if not group:
                continue
            slack = min((opens or due) - travel for opens, due, travel, _ in group)
            if slack > eta + self.spare:
                return d.go_tool
            return self._route(group)
        return d.go_tool

    def _route(self, group: list[tuple[int, int, int, int]]) -> int:
        """The nearest target that keeps the others on time, else the most urgent."""
        d = self.domain
        for _, _, travel, h in sorted(group, key=lambda g: (g[2], g[1])):
            wx, wy = d.workshops[h]
            ok = True
            for _, due2, _, h2 in group:
                if h2 != h:
                    hop = round(math.hypot(d.workshops[h2][0] - wx, d.workshops[h2][1] - wy), 2)
                    ok = ok and due2 - travel - math.ceil(hop / d.speed) >= 0
            if ok:
                return h
        return min(group, key=lambda g: g[1] - g[2])[3]

    def _fetch(self, waiting: list[int], arriving: float) -> int:
        d = self.domain
        if d.staged and waiting:
            return d.pass_offset + waiting[0]
        if d.staged and arriving <= self.hold:
            return 0
        if len(d.staged) < d.staging_capacity:
            for k in self._search_order():
                if d.found[k] < d.per_type:
                    return d.search_offset + k
        return 0


def scripted_policy(domain: Warehouse) -> ScriptedPolicy:
    return ScriptedPolicy(domain)


def stocked_policy(domain: Warehouse) -> ScriptedPolicy:
    """The scripted team with a Fetch that never holds a staged tool for an arriving TurtleBot: it searches
    whenever a slot is free, so its passes also start with both slots full and from slot 1 (calibration)."""
    return ScriptedPolicy(domain, hold=0)


def piling_policy(domain: Warehouse) -> ScriptedPolicy:
    """The stocked team with TurtleBots that stay at the table until three tools lie in their basket (while
    there are more), so passes also land on piles (calibration)."""
    return ScriptedPolicy(domain, hold=0, pile=3)
