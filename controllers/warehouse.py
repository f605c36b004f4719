"""Warehouse macro-actions as controllers (SPEC §4), on top of navigation and manipulation.

TurtleBot: ``Go-W(i)``, ``Go-TR``, ``Go-Tool``.  Fetch: ``Wait-M``,
``Pass-to-M(i)``, ``Search-Tool(j)`` — the macro-action indices of the abstract
domain (:mod:`twin.domains.warehouse`).  Each is a
:class:`~controllers.protocol.Controller` with a tick budget, so every
macro-action ends.  They read the arena through :class:`WarehouseLayout`
(plain data filled by ``twin.arena``) and the physical state of the scene.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from controllers.navigation import Map2D


@dataclass
class ToolInfo:
    """One tool in the scene: its free body, grasp site, type and size."""

    name: str
    type: int
    type_name: str
    body: int  # the body with the tool's geoms (frame = the tool's frame)
    joint: int  # its free joint
    grasp_site: int
    height: float
    half_extent: float  # footprint radius about the tool's origin
    geoms: list[int] = field(default_factory=list)
    bodies: list[int] = field(default_factory=list)


@dataclass
class WarehouseLayout:
    """Where things are in a warehouse arena (world frame, metres)."""

    map: Map2D
    workshops: list[tuple[float, float]]
    wait_spot: tuple[float, float]
    table_spots: list[tuple[float, float]]
    starts: list[tuple[float, float]]
    supply: list[tuple[float, float, float]]  # per tool type: x, y, yaw of its stack
    staging_slots: list[tuple[float, float]]
    table_z: float
    table_rect: tuple[float, float, float, float]
    tool_types: list[str]
    tools: list[ToolInfo]
    tick_seconds: float
    humans: list[tuple[float, float]]
    table_geom: int = -1


BERTH_REACH = 0.8  # m: how far beside an occupied waypoint a TurtleBot may stop instead
GIVE_WAY_DISTANCE = 0.8  # m between the centres of two TurtleBots below which one stands for the other
AHEAD = 0.5  # cos 60 degrees: a robot within 60 degrees of one's heading is ahead of it
PASS_SPEED = 1.6  # the arm's Cartesian speeds in a pass, relative to the manipulator's: a pass fits its 4 ticks


# -- macro-action controllers -------------------------------------------------------------------

import math  # noqa: E402

import numpy as np  # noqa: E402

from controllers.handles import Arm, MobileBase  # noqa: E402
from controllers.manipulation import ArmIK, Manipulator, PickPlace, Place  # noqa: E402
from controllers.navigation import Navigator  # noqa: E402
from controllers.protocol import Controller, Sim, Status  # noqa: E402


class Hold(Controller):
    """Keep still for the whole budget, then succeed (Wait-M; an idle Search-Tool ends ``failed``)."""

    def __init__(self, sim: Sim, hold, result: Status = Status.SUCCEEDED) -> None:
        super().__init__(sim)
        self.hold = hold
        self.result = result

    def _start(self, goal) -> Status | None:
        self.reason = goal if isinstance(goal, str) else ""
        return None

    def _step(self) -> Status:
        self.hold()
        if self.ticks >= self.budget:
            return self.result
        return Status.RUNNING

    def _hold(self) -> None:
        self.hold()


class GoTool(Controller):
    """Drive to the table spot, then wait there until the Fetch's pass to it ends (or the wait runs out).

    As in the abstract domain, the Go-Tool ends on the tick the pass succeeds
    (:meth:`release`, called by the pass), not when the tool lands: the
    TurtleBot stays while the gripper leaves its basket.
    """

    def __init__(self, sim: Sim, nav: Navigator, bot: MobileBase) -> None:
        super().__init__(sim)
        self.nav, self.bot = nav, bot
        self.waiting = False
        self.kept = False

    def _start(self, goal) -> Status | None:
        spot, self.wait_ticks = goal
        self.spot = spot
        self.waiting = False
        self.kept = False
        self.waited = 0
        x, y, _ = self.bot.pose()
        if math.dist((x, y), spot) < 0.08:
            self.waiting = True
            self.bot.stop()
            return None
        self.nav.start((spot[0], spot[1], 0.04), max(1, self.budget - self.wait_ticks))
        if self.nav.status is not Status.RUNNING:
            return self.fail(self.nav.reason)
        return None

    def _step(self) -> Status:
        if not self.waiting:
            status = self.nav.step()
            if status is Status.SUCCEEDED:
                self.waiting = True
            elif status is not Status.RUNNING:
                self.reason = self.nav.reason
                return Status.FAILED if status is Status.FAILED else Status.TIMED_OUT
            return Status.RUNNING
        self.bot.stop()
        self.waited += 1
        if self.waited >= self.wait_ticks and not self.kept:
            self.reason = "no tool was passed while waiting"
            return Status.TIMED_OUT
        return Status.RUNNING

    def keep(self) -> None:
        """Wait on until released: a tool is in the basket and the Fetch's pass is finishing."""
        self.kept = True

    def release(self) -> None:
        """End the wait now, succeeded: the Fetch's pass to this robot succeeded (with a tool or, if none was
        staged, without)."""
        if self.status is Status.RUNNING:
            self._finish(Status.SUCCEEDED, "")

    def unkeep(self) -> None:
        """The pass ended without succeeding: the wait runs out as usual."""
        self.kept = False

    def _stop(self) -> None:
        if self.nav.status is Status.RUNNING:
            self.nav.cancel()
        self.bot.stop()

    def _hold(self) -> None:
        self.bot.stop()


class WarehouseTeam:
    """The warehouse's robots and their macro-actions (indices as in the abstract domain).

    ``start(agent, action)`` starts a macro-action; ``tick()`` steps every
    robot's controller once and advances the physics by one control period.
    Agents: TurtleBots ``0 .. m-1``, then the Fetch ``m``.
    """

    def __init__(
        self,
        sim: Sim,
        layout: WarehouseLayout,
        bots: list[MobileBase],
        arm: Arm,
        arm_mjcf,
        welds: dict[int, int],
        *,
        search_ticks: int = 6,
        pass_ticks: int = 4,
        wait_ticks: int = 1,
        go_tool_wait: int = 10,
        budget_factor: float = 3.0,
        seed: int = 0,
        arm_reach: float = 1.0,
        ik: ArmIK | None = None,
    ) -> None:
        self.sim, self.layout, self.bots, self.arm = sim, layout, bots, arm
        self.n_bots = m = len(bots)
        self.n_humans = len(layout.workshops)
        self.n_types = len(layout.tool_types)
        self.search_ticks, self.pass_ticks, self.wait_ticks = search_ticks, pass_ticks, wait_ticks
        self.go_tool_wait = go_tool_wait
        self.budget_factor = budget_factor
        self.tick_control = max(1, round(layout.tick_seconds / sim.control_dt))  # control ticks per abstract tick
        m_ = arm.model
        top = layout.table_geom
        obstacles = [(np.array(m_.geom_pos[top]) + np.array(sim.data.xpos[m_.geom_bodyid[top]]), np.array(m_.geom_size[top]))]
        self.manip = Manipulator(sim, arm, arm_mjcf, obstacles, welds=welds, reach=arm_reach, ik=ik)
        self.manip.sync()
        self._hold_arm = self.manip.hold
        self.navs = []
        for i, bot in enumerate(bots):
            others = [b for b in bots if b is not bot]
            nav = Navigator(sim, bot, layout.map, others=lambda o=others: [(*b.pose()[:2], b.params.radius) for b in o],
                            seed=seed * 1000 + i * 100, stops=lambda i=i: self.stops(i),
                            give_way=lambda i=i: self.give_way(i))
            self.navs.append(nav)
        self.go_tools = [GoTool(sim, nav, bot) for nav, bot in zip(self.navs, bots)]
        self.controllers: list[Controller | None] = [None] * (m + 1)
        self.actions = [-1] * (m + 1)
        self.staged: list[tuple[ToolInfo, int]] = []  # (tool, slot), first staged first
        self.pass_target: int | None = None
        self.goals: list[tuple[float, float] | None] = [None] * m  # where each TurtleBot's macro-action stops
        self._tool_bodies = np.array([t.body for t in layout.tools], dtype=int)
        self._tool_trees = [int(m_.body_treeid[t.body]) for t in layout.tools]
        self._tool_dofs = [int(m_.jnt_dofadr[t.joint]) for t in layout.tools]
        self._tree_awake, self._qvel = sim.data.tree_awake, sim.data.qvel  # MjData's buffers never move
        self._tool_xpos = [sim.data.xpos[t.body] for t in layout.tools]  # each tool's position, a view kept
        # How high above its floor a tool in a basket may lie: on a pile of every other tool (abstract baskets have
        # no capacity, and a pile rises above the walls; a fixed window declared a tool on a tall pile outside).
        self.pile_height = sum(t.height for t in layout.tools)
        self.log: list[str] = []

    # -- indices ---------------------------------------------------------------------------------

    @property
    def fetch(self) -> int:
        return self.n_bots

    def action_names(self, agent: int) -> list[str]:
        if agent < self.n_bots:
            return [f"Go-W{i}" for i in range(self.n_humans)] + ["Go-TR", "Go-Tool"]
        return ["Wait-M"] + [f"Pass-to-M{i}" for i in range(self.n_bots)] + [f"Search-Tool{j}" for j in range(self.n_types)]

    # -- physical state ------------------------------------------------------------------------

    def tools_in(self, bot: MobileBase) -> list[ToolInfo]:
        """Tools lying in a robot's basket (not the one still in the gripper)."""
        inside = bot.in_basket_many(self.sim.data.xpos[self._tool_bodies], height=self.pile_height)
        held = self.manip.held
        return [t for t, yes in zip(self.layout.tools, inside) if yes and t is not held]

    def basket_counts(self, i: int) -> list[int]:
        out = [0] * self.n_types
        for t in self.tools_in(self.bots[i]):
            out[t.type] += 1
        return out

    def staged_counts(self) -> list[int]:
        out = [0] * self.n_types
        for t, _ in self.staged:
            out[t.type] += 1
        return out

    def waiting(self, i: int) -> bool:
        """TurtleBot i is waiting at its table spot (the abstract precondition of a pass to it, SPEC §3).

        Its Go-Tool stands at the spot and has waited; one that timed out on this tick counts (as in the
        abstract domain: the TurtleBot may take Go-Tool again at the next decision point, still waiting)."""
        go = self.go_tools[i]
        if self.controllers[i] is not go or not go.waiting:
            return False
        return (go.status is Status.RUNNING and go.waited >= 1) or go.status is Status.TIMED_OUT

    def stops(self, i: int, near: float = 0.6) -> list[tuple[float, float, float]]:
        """Where the other TurtleBots stand or are about to stop, as discs (x, y, radius): the goals of those
        within ``near`` of theirs (a TurtleBot that has since come to stop at its hand-over spot — warehouse-single's
        lie 0.48 m apart — is driven around, not pushed off it), and where those giving way stand."""
        out = []
        for j, bot in enumerate(self.bots):
            goal = self.goals[j]
            if j == i:
                continue
            x, y, _ = bot.pose()
            if goal is not None and math.dist((x, y), goal) < near:
                out.append((goal[0], goal[1], bot.params.radius))
            elif self.navs[j].giving_way:
                out.append((x, y, bot.params.radius))
        return out

    def give_way(self, i: int) -> bool:
        """Whether TurtleBot i stands this tick for another driving within ``GIVE_WAY_DISTANCE`` ahead of it: a
        follower stands for the robot in front, and of two driving at each other the higher index stands (the
        other then plans around it, :meth:`stops`)."""
        x, y, th = self.bots[i].pose()
        for j, other in enumerate(self.bots):
            if j == i or not self._driving(j):
                continue
            ox, oy, oth = other.pose()
            if math.dist((x, y), (ox, oy)) > GIVE_WAY_DISTANCE or not _ahead(th, ox - x, oy - y):
                continue
            if j > i and _ahead(oth, x - ox, y - oy):
                continue  # head-on: the lower index has the way
            return True
        return False

    def _driving(self, j: int) -> bool:
        nav = self.navs[j]
        return nav.status is Status.RUNNING and not nav.giving_way and self.controllers[j] in (nav, self.go_tools[j])

    def at_spot(self, i: int, tol: float = 0.12) -> bool:
        x, y, _ = self.bots[i].pose()
        v, w = self.bots[i].speed()
        return math.dist((x, y), self.layout.table_spots[i]) < tol and abs(v) < 0.05 and abs(w) < 0.2

    def slot_free(self, k: int) -> bool:
        sx, sy = self.layout.staging_slots[k]
        d = self.sim.data
        for t in self.layout.tools:
            p = d.xpos[t.body]
            if math.hypot(p[0] - sx, p[1] - sy) < 0.12 and abs(p[2] - self.layout.table_z) < 0.05:
                return False
        return all(slot != k for _, slot in self.staged)

    def in_slot(self, tool: ToolInfo, k: int) -> bool:
        """Whether a tool lies flat in staging slot k on the table."""
        sx, sy = self.layout.staging_slots[k]
        p = self.sim.data.xpos[tool.body]
        return math.hypot(p[0] - sx, p[1] - sy) < 0.06 and abs(p[2] - self.layout.table_z) < 0.02

    def supply_tools(self, j: int) -> list[ToolInfo]:
        """Tools of type j still in their supply stack, top first."""
        x, y, _ = self.layout.supply[j]
        d = self.sim.data
        out = [t for t in self.layout.tools if t.type == j and math.hypot(d.xpos[t.body][0] - x, d.xpos[t.body][1] - y) < 0.06
               and d.xpos[t.body][2] > self.layout.table_z - 0.01 and self.manip.held is not t]
        return sorted(out, key=lambda t: -d.xpos[t.body][2])

    # -- macro-actions -------------------------------------------------------------------------

    def start(self, agent: int, action: int) -> Status:
        """Start ``action`` for ``agent``; returns its status (it may end at once)."""
        names = self.action_names(agent)
        if not 0 <= action < len(names):
            raise ValueError(f"agent {agent}: no macro-action {action} (has {names})")
        old = self.controllers[agent]
        if old is not None and old.status is Status.RUNNING:
            old.cancel("preempted")
        self.actions[agent] = action
        if agent < self.n_bots:
            ctrl, goal, budget = self._turtlebot(agent, action)
        else:
            ctrl, goal, budget = self._fetch(action)
        self.controllers[agent] = ctrl
        ctrl.start(goal, budget)
        return ctrl.status

    def _seconds(self, s: float) -> int:
        return max(1, math.ceil(s / self.sim.control_dt))

    def _turtlebot(self, i: int, a: int):
        bot, nav = self.bots[i], self.navs[i]
        lay = self.layout
        x, y, _ = bot.pose()
        if a < self.n_humans or a == self.n_humans:
            target = self.berth(i, lay.workshops[a] if a < self.n_humans else lay.wait_spot)
            self.goals[i] = target
            dist = math.dist((x, y), target)
            budget = self._seconds(10.0 + self.budget_factor * dist / bot.params.max_speed)
            return nav, (target[0], target[1], 0.05), budget
        spot = lay.table_spots[i]
        self.goals[i] = spot
        dist = math.dist((x, y), spot)
        wait = self.go_tool_wait * self.tick_control
        budget = self._seconds(10.0 + self.budget_factor * dist / bot.params.max_speed) + wait
        return self.go_tools[i], (spot, wait), budget

    def berth(self, i: int, point: tuple[float, float]) -> tuple[float, float]:
        """Where TurtleBot i stops for a waypoint: the waypoint, or the nearest free point beside it.

        Abstract TurtleBots may share a waypoint; physical ones cannot, so a
        robot sent to a waypoint another robot occupies stops beside it (within
        ``BERTH_REACH``) instead of failing at once."""
        nav = self.navs[i]
        others = list(nav.others())
        if nav.planner.valid(point[0], point[1], others) or not nav.planner.valid(point[0], point[1]):
            return point
        return nav.planner.escape(point, others, reach=BERTH_REACH) or point

    def _fetch(self, a: int):
        nominal = self.tick_control
        if a == 0:
            return Hold(self.sim, self._hold_arm), None, self.wait_ticks * nominal
        if a <= self.n_bots:
            return self._pass(a - 1)
        return self._search(a - 1 - self.n_bots)

    def _search(self, j: int):
        budget = int(self.budget_factor * self.search_ticks * self.tick_control)
        idle = self.search_ticks * self.tick_control
        free = [k for k in range(len(self.layout.staging_slots)) if self.slot_free(k)]
        if len(self.staged) >= len(self.layout.staging_slots) or not free:
            return Hold(self.sim, self._hold_arm, Status.FAILED), "staging area full", idle
        tools = self.supply_tools(j)
        if not tools:
            return Hold(self.sim, self._hold_arm, Status.FAILED), f"no {self.layout.tool_types[j]} left", idle
        tool, slot = tools[0], free[0]
        sx, sy = self.layout.staging_slots[slot]
        bx, by = self.arm.base_pose()[0][:2]
        phi = math.atan2(sy - by, sx - bx)
        goal = PickPlace(tool, Place(sx, sy, self.layout.table_z, yaw=phi), carry_height=self.carry_height())
        return _Staging(self, tool, slot, idle), goal, budget

    def carry_height(self) -> float:
        """End-effector height for carrying: a held tool clears every stack on the table."""
        d = self.sim.data
        lay = self.layout
        top = lay.table_z
        for t in lay.tools:
            if self.manip.held is t:
                continue
            p = d.xpos[t.body]
            x0, y0, x1, y1 = lay.table_rect
            if x0 <= p[0] <= x1 and y0 <= p[1] <= y1:
                top = max(top, p[2] + t.height)
        return max(top + 0.09, lay.table_z + 0.2)

    def basket_stack(self, bot: MobileBase) -> float:
        """How high the tools already in a basket reach above its floor (0 when it is empty)."""
        floor = float(bot.basket_frame()[0][2])
        d = self.sim.data
        return max((float(d.xpos[t.body][2]) - floor + t.height for t in self.tools_in(bot)), default=0.0)

    def _pass(self, i: int):
        nominal = self.pass_ticks * self.tick_control
        budget = int(self.budget_factor * nominal)
        self.staged = [(t, k) for t, k in self.staged if self.in_slot(t, k)]  # forget tools that left their slot
        if not self.staged:
            return _EmptyPass(self, i), None, nominal
        tool, slot = self.staged[0]
        ctrl = _Passing(self, tool, slot, i, nominal)
        bot = self.bots[i]
        lay = self.layout
        sx, sy = lay.staging_slots[slot]
        bx, by = self.arm.base_pose()[0][:2]
        back = Place(sx, sy, lay.table_z, yaw=math.atan2(sy - by, sx - bx))
        basket_z = float(bot.basket_frame()[0][2])  # height of the basket floor (the robot stands on the floor)
        stack = [0.0]  # how high the basket's tools reach, when the place was chosen

        def place() -> Place:
            pos, rot = bot.basket_frame()
            if math.dist(pos[:2], lay.table_spots[i]) > 0.4:  # no robot there: aim at the hand-over spot
                pos = np.array([*lay.table_spots[i], basket_z])
            byaw = math.atan2(rot[1, 0], rot[0, 0])
            stack[0] = self.basket_stack(bot)

            def yaw(rel: float) -> list[float]:  # the tool aligned with the basket walls, any of four ways
                return [byaw + k * math.pi / 2 - rel for k in range(4)]

            # released 3 cm above the basket floor, or above the tools already in it (abstract baskets have no
            # capacity): the palm stays above the basket's walls
            return Place(float(pos[0]), float(pos[1]), float(pos[2]) + stack[0] + 0.03, yaw=yaw, tolerance=0.012)

        def release_ok() -> bool:
            d = self.sim.data
            p = d.xpos[tool.body]
            v, w = bot.speed()
            pos, rot = bot.basket_frame()
            ok = bool(bot.in_basket(p, margin=0.03, height=stack[0] + 0.08) and abs(v) < 0.05 and abs(w) < 0.2
                      and p[2] - pos[2] < stack[0] + 0.06)
            if not ok:
                local = rot.T @ (p - pos)
                self.log.append(f"release refused: tool at {np.round(local, 3).tolist()} in turtlebot_{i}'s basket frame, "
                                f"robot speed {v:.2f} m/s {w:.2f} rad/s")
            return ok

        def approach_ok() -> bool:  # TurtleBot i waits at the hand-over spot, and has since the pass's first tick
            return (ctrl.start_ok is not False and self.waiting(i)
                    and math.dist(bot.basket_xy(), lay.table_spots[i]) < 0.3)

        goal = PickPlace(tool, place, release_ok=release_ok, fallback=back, approach_ok=approach_ok,
                         carry_height=self.carry_height(), speed=PASS_SPEED)
        return ctrl, goal, budget

    def tick(self) -> list[Status]:
        """Step every robot's controller once, then advance the physics one control period."""
        out = []
        for agent, ctrl in enumerate(self.controllers):
            if ctrl is None:
                if agent == self.fetch:
                    self._hold_arm()
                else:
                    self.bots[agent].stop()
                out.append(Status.SUCCEEDED)
                continue
            out.append(ctrl.step())
        self._wake_carried_tools()
        self.sim.advance()
        return out

    def _wake_carried_tools(self) -> None:
        """A tool in a basket must ride along: wake any that fell asleep on an awake robot.

        (A tool resting still in a robot turning on the spot may fall asleep; asleep, it
        would stay hanging in the air when the robot drives off.)
        """
        awake = self._tree_awake.tolist()  # plain lists: this runs every tick over a handful of tools
        moving = [bot for bot in self.bots if awake[bot.tree]]
        if not moving:
            return
        asleep = [k for k, tree in enumerate(self._tool_trees) if not awake[tree]]
        if not asleep:
            return
        points = [self._tool_xpos[k].tolist() for k in asleep]
        for bot in moving:
            for k, inside in zip(asleep, bot.in_basket_many(points, height=self.pile_height)):
                if inside:
                    self._qvel[self._tool_dofs[k] + 2] += 1e-6  # a nudge wakes it (as MobileBase.command wakes its robot)

    def status(self, agent: int) -> Status:
        c = self.controllers[agent]
        return Status.SUCCEEDED if c is None else c.status

    def reason(self, agent: int) -> str:
        c = self.controllers[agent]
        return "" if c is None else c.reason


def _ahead(heading: float, dx: float, dy: float) -> bool:
    """Whether the offset (dx, dy) lies ahead of a robot facing ``heading``."""
    return math.cos(heading) * dx + math.sin(heading) * dy > AHEAD * math.hypot(dx, dy)


class _ArmMacro(Controller):
    """A Fetch macro-action run by the team's manipulation controller.

    Subclasses say where the tool must end up (``_placed``) and what that
    means for the team (``_placed_ok``); the manipulation run, its cancelling
    and holding are shared.  An arm motion that ends before the macro-action's
    nominal duration (``nominal`` control ticks) holds until it has passed, as
    the abstract Fetch's macro-actions last their nominal ticks.
    """

    def __init__(self, team: WarehouseTeam, tool: ToolInfo, nominal: int) -> None:
        super().__init__(team.sim)
        self.team, self.tool, self.nominal = team, tool, nominal
        self.manip = team.manip

    def _start(self, goal) -> Status | None:
        self.outcome: Status | None = None
        self.manip.start(goal, self.budget)
        return None if self.manip.status is Status.RUNNING else self.fail(self.manip.reason)

    def _step(self) -> Status:
        status = self.manip.step()
        if self.outcome is None:
            if status is Status.RUNNING:
                return status
            self.reason = self.manip.reason
            self.outcome = status
        if self.ticks < self.nominal:
            return Status.RUNNING
        if self.outcome is not Status.SUCCEEDED:
            return self.outcome
        if self._placed(self.sim.data.xpos[self.tool.body]):
            self._placed_ok()
            return Status.SUCCEEDED
        self.reason = self._misplaced()
        return Status.FAILED

    def _placed(self, p) -> bool:
        raise NotImplementedError

    def _placed_ok(self) -> None:
        raise NotImplementedError

    def _misplaced(self) -> str:
        raise NotImplementedError

    def _stop(self) -> None:
        if self.manip.status is Status.RUNNING:
            self.manip.cancel(self.reason or "stopped")

    def _hold(self) -> None:
        self.manip.step()


class _Staging(_ArmMacro):
    """Search-Tool(j): pick the tool from its stack and place it in a free staging slot."""

    def __init__(self, team: WarehouseTeam, tool: ToolInfo, slot: int, nominal: int) -> None:
        super().__init__(team, tool, nominal)
        self.slot = slot

    def _placed(self, p) -> bool:
        sx, sy = self.team.layout.staging_slots[self.slot]
        return math.hypot(p[0] - sx, p[1] - sy) < 0.05 and abs(p[2] - self.team.layout.table_z) < 0.01

    def _placed_ok(self) -> None:
        self.team.staged.append((self.tool, self.slot))
        self.team.log.append(f"staged {self.tool.name} in slot {self.slot}")

    def _misplaced(self) -> str:
        return f"{self.tool.name} did not end up in staging slot {self.slot}"


class _Passing(_ArmMacro):
    """Pass-to-M(i): hand the first staged tool to TurtleBot i's basket, or put it back.

    The abstract precondition decides: TurtleBot i must be waiting at its table
    spot at the end of the pass's first tick (``start_ok``) and on until the
    tool is released into its basket (the manipulator watches it); otherwise
    the tool goes back to its slot.  Once the tool is in the basket the
    TurtleBot is kept until the pass ends, which ends its Go-Tool.
    """

    def __init__(self, team: WarehouseTeam, tool: ToolInfo, slot: int, i: int, nominal: int) -> None:
        super().__init__(team, tool, nominal)
        self.slot, self.i = slot, i
        self.start_ok: bool | None = None  # not known before the end of the first tick

    def _step(self) -> Status:
        team = self.team
        if self.ticks == team.tick_control:
            self.start_ok = team.waiting(self.i)
        go = team.go_tools[self.i]
        if not go.kept and self.start_ok and self.manip.held is None and self._placed(self.sim.data.xpos[self.tool.body]):
            go.keep()
        return super()._step()

    def _placed(self, p) -> bool:
        return self.team.bots[self.i].in_basket(p, height=self.team.pile_height)

    def _placed_ok(self) -> None:
        team = self.team
        team.staged = [(t, s) for t, s in team.staged if t is not self.tool]
        team.go_tools[self.i].release()
        team.log.append(f"passed {self.tool.name} to turtlebot_{self.i}")

    def _stop(self) -> None:
        super()._stop()
        self.team.go_tools[self.i].unkeep()

    def _misplaced(self) -> str:
        return f"{self.tool.name} is not in turtlebot_{self.i}'s basket"


class _EmptyPass(Controller):
    """Pass-to-M(i) with nothing staged: the TurtleBot waiting from the first tick to the last is released
    empty-handed."""

    def __init__(self, team: WarehouseTeam, i: int) -> None:
        super().__init__(team.sim)
        self.team, self.i = team, i

    def _start(self, goal) -> Status | None:
        self.start_ok = False
        return None

    def _step(self) -> Status:
        team = self.team
        team._hold_arm()
        if self.ticks == min(team.tick_control, self.budget):
            self.start_ok = team.waiting(self.i)
        if self.ticks < self.budget:
            return Status.RUNNING
        if self.start_ok and team.waiting(self.i):
            team.go_tools[self.i].release()
            return Status.SUCCEEDED
        self.reason = f"turtlebot_{self.i} was not waiting at its table spot"
        return Status.FAILED

    def _hold(self) -> None:
        self.team._hold_arm()
