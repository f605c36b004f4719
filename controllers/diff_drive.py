"""Differential-drive path tracker: follows a polyline with turn-in-place at sharp corners.

Goal: a path ``[(x, y), ...]`` (the first point may be the robot's position).
Each control tick the tracker turns toward the next vertex in place while the
heading error is large, otherwise drives toward a look-ahead point on the
current segment with a proportional heading correction, limited by the robot's
top speed, yaw rate and acceleration and slowed before corners and the end.
It succeeds when the robot is within ``tolerance`` of the last vertex (and has
stopped), fails when it makes no progress for ``stuck_seconds``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from controllers.handles import MobileBase, wrap
from controllers.protocol import Controller, Sim, Status


@dataclass(frozen=True)
class PathGoal:
    path: tuple[tuple[float, float], ...]
    tolerance: float = 0.05
    final_yaw: float | None = None  # turn to this heading on arrival (None: any)


class DiffDriveTracker(Controller):
    """Follows a 2-D path with a differential-drive base."""

    turn_in_place = 0.45  # rad: larger heading errors are turned out on the spot
    lookahead = 0.25  # m
    heading_gain = 3.0
    stuck_seconds = 3.0
    stuck_progress = 0.02  # m (or rad x 0.2) of progress that counts

    def __init__(self, sim: Sim, base: MobileBase) -> None:
        super().__init__(sim)
        self.base = base
        p = base.params
        self.vmax, self.wmax, self.amax = p.max_speed, p.max_yaw_rate, p.max_accel
        self.alpha_max = 2.0 * p.max_accel / max(p.track, 1e-3)
        self._v = self._w = 0.0
        # per-tick constants, worked out once
        self._dt = sim.control_dt
        self._dv, self._dw = self.amax * self._dt, self.alpha_max * self._dt

    # -- life cycle ------------------------------------------------------------------------

    def _start(self, goal) -> Status | None:
        if not isinstance(goal, PathGoal):
            goal = PathGoal(tuple(tuple(map(float, p)) for p in goal))
        self.goal = goal
        self.path = [tuple(map(float, p)) for p in goal.path]
        if not self.path:
            return self.fail("empty path")
        x, y, _ = self.base.pose()
        self.k = 0  # index of the vertex being driven to
        while self.k < len(self.path) - 1 and math.dist(self.path[self.k], (x, y)) < goal.tolerance:
            self.k += 1
        path = self.path
        # the path's length beyond each vertex (the tracker asks every tick how far it still has to go)
        self._beyond = [sum(math.dist(path[i], path[i + 1]) for i in range(k, len(path) - 1)) for k in range(len(path))]
        self._lengths = [math.dist(path[i], path[i + 1]) for i in range(len(path) - 1)]
        self._corners: list[bool | None] = [None] * len(path)  # sharp turn at each vertex, once looked at
        self._v, self._w = self.base.speed()
        self._best = math.inf
        self._best_tick = 0
        self._arrived = False
        self._last = len(path) - 1
        self._passed = max(0.08, goal.tolerance)  # a vertex this close counts as reached
        return None

    def _step(self) -> Status:
        x, y, th = self.base.pose()
        goal = self.goal
        path, last = self.path, self._last
        here = (x, y)
        # advance past reached vertices
        while self.k < last and math.dist(path[self.k], here) < self._passed:
            self.k += 1
        tx, ty = path[self.k]
        remaining = math.dist(here, (tx, ty)) + self._beyond[self.k]
        if self.k == last and math.dist(here, path[last]) < goal.tolerance:
            self._arrived = True
        if self._arrived:
            if goal.final_yaw is not None and abs(wrap(goal.final_yaw - th)) > 0.05:
                err = wrap(goal.final_yaw - th)
                self._drive(0.0, self._turn_rate(err))
                progress = remaining + 0.2 * abs(err)
            else:
                self._drive(0.0, 0.0)
                v, w = self.base.speed()
                if abs(v) < 0.03 and abs(w) < 0.1:
                    self.base.stop()
                    return Status.SUCCEEDED
                progress = self._best  # braking counts as progress
                self._best_tick = self.ticks
        else:
            heading = math.atan2(ty - y, tx - x)
            err = wrap(heading - th)
            if abs(err) > self.turn_in_place:
                self._drive(0.0, self._turn_rate(err))
            else:
                # look ahead along the current segment
                px, py = self._lookahead(x, y)
                err_la = wrap(math.atan2(py - y, px - x) - th)
                v = min(self.vmax, math.sqrt(2.0 * self.amax * max(self._stop_distance(x, y), 0.0)))
                v *= max(0.0, math.cos(err_la))
                self._drive(v, self.heading_gain * err_la)
            progress = remaining + 0.2 * abs(err)
        if progress < self._best - self.stuck_progress:
            self._best, self._best_tick = progress, self.ticks
        elif (self.ticks - self._best_tick) * self._dt > self.stuck_seconds:
            self.base.stop()
            return self.fail(f"stuck at ({x:.2f}, {y:.2f}): no progress for {self.stuck_seconds:.0f} s")
        return Status.RUNNING

    def _stop(self) -> None:
        self.base.stop()
        self._v = self._w = 0.0

    def _hold(self) -> None:
        self.base.stop()

    # -- helpers ---------------------------------------------------------------------------

    def _turn_rate(self, err: float) -> float:
        # slow down before the heading is reached: w = sqrt(2 alpha |err|)
        w = min(self.wmax, math.sqrt(2.0 * self.alpha_max * abs(err)), 4.0 * abs(err) + 0.05)
        return math.copysign(w, err)

    def _stop_distance(self, x: float, y: float) -> float:
        """Distance to the next place the robot must stop: the end or a sharp corner."""
        d = math.dist((x, y), self.path[self.k])
        for i in range(self.k, len(self.path) - 1):
            if self._sharp(i, (x, y) if i == 0 else self.path[i - 1]):
                return d
            d += self._lengths[i]
        return d

    def _sharp(self, i: int, before: tuple[float, float]) -> bool:
        """Whether the path turns by more than ``turn_in_place`` at vertex i, coming from ``before``
        (the vertex before it, known once per path; or the robot, before the first vertex)."""
        if i > 0 and self._corners[i] is not None:
            return self._corners[i]
        b, c = self.path[i], self.path[i + 1]
        turn = abs(wrap(math.atan2(c[1] - b[1], c[0] - b[0]) - math.atan2(b[1] - before[1], b[0] - before[0])))
        sharp = turn > self.turn_in_place
        if i > 0:
            self._corners[i] = sharp
        return sharp

    def _lookahead(self, x: float, y: float) -> tuple[float, float]:
        k = self.k
        bx, by = self.path[k]
        ax, ay = self.path[k - 1] if k > 0 else (x, y)
        sx, sy = bx - ax, by - ay
        seg = math.hypot(sx, sy)
        if seg < 1e-9:
            return bx, by
        t = ((x - ax) * sx + (y - ay) * sy) / (seg * seg)
        t = min(1.0, max(0.0, t) + self.lookahead / seg)
        return ax + t * sx, ay + t * sy

    def _drive(self, v: float, w: float) -> None:
        w = max(-self.wmax, min(self.wmax, w))
        dv, dw = self._dv, self._dw
        self._v = min(self._v + dv, max(self._v - dv, v))
        self._w = min(self._w + dw, max(self._w - dw, w))
        self.base.command(self._v, self._w)

    def pause(self) -> None:
        """Stand for this tick without giving up the path (giving way): not stepped, its stuck clock stands too,
        and it drives off again from rest."""
        self.base.stop()
        self._v = self._w = 0.0

    def drive(self, v: float, w: float) -> None:
        """Direct velocity command (through the same ramps), for tests and teleoperation."""
        self._drive(v, w)
