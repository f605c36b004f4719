"""Box Pushing (thesis Ch. 3; reference ``yuchen-x/MacroMARL`` box_pushing).

Cells are integer (col, row) pairs; the cell centre is (col + 0.5, row + 0.5)
and row N - 1 is the goal.  Orientation 0 = N, 1 = E, 2 = S, 3 = W.  Agents
act one after another in index order within a tick, do not block each other,
and boxes only ever move north.  The big box covers two cells and moves only
when both agents push it together from below, facing north.

Departures from the reference, on purpose: the cells a Move-to macro-action
avoids are the boxes' current cells (the reference blocks one row, taken from
the first small box), the joint push is decided from the agents' positions
(not from the last waypoint they reached), and in the primitive version the
joint push is decided afresh every tick (the reference's flag is never reset).
"""

from __future__ import annotations

import numpy as np

from twin.core import FAILED, RUNNING, SUCCEEDED, Domain
from twin.scenario import Scenario, ScenarioFileError

VERSION = 1
OPTIONS = {"grid": int, "rewards": str, "primitive": bool}

STEP = ((0, 1), (1, 0), (0, -1), (-1, 0))
MACRO_ACTIONS = (
    "Move-to-SB0", "Move-to-SB1", "Move-to-BB0", "Move-to-BB1", "Push", "Turn-Left", "Turn-Right", "Stay",
)
PRIMITIVE_ACTIONS = ("Move-Forward", "Turn-Left", "Turn-Right", "Stay")
PUSH, TURN_LEFT, TURN_RIGHT, STAY = 4, 5, 6, 7
FORWARD = 0
SB0, SB1, BB = 0, 1, 2
ONE_HOT = ((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.0), (0.0, 0.0, 0.0, 1.0))


def layout(n: int) -> tuple[list[tuple[int, int, int]], list[list[int]], list[tuple[int, int]]]:
    """Agent starts (col, row, orientation), box cells (left col, row) and the four waypoints."""
    mid = n // 2
    start_row = 0 if n == 4 else 1
    edge = 0 if n <= 6 else 1
    agents = [(edge, start_row, 1), (n - 1 - edge, start_row, 3)]
    boxes = [[edge, mid], [n - 1 - edge, mid], [mid - 1, mid]]
    waypoints = [(edge, mid - 1), (n - 1 - edge, mid - 1), (mid - 1, mid - 1), (mid, mid - 1)]
    return agents, boxes, waypoints


class BoxPushing(Domain):
    """Two robots push a big box together (or a small box alone) to the top row of an N x N grid."""

    state_bounds = (0.0, 1.0)

    def __init__(self, grid: int, rewards: dict[str, float], primitive: bool, horizon: int) -> None:
        super().__init__()
        self.n = grid
        self.primitive = primitive
        self.rewards = rewards
        self.agents = ("agent_0", "agent_1")
        names = PRIMITIVE_ACTIONS if primitive else MACRO_ACTIONS
        self.action_names = (names, names)
        self.obs_sizes = (5, 5)
        self.state_size = 2 * 6 + 3 * 2
        self.horizon = horizon
        self.gamma = rewards["gamma"]
        self._starts, self._box_starts, self.waypoints = layout(grid)

    def reset(self) -> None:
        self.pos = [[c, r] for c, r, _ in self._starts]
        self.ori = [o for _, _, o in self._starts]
        self.boxes = [list(b) for b in self._box_starts]
        self.action = [STAY, STAY]
        self.joint_push = False
        self.started = [False, False]

    # -- geometry -----------------------------------------------------------------

    def box_at(self, col: int, row: int) -> int:
        """Which box covers the cell, or -1."""
        for k, (bc, br) in enumerate(self.boxes):
            if br == row and (bc == col or (k == BB and bc + 1 == col)):
                return k
        return -1

    def inside(self, col: int, row: int) -> bool:
        return 0 <= col < self.n and 0 <= row < self.n

    def at_big_box_waypoints(self) -> bool:
        bc, br = self.boxes[BB]
        below = {(bc, br - 1), (bc + 1, br - 1)}
        return self.ori == [0, 0] and {tuple(p) for p in self.pos} == below

    # -- one agent's primitive effects --------------------------------------------

    def forward(self, i: int) -> tuple[float, bool]:
        """Move one cell forward, pushing a small box north; (penalty, bumped)."""
        dc, dr = STEP[self.ori[i]]
        col, row = self.pos[i][0] + dc, self.pos[i][1] + dr
        if not self.inside(col, row):
            return self.rewards["wall"], True
        k = self.box_at(col, row)
        if k >= 0:
            if k == BB or self.ori[i] != 0:
                return self.rewards["push_big_box_alone"], True
            self.boxes[k][1] += 1
        self.pos[i] = [col, row]
        return 0.0, False

    def turn(self, i: int, action_turn: int) -> None:
        self.ori[i] = (self.ori[i] + (-1 if action_turn == TURN_LEFT else 1)) % 4

    def move_towards(self, i: int, goal: tuple[int, int]) -> bool:
        """One tick of greedy navigation; True when at the goal facing north."""
        col, row = self.pos[i]
        if (col, row) == goal:
            self.ori[i] = 0
            return True
        best, best_cost = 0, float("inf")
        for d, (dc, dr) in enumerate(STEP):
            c, r = col + dc, row + dr
            if self.box_at(c, r) >= 0:
                continue
            turns = min((d - self.ori[i]) % 4, (self.ori[i] - d) % 4)
            cost = abs(goal[0] - c) + abs(goal[1] - r) + 0.1 * turns
            if cost < best_cost:
                best, best_cost = d, cost
        turns = (best - self.ori[i]) % 4
        if turns == 0:
            self.pos[i] = [col + STEP[best][0], row + STEP[best][1]]
        elif turns == 2:
            self.ori[i] = (self.ori[i] + 1) % 4
        else:
            self.ori[i] = best
        return tuple(self.pos[i]) == goal and self.ori[i] == 0

    # -- the Domain hooks ---------------------------------------------------------

    def start(self, agent: int, action: int) -> None:
        self.action[agent] = action
        self.started[agent] = True

    def tick(self) -> tuple[float, bool]:
        reward = self.rewards["step"]
        pushing = FORWARD if self.primitive else PUSH
        if self.primitive:
            self.joint_push = self.action == [FORWARD, FORWARD] and self.at_big_box_waypoints()
        elif not self.joint_push:
            self.joint_push = self.started == [True, True] and self.action == [PUSH, PUSH] and self.at_big_box_waypoints()
        self.started = [False, False]
        if self.joint_push:
            self.boxes[BB][1] += 1
            for i in (0, 1):
                self.pos[i][1] += 1
        for i in range(2):
            action = self.action[i]
            if self.joint_push and action == pushing:
                self.status[i] = SUCCEEDED if self.primitive or self.boxes[BB][1] == self.n - 1 else RUNNING
                continue
            if self.primitive:
                if action == FORWARD:
                    reward += self.forward(i)[0]
                elif action in (1, 2):
                    self.turn(i, TURN_LEFT if action == 1 else TURN_RIGHT)
                self.status[i] = SUCCEEDED
            else:
                reward += self._macro_tick(i, action)
        arrived = [k for k, (_, row) in enumerate(self.boxes) if row == self.n - 1]
        for k in arrived:
            reward += self.rewards["big_box" if k == BB else "small_box"]
        return reward, bool(arrived)

    def _macro_tick(self, i: int, action: int) -> float:
        if action < PUSH:
            if self.move_towards(i, self.waypoints[action]):
                self.status[i] = SUCCEEDED
            return 0.0
        if action == PUSH:
            dc, dr = STEP[self.ori[i]]
            if not self.inside(self.pos[i][0] + dc, self.pos[i][1] + dr):
                self.status[i] = FAILED
                return self.rewards["wall"]
            penalty, bumped = self.forward(i)
            col, row = self.pos[i]
            box_home = any(r == self.n - 1 for _, r in self.boxes)
            if bumped:
                self.status[i] = FAILED
            elif box_home or not self.inside(col + dc, row + dr):
                self.status[i] = SUCCEEDED
            return penalty
        if action in (TURN_LEFT, TURN_RIGHT):
            self.turn(i, action)
        self.status[i] = SUCCEEDED
        return 0.0

    def observe(self, agent: int) -> np.ndarray:
        dc, dr = STEP[self.ori[agent]]
        col, row = self.pos[agent][0] + dc, self.pos[agent][1] + dr
        k = self.box_at(col, row)
        small, big = float(0 <= k < BB), float(k == BB)
        wall = 0.0 if 0 <= col < self.n and 0 <= row < self.n else 1.0
        mate = 1.0 if self.pos[1 - agent] == [col, row] else 0.0
        empty = 0.0 if small or big or wall or mate else 1.0
        return np.array((small, big, empty, wall, mate), np.float32)

    def state(self) -> np.ndarray:
        n = self.n
        out = []
        for (col, row), ori in zip(self.pos, self.ori):
            out += ((col + 0.5) / n, (row + 0.5) / n)
            out += ONE_HOT[ori]
        for k, (col, row) in enumerate(self.boxes):
            out += ((col + (1.0 if k == BB else 0.5)) / n, (row + 0.5) / n)
        return np.array(out, np.float32)

    def succeeded(self) -> bool:
        return self.boxes[BB][1] == self.n - 1


def build(scenario: Scenario, options: dict) -> BoxPushing:
    grid = options["grid"]
    if grid < 4 or grid % 2:
        raise ValueError(f"box-pushing: option 'grid' must be an even number >= 4, got {grid}")
    table = scenario.fields.section("rewards")
    if options["rewards"] not in table:
        raise ValueError(f"box-pushing: option 'rewards' must be one of {table.keys()}, got {options['rewards']!r}")
    setting = table.section(options["rewards"])
    rewards = {k: setting.number(k) for k in ("step", "big_box", "small_box", "wall", "push_big_box_alone", "gamma")}
    if not 0.0 < rewards["gamma"] <= 1.0:
        raise ScenarioFileError(f"{scenario.path}: field 'rewards.{options['rewards']}.gamma' must be in (0, 1]")
    horizon = scenario.fields.section("horizon").integer("default", minimum=1)
    return BoxPushing(grid, rewards, options["primitive"], horizon)


class ScriptedPolicy:
    """The optimal team plan: go below the big box, then push it together."""

    def __init__(self, domain: BoxPushing) -> None:
        self.domain = domain

    def reset(self) -> None:
        pass

    def act(self, decision) -> list[int]:
        d = self.domain
        if d.primitive:
            return [self._primitive(i) for i in range(2)]
        targets = (2, 3)
        return [
            PUSH if tuple(d.pos[i]) == d.waypoints[targets[i]] and d.ori[i] == 0 else targets[i] for i in range(2)
        ]

    def _primitive(self, i: int) -> int:
        d = self.domain
        box_col, box_row = d.boxes[BB]
        goal = (box_col + i, box_row - 1)
        col, row = d.pos[i]
        if (col, row) == goal:
            return FORWARD if d.ori[i] == 0 else (1 if d.ori[i] == 1 else 2)
        dc, dr = goal[0] - col, goal[1] - row
        want = (1 if dc > 0 else 3) if dc else (0 if dr > 0 else 2)
        if want == d.ori[i]:
            return FORWARD
        return 2 if (want - d.ori[i]) % 4 == 1 else 1


def scripted_policy(domain: BoxPushing) -> ScriptedPolicy:
    return ScriptedPolicy(domain)
