"""Warehouse Tool Delivery on the physics twin (SPEC §2, §4; issue 5).

:class:`WarehouseTwin` is the abstract :class:`~twin.domains.warehouse.Warehouse`
with MuJoCo dynamics: the same agents, macro-action indices, observation and
state layouts, rewards, horizon and gamma, for every warehouse scenario file
with a ``[physics]`` table.  It keeps the abstract domain's books (positions,
last waypoints, baskets, staging, humans) and refills them from the physical
state after every tick, so the abstract observation and state code — and the
scripted policy, which reads those books — run unchanged on it.

* One abstract tick is ``[physics] tick_seconds`` of simulated time, i.e.
  ``team.tick_control`` control periods of the robots' controllers
  (:class:`controllers.warehouse.WarehouseTeam`).  After every control period
  the callables in ``control_listeners`` are called (e.g. a 3-D recorder).
* A macro-action is the team's controller for it and ends on the tick the
  controller ends (succeeded / failed / timed out, the core's statuses).
* Read from the physics each tick: TurtleBot poses (a TurtleBot's last
  waypoint is the target of its macro-action once it is within
  ``AT_WAYPOINT`` of where that macro-action stops: the waypoint, or the
  free point beside it when another robot occupies it —
  ``WarehouseTeam.berth``; abstract TurtleBots may share a waypoint), the tools in each basket, the staged tools (the
  team's staging list, tools that are still in their slot, and their slots), the tools taken
  from the supply stacks (``found``), which TurtleBot stands beside the table
  (``team.at_spot``), the Fetch's progress (nominal ticks left of its
  macro-action).
* Humans keep the abstract sub-task timers.  When a TurtleBot stands still at
  workshop i's waypoint with the tool human i needs next in its basket, the
  human takes it (also from a TurtleBot stopped beside the waypoint because
  another one occupies it): the tool is moved (``arena.move_tool``, logged in ``log``)
  onto the floor behind the human, where it stays; reward ``delivery`` (plus
  ``late_delivery_penalty`` if the human was waiting).  A Pass-to-M that does
  not succeed costs ``failed_pass``; every tick costs ``step``.
* Pass-to-M(i) keeps the abstract precondition physically: it succeeds only
  if TurtleBot i waits at its table spot at the end of the pass's first tick
  and on until the tool lies in its basket (on top of any tools already
  there); otherwise the Fetch puts the tool back in its slot.  The
  TurtleBot's Go-Tool ends on the tick the pass succeeds, and the Fetch's arm
  macro-actions (Search-Tool, Pass-to-M) last at least their nominal ticks,
  so a nominal-trained policy meets the Fetch's abstract schedule
  (``WarehouseTeam``, ``controllers/warehouse.py``).
* A physics fault (:class:`~controllers.protocol.PhysicsFault`: MuJoCo's NaN /
  divergence warnings, or a non-finite state) *terminates* the episode: the
  world cannot go on, and a learner should not bootstrap from a broken state.
  ``infos[a]["physics_fault"]`` holds the message (``None`` otherwise); the
  books keep the last sound state, so the final observations stay meaningful.
* ``infos[a]["sim_time"]`` is the simulated time in seconds.
* Options: ``mobile`` and ``arm`` (robot registry names, default the
  scenario's ``[physics]`` ones) and ``timestep`` (s per MuJoCo step, at most
  the control period; for experiments).
* The arena is compiled once per domain; ``reset`` restacks the tools with a
  jitter within their slots (``TOOL_JITTER``, ``TOOL_YAW_JITTER``, the ranges
  the controllers were validated on in ``benchmarks/controller_reliability.py``)
  and builds a fresh team whose planners are seeded — both drawn from the
  domain's rng, so the same seed gives the same episode.
"""

from __future__ import annotations

import copy
import math

import numpy as np

from controllers.protocol import PhysicsFault, Status
from controllers.warehouse import ToolInfo, WarehouseTeam
from twin import arena as arenas
from twin.core import FAILED, RUNNING, SUCCEEDED, TIMED_OUT
from twin.domains import warehouse
from twin.domains.warehouse import Warehouse
from twin.registry import OptionError
from twin.scenario import Scenario

VERSION = 1
OPTIONS: dict[str, type] = {"mobile": str, "arm": str, "timestep": float}

TOOL_JITTER = 0.015  # m, uniform per axis, each tool within its supply slot at reset
TOOL_YAW_JITTER = 0.15  # rad
AT_WAYPOINT = 0.15  # m: a TurtleBot this close to its macro-action's target has reached it
STILL_SPEED, STILL_TURN = 0.05, 0.2  # m/s, rad/s: a TurtleBot standing still (as team.at_spot)
BENCH_DISTANCE = 0.3  # m behind a human: where the tools it took lie
BENCH_SPACING = 0.15  # m between those tools

_STATUS = {Status.SUCCEEDED: SUCCEEDED, Status.FAILED: FAILED, Status.TIMED_OUT: TIMED_OUT}


class WarehouseTwin(Warehouse):
    """The Fetch arm and TurtleBots of a warehouse scenario in MuJoCo, with scripted humans."""

    def __init__(self, scenario: Scenario, mobile: str | None = None, arm: str | None = None, **physics) -> None:
        params = warehouse.parameters(scenario)
        super().__init__(**params)
        self._abstract = Warehouse(**params)
        self.arena: arenas.Arena = arenas.build(scenario, mobile=mobile, arm=arm, reset=False, **physics)
        cfg = self.arena.config
        self.table_spots = list(cfg.table_spots)
        self.starts = list(self.arena.layout.starts)
        self.fetch_position = tuple(cfg.fetch_position)
        self.benches = [_bench(w, h) for w, h in zip(self.workshops, self.arena.layout.humans)]
        self.team: WarehouseTeam | None = None
        self.control_listeners: list = []
        self.log: list[str] = []
        self.fault: str | None = None
        self.sim_time = 0.0

    # -- the Domain hooks ---------------------------------------------------------------------

    def reset(self) -> None:
        super().reset()
        seed = self.rng.getrandbits(31)
        self.arena.reset(np.random.default_rng(seed), jitter=TOOL_JITTER, yaw_jitter=TOOL_YAW_JITTER)
        self.team = self.arena.team(seed=seed % 1_000_003, ik=self.team.manip.ik if self.team else None)
        self.fault = None
        self.log = []
        self.with_humans: dict[str, int] = {}  # tool name -> the human who took it
        self._read_physics()

    def start(self, agent: int, action: int) -> None:
        super().start(agent, action)
        self.team.start(agent, action)

    def tick(self) -> tuple[float, bool]:
        reward = self._r_step
        team = self.team
        data = self.arena.data
        try:
            for _ in range(team.tick_control):
                team.tick()
                for listener in self.control_listeners:
                    listener()
            if not (np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()):
                raise PhysicsFault(f"physics fault at t={data.time:.3f}s: non-finite state")
        except PhysicsFault as exc:
            self.fault = str(exc)
            self.log.append(self.fault)
            return reward, True
        reward += self._deliveries()
        self._read_physics()
        status = self.status
        for agent in range(self.n_tbs + 1):
            if status[agent] == RUNNING and team.status(agent) is not Status.RUNNING:
                status[agent] = _STATUS[team.status(agent)]
                if agent == self.fetch and self.pass_offset <= self.f_act < self.search_offset and status[agent] != SUCCEEDED:
                    reward += self.rewards["failed_pass"]
        self._advance_humans()
        return reward, self.n_served == self.n_humans

    def at_table_spot(self, i: int) -> bool:
        return self._at_spot[i]

    def info(self, agent: int) -> dict:
        return {"sim_time": self.sim_time, "physics_fault": self.fault}

    def planning_copy(self) -> Warehouse:
        """The abstract world of the same scenario (planning by simulation stays abstract)."""
        return copy.deepcopy(self._abstract)

    # -- physical state -------------------------------------------------------------------------

    def _read_physics(self) -> None:
        """Refill the abstract books from the physical state."""
        team = self.team
        tc = team.tick_control
        for i, bot in enumerate(team.bots):
            x, y, _ = bot.pose()
            self.tb_x[i], self.tb_y[i] = x, y
            a = self.tb_act[i]
            goal = team.goals[i]
            if goal is not None and math.dist((x, y), goal) < AT_WAYPOINT:
                self.tb_wp[i] = a
            go = team.go_tools[i]
            waiting = team.controllers[i] is go and go.status is Status.RUNNING and go.waiting
            self.tb_waited[i] = math.ceil(go.waited / tc) if waiting else 0
            self.basket[i] = team.basket_counts(i)
        self._at_spot = [team.at_spot(i) for i in range(self.n_tbs)]
        self.staged = [tool.type for tool, _ in team.staged]
        self.staged_slots = [slot for _, slot in team.staged]
        self.found = [self.per_type - len(team.supply_tools(j)) for j in range(self.n_types)]
        fetch = team.controllers[self.fetch]
        if fetch is not None and fetch.status is Status.RUNNING:
            self.f_left = max(0.0, self.fetch_costs[self.f_act] - fetch.ticks / tc)
        else:
            self.f_left = 0
        self.f_cost = self.fetch_costs[self.f_act]
        self.sim_time = self.arena.sim.time

    def _standing_at_workshop(self, i: int) -> int | None:
        bot = self.team.bots[i]
        x, y, _ = bot.pose()
        v, w = bot.speed()
        if abs(v) >= STILL_SPEED or abs(w) >= STILL_TURN:
            return None
        for h, point in enumerate(self.workshops):
            if math.dist((x, y), point) < AT_WAYPOINT:
                return h
        a, goal = self.tb_act[i], self.team.goals[i]
        if a < self.n_humans and goal is not None and math.dist((x, y), goal) < AT_WAYPOINT:
            return a  # stopped beside workshop a's waypoint, which another robot occupies
        return None

    def _deliveries(self) -> float:
        """Each human takes the tool it needs next from a TurtleBot standing at its waypoint."""
        reward = 0.0
        for i, bot in enumerate(self.team.bots):
            h = self._standing_at_workshop(i)
            if h is None or self.h_obtained[h] or self.h_step[h] >= self.n_types:
                continue
            tool = next((t for t in self.team.tools_in(bot) if t.type == self.h_step[h]), None)
            if tool is not None:
                self._take(h, i, tool)
                reward += self._hand_over(h)
        return reward

    def _take(self, h: int, i: int, tool: ToolInfo) -> None:
        (bx, by), (dx, dy) = self.benches[h]
        k = sum(1 for owner in self.with_humans.values() if owner == h) - 1
        self.arena.move_tool(tool, bx + k * BENCH_SPACING * dx, by + k * BENCH_SPACING * dy, 0.0005)
        self.with_humans[tool.name] = h
        self.log.append(f"t={self.arena.sim.time:.2f}s human_{h} took {tool.name} from turtlebot_{i}")

    def tool_locations(self) -> dict[str, str]:
        """Where each tool is, from the physics: supply, staging, gripper, basket_<i>, human_<h> or elsewhere."""
        team = self.team
        lay = self.arena.layout
        data = self.arena.data
        out = {}
        in_supply = {t.name for j in range(self.n_types) for t in team.supply_tools(j)}
        in_basket = {t.name: i for i, bot in enumerate(team.bots) for t in team.tools_in(bot)}
        for tool in lay.tools:
            p = data.xpos[tool.body]
            if tool.name in in_supply:
                out[tool.name] = "supply"
            elif team.manip.held is tool:
                out[tool.name] = "gripper"
            elif tool.name in in_basket:
                out[tool.name] = f"basket_{in_basket[tool.name]}"
            elif any(team.in_slot(tool, k) for k in range(len(lay.staging_slots))):
                out[tool.name] = "staging"
            elif tool.name in self.with_humans and p[2] < 0.05 and _near_bench(p, self.benches[self.with_humans[tool.name]]):
                out[tool.name] = f"human_{self.with_humans[tool.name]}"
            else:
                out[tool.name] = "elsewhere"
        return out


def _bench(waypoint: tuple[float, float], human: tuple[float, float]):
    """The spot behind a human (away from its waypoint) and the direction along which its tools line up."""
    ux, uy = human[0] - waypoint[0], human[1] - waypoint[1]
    norm = math.hypot(ux, uy) or 1.0
    ux, uy = ux / norm, uy / norm
    return (human[0] + BENCH_DISTANCE * ux, human[1] + BENCH_DISTANCE * uy), (-uy, ux)


def _near_bench(p, bench, reach: float = 0.6) -> bool:
    (bx, by), _ = bench
    return math.hypot(p[0] - bx, p[1] - by) < reach


def scene_files(scenario: Scenario, options: dict) -> list:
    """The scene files the twin's arena is composed from, for the robots ``options`` choose."""
    return arenas.scene_files(scenario, mobile=options.get("mobile"), arm=options.get("arm"))


def build(scenario: Scenario, options: dict) -> WarehouseTwin:
    physics = {name: options[name] for name in ("timestep",) if name in options}
    control_period = arenas.physics_config(scenario).control_period
    if "timestep" in physics and not 0 < physics["timestep"] <= control_period:
        raise OptionError(f"option 'timestep' must be in (0, {control_period}] s (the control period), "
                          f"got {physics['timestep']}")
    return WarehouseTwin(scenario, mobile=options.get("mobile"), arm=options.get("arm"), **physics)
