"""2-D navigation: OMPL plans on the arena's map, the diff-drive tracker follows the plan.

* :class:`Map2D` — the arena's floor plan: axis-aligned boxes (walls, table)
  and discs (the Fetch's base, humans), with a clearance raster for fast
  validity checks.
* :class:`Planner2D` — OMPL (2.0 Python bindings) in R^2: a state is valid when
  its clearance is at least the robot's footprint radius plus a margin (the
  obstacles inflated by the robot radius) and it keeps clear of the other
  robots.  The straight segment is tried first (OMPL's motion validator);
  otherwise RRTConnect, then path simplification (rope shortcutting and vertex
  reduction).  Planning is seeded, so the same start, goal and seed give the
  same path.
* :class:`Navigator` — the controller: plan on ``start``, then track with
  :class:`~controllers.diff_drive.DiffDriveTracker`; ``failed`` at once when the
  goal is inside an (inflated) obstacle or no path is found, ``failed`` when the
  robot is stuck, ``timed_out`` at the tick budget.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from controllers.diff_drive import DiffDriveTracker, PathGoal
from controllers.handles import MobileBase
from controllers.protocol import Controller, Sim, Status

try:  # OMPL prints every planning step otherwise
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
except ImportError:  # pragma: no cover - a dependency
    ob = og = ou = None


@dataclass
class Map2D:
    """The floor plan: ``boxes`` (xmin, ymin, xmax, ymax) and ``discs`` (x, y, r), inside ``width`` x ``height``."""

    width: float
    height: float
    boxes: list[tuple[float, float, float, float]] = field(default_factory=list)
    discs: list[tuple[float, float, float]] = field(default_factory=list)
    resolution: float = 0.02

    def __post_init__(self) -> None:
        self._raster: np.ndarray | None = None

    def clearance_exact(self, x: float, y: float) -> float:
        """Distance from (x, y) to the nearest obstacle or map edge (0 inside one)."""
        d = min(x, y, self.width - x, self.height - y)
        for x0, y0, x1, y1 in self.boxes:
            dx = max(x0 - x, 0.0, x - x1)
            dy = max(y0 - y, 0.0, y - y1)
            d = min(d, math.hypot(dx, dy))
        for cx, cy, r in self.discs:
            d = min(d, math.hypot(x - cx, y - cy) - r)
        return max(d, 0.0)

    @property
    def raster(self) -> np.ndarray:
        """Clearance at cell centres, lowered by half a cell diagonal (so lookups are conservative)."""
        if self._raster is None:
            res = self.resolution
            xs = (np.arange(math.ceil(self.width / res)) + 0.5) * res
            ys = (np.arange(math.ceil(self.height / res)) + 0.5) * res
            X, Y = np.meshgrid(xs, ys)
            d = np.minimum.reduce([X, Y, self.width - X, self.height - Y])
            for x0, y0, x1, y1 in self.boxes:
                dx = np.maximum.reduce([x0 - X, np.zeros_like(X), X - x1])
                dy = np.maximum.reduce([y0 - Y, np.zeros_like(Y), Y - y1])
                d = np.minimum(d, np.hypot(dx, dy))
            for cx, cy, r in self.discs:
                d = np.minimum(d, np.hypot(X - cx, Y - cy) - r)
            self._raster = np.maximum(d - res * math.sqrt(0.5), 0.0)
        return self._raster

    def clearance(self, x: float, y: float) -> float:
        res = self.resolution
        i, j = int(y / res), int(x / res)
        r = self.raster
        if i < 0 or j < 0 or i >= r.shape[0] or j >= r.shape[1]:
            return 0.0
        return float(r[i, j])


class Planner2D:
    """OMPL RRTConnect in the plane, for a disc-shaped robot of ``radius`` (+ ``margin``)."""

    def __init__(self, grid: Map2D, radius: float, margin: float = 0.03, time_limit: float = 0.25) -> None:
        if ob is None:  # pragma: no cover
            raise ImportError("the OMPL Python bindings (package 'ompl') are required for navigation")
        self.map, self.radius, self.margin, self.time_limit = grid, radius, margin, time_limit
        self.space = ob.RealVectorStateSpace(2)
        bounds = ob.RealVectorBounds(2)
        bounds.setLow(0, 0.0)
        bounds.setLow(1, 0.0)
        bounds.setHigh(0, grid.width)
        bounds.setHigh(1, grid.height)
        self.space.setBounds(bounds)
        self.last_reason = ""
        self.plans = 0

    def _free(self) -> bytes:
        """Whether each raster cell's clearance is at least the robot's radius plus the margin, row by row:
        one byte per cell (indexed from Python faster than an array, or nested lists of the clearances)."""
        if getattr(self, "_free_cells", None) is None:
            self._free_cells = (self.map.raster >= self.radius + self.margin).tobytes()
        return self._free_cells

    def valid(self, x: float, y: float, others: Sequence[tuple[float, float, float]] = ()) -> bool:
        need = self.radius + self.margin
        if self.map.clearance(x, y) < need:
            return False
        for ox, oy, orad in others:
            if (x - ox) ** 2 + (y - oy) ** 2 < (need + orad) ** 2:
                return False
        return True

    def escape(self, start: tuple[float, float], others: Sequence[tuple[float, float, float]] = (),
               reach: float = 0.6) -> tuple[float, float] | None:
        """The nearest free point within ``reach`` of a start that is not free (rings of 5 cm, 24 headings)."""
        for k in range(1, round(reach / 0.05) + 1):
            r = 0.05 * k
            for n in range(24):
                a = 2 * math.pi * n / 24
                x, y = start[0] + r * math.cos(a), start[1] + r * math.sin(a)
                if 0 <= x <= self.map.width and 0 <= y <= self.map.height and self.valid(x, y, others):
                    return x, y
        return None

    def plan(
        self,
        start: tuple[float, float],
        goal: tuple[float, float],
        others: Sequence[tuple[float, float, float]] = (),
        seed: int = 0,
    ) -> list[tuple[float, float]] | None:
        """A collision-free path from start to goal, or None (``last_reason`` says why)."""
        self.plans += 1
        if not self.valid(goal[0], goal[1]):
            self.last_reason = f"goal ({goal[0]:.2f}, {goal[1]:.2f}) is inside an obstacle (inflated by the robot radius)"
            return None
        if not self.valid(goal[0], goal[1], others):
            self.last_reason = f"goal ({goal[0]:.2f}, {goal[1]:.2f}) is occupied by another robot"
            return None
        sx, sy = start
        need = self.radius + self.margin
        soft = self.map.clearance(sx, sy) < need or not self.valid(sx, sy, others)
        free = self._free()
        inv = 1.0 / self.map.resolution
        n_i, n_j = self.map.raster.shape
        near = [(ox, oy, (need + orad) ** 2) for ox, oy, orad in others]

        def ok(state) -> bool:
            """OMPL's validity check (called some thousand times per plan: one Python call, no more)."""
            x, y = state[0], state[1]
            i, j = int(y * inv), int(x * inv)
            if 0 <= i < n_i and 0 <= j < n_j and free[i * n_j + j]:
                for ox, oy, r2 in near:
                    if (x - ox) ** 2 + (y - oy) ** 2 < r2:
                        break
                else:
                    return True
            # leave a start pose that is closer to an obstacle than the margin (e.g. a hand-over spot)
            if soft and (x - sx) ** 2 + (y - sy) ** 2 < 0.3**2:
                return self.map.clearance(x, y) >= 0.5 * self.radius and all(
                    (x - ox) ** 2 + (y - oy) ** 2 >= (0.5 * self.radius + orad) ** 2 for ox, oy, orad in others
                )
            return False

        ou.RNG.setSeed(int(seed) % (2**31 - 1) + 1)
        ss = og.SimpleSetup(self.space)
        ss.setStateValidityChecker(ok)
        si = ss.getSpaceInformation()
        # motions are checked every 2.5 cm: finer than the 3 cm margin around the inflated obstacles
        si.setStateValidityCheckingResolution(0.025 / math.hypot(self.map.width, self.map.height))
        a = self.space.allocState()
        a[0], a[1] = float(sx), float(sy)
        b = self.space.allocState()
        b[0], b[1] = float(goal[0]), float(goal[1])
        ss.setStartAndGoalStates(a, b)
        ss.setup()
        if not ok(a):
            self.last_reason = f"start ({sx:.2f}, {sy:.2f}) is in collision (touching an obstacle or another robot)"
            return None
        if si.checkMotion(a, b):
            return [(float(sx), float(sy)), (float(goal[0]), float(goal[1]))]
        planner = og.RRTConnect(si)
        planner.setRange(1.0)
        ss.setPlanner(planner)
        status = ss.solve(self.time_limit)
        if not ss.haveExactSolutionPath():
            self.last_reason = f"no path found from ({sx:.2f}, {sy:.2f}) to ({goal[0]:.2f}, {goal[1]:.2f}) ({status})"
            return None
        path = ss.getSolutionPath()
        simplifier = og.PathSimplifier(si)  # deterministic shortcutting (the RNG is seeded above)
        simplifier.ropeShortcutPath(path)
        simplifier.collapseCloseVertices(path)
        return [(float(path.getState(i)[0]), float(path.getState(i)[1])) for i in range(path.getStateCount())]


class Navigator(Controller):
    """Go to a point: plan with OMPL, follow with the diff-drive tracker; give way to robots driving just ahead,
    and plan again around robots that have come to stand on the way."""

    max_give_way_seconds = 4.0  # s a robot stands for another at most, before it drives on regardless

    def __init__(
        self,
        sim: Sim,
        base: MobileBase,
        grid: Map2D,
        others: Callable[[], Sequence[tuple[float, float, float]]] | None = None,
        margin: float = 0.03,
        seed: int = 0,
        stops: Callable[[], Sequence[tuple[float, float, float]]] | None = None,
        give_way: Callable[[], bool] | None = None,
    ) -> None:
        super().__init__(sim)
        self.base = base
        self.planner = Planner2D(grid, base.params.radius, margin)
        self.tracker = DiffDriveTracker(sim, base)
        self.others = others or (lambda: ())
        # other robots on the way: where they stand or are about to stop (driven around), and whether one is
        # driving just ahead that this robot stands for (see WarehouseTeam.give_way)
        self.stops = stops or (lambda: ())
        self.give_way = give_way or (lambda: False)
        self.max_give_way_ticks = max(1, round(self.max_give_way_seconds / sim.control_dt))
        self.giving_way = False
        self.seed = seed
        self.path: list[tuple[float, float]] | None = None

    def _start(self, goal) -> Status | None:
        gx, gy = float(goal[0]), float(goal[1])
        tol = float(goal[2]) if len(goal) > 2 else 0.05
        x, y, _ = self.base.pose()
        others = list(self.others())
        self.path = self.planner.plan((x, y), (gx, gy), others, seed=self.seed + self.planner.plans)
        if self.path is None and not self.planner.valid(x, y, others):
            # pushed where the map says obstacle (e.g. under the table's edge): back out to the nearest free point
            free = self.planner.escape((x, y), others)
            rest = None if free is None else self.planner.plan(free, (gx, gy), others, seed=self.seed + self.planner.plans)
            self.path = None if rest is None else [(x, y), *rest]
        if self.path is None:
            self.base.stop()
            return self.fail(self.planner.last_reason)
        self._goal_xy, self._tolerance = (gx, gy), tol
        self._replanned_for: list[tuple[float, float]] = []
        self._gave_way = 0  # ticks this robot has stood for the others on end
        self.giving_way = False
        self.tracker.start(PathGoal(tuple(self.path), tolerance=tol), self.budget)
        return None

    def replan_around(self, stops: Sequence[tuple[float, float, float]]) -> bool:
        """Plan again from here when one of ``stops`` (x, y, radius: where other robots stand or are about to
        stop) lies on the rest of the path, once per place; the old path stays when no new one is found.
        Whether it did.

        A path is planned around where the other robots were when it started: one that has since stopped
        on it (at a hand-over spot) would be pushed away."""
        if self.status is not Status.RUNNING:
            return False
        x, y, _ = self.base.pose()
        rest = [(x, y), *self.path[self.tracker.k:]]
        need = self.planner.radius + self.planner.margin
        for ox, oy, orad in stops:
            if any(math.dist((ox, oy), seen) < 0.02 for seen in self._replanned_for):
                continue
            if _distance_to_polyline((ox, oy), rest) < need + orad:
                self._replanned_for.append((ox, oy))
                path = self.planner.plan((x, y), self._goal_xy, [*self.others(), *stops], seed=self.seed + self.planner.plans)
                if path is None:
                    return False
                self.path = path
                self.tracker.start(PathGoal(tuple(path), tolerance=self._tolerance), max(1, self.budget - self.ticks))
                return True
        return False

    def _step(self) -> Status:
        wants = self.give_way()
        self.giving_way = wants and self._gave_way < self.max_give_way_ticks
        if self.giving_way:
            self._gave_way += 1
            self.tracker.pause()
            return Status.RUNNING
        if not wants:
            self._gave_way = 0
        self.replan_around(self.stops())
        status = self.tracker.step()
        if status is Status.FAILED:
            self.reason = self.tracker.reason
        return status

    def _stop(self) -> None:
        self.giving_way = False
        if self.tracker.status is Status.RUNNING:
            self.tracker.cancel()
        self.base.stop()

    def _hold(self) -> None:
        self.base.stop()


def _distance_to_polyline(p: tuple[float, float], points: list[tuple[float, float]]) -> float:
    best = math.dist(p, points[0])
    for (ax, ay), (bx, by) in zip(points, points[1:]):
        sx, sy = bx - ax, by - ay
        seg2 = sx * sx + sy * sy
        t = 0.0 if seg2 < 1e-12 else min(1.0, max(0.0, ((p[0] - ax) * sx + (p[1] - ay) * sy) / seg2))
        best = min(best, math.dist(p, (ax + t * sx, ay + t * sy)))
    return best
