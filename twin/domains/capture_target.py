"""Capture Target (thesis Ch. 3; reference ``yuchen-x/MacDeepMARL`` capture_target).

Two agents and one target on an X x Y torus.  Each tick the agents move (a move
slips to one of the two perpendicular directions with the slip probability;
Stay never slips), then, unless it is already caught, the target moves
uniformly among its five moves.  The team earns the capture reward and the
episode ends when both agents stand on the target's cell.

Each agent observes ``[x/X, y/Y, target_x/X, target_y/Y]``; the target part
reads ``(-1, -1)`` with the flicker probability, drawn anew every tick for each
agent.  Move-to-Target heads for the target as last seen by that agent (the
greedy step of the reference: the neighbour, or staying, closest in straight
line, ties broken at random) and ends on arrival at that cell.

One departure from the reference: both versions normalise positions by the
grid size (the reference's primitive version divides by (X - 1) / 2).
"""

from __future__ import annotations

import numpy as np

from twin.core import FAILED, SUCCEEDED, Domain
from twin.scenario import Scenario

VERSION = 1
OPTIONS = {"grid": int, "primitive": bool}

NORTH, SOUTH, WEST, EAST, STAY = range(5)
MOVES = ((0, 1), (0, -1), (-1, 0), (1, 0), (0, 0))
PERPENDICULAR = ((WEST, EAST), (EAST, WEST), (SOUTH, NORTH), (NORTH, SOUTH), (STAY, STAY))
PRIMITIVE_ACTIONS = ("North", "South", "West", "East", "Stay")
MACRO_ACTIONS = ("Move-to-Target", "Stay")
MOVE_TO_TARGET = 0


class CaptureTarget(Domain):
    """Two agents must share a randomly moving, flickering target's cell on a torus."""

    obs_bounds = (-1.0, 1.0)
    state_bounds = (0.0, 1.0)

    def __init__(self, grid: int, primitive: bool, slip: float, flicker: float,
                 capture_reward: float, gamma: float, horizon: int) -> None:
        super().__init__()
        self.size = grid
        self.primitive = primitive
        self.slip = slip
        self.flicker = flicker
        self.capture_reward = capture_reward
        self.gamma = gamma
        self.horizon = horizon
        self.agents = ("agent_0", "agent_1")
        names = PRIMITIVE_ACTIONS if primitive else MACRO_ACTIONS
        self.action_names = (names, names)
        self.obs_sizes = (4, 4)
        self.state_size = 6

    def reset(self) -> None:
        rand = self.rng.randrange
        self.pos = [[rand(self.size), rand(self.size)] for _ in self.agents]
        self.target = [rand(self.size), rand(self.size)]
        self.action = [STAY, STAY]
        self.last_seen: list[tuple[int, int] | None] = [None, None]
        self._sense()

    def start(self, agent: int, action: int) -> None:
        self.action[agent] = action

    def _sense(self) -> None:
        """Draw this tick's flicker for each agent and remember where it saw the target."""
        self.sees_target = [self.rng.random() >= self.flicker for _ in self.agents]
        for i, sees in enumerate(self.sees_target):
            if sees:
                self.last_seen[i] = (self.target[0], self.target[1])

    def _move(self, i: int, direction: int) -> None:
        if direction != STAY and self.rng.random() < self.slip:
            direction = PERPENDICULAR[direction][self.rng.random() < 0.5]
        dx, dy = MOVES[direction]
        p = self.pos[i]
        p[0] = (p[0] + dx) % self.size
        p[1] = (p[1] + dy) % self.size

    def _greedy_direction(self, i: int, goal: tuple[int, int]) -> int:
        x, y = self.pos[i]
        n = self.size
        dists = [
            ((x + dx) % n - goal[0]) ** 2 + ((y + dy) % n - goal[1]) ** 2 for dx, dy in MOVES
        ]
        best = min(dists)
        return self.rng.choice([d for d, dist in enumerate(dists) if dist == best])

    def _captured(self) -> bool:
        return all(p == self.target for p in self.pos)

    def tick(self) -> tuple[float, bool]:
        for i, action in enumerate(self.action):
            if self.primitive:
                self._move(i, action)
                self.status[i] = SUCCEEDED
            elif action == MOVE_TO_TARGET:
                goal = self.last_seen[i]
                if goal is None:
                    self.status[i] = FAILED
                    continue
                self._move(i, self._greedy_direction(i, goal))
                if tuple(self.pos[i]) == goal:
                    self.status[i] = SUCCEEDED
            else:
                self.status[i] = SUCCEEDED
        captured = self._captured()
        if not captured:
            dx, dy = MOVES[self.rng.randrange(5)]
            self.target = [(self.target[0] + dx) % self.size, (self.target[1] + dy) % self.size]
            captured = self._captured()
        self._sense()
        return (self.capture_reward if captured else 0.0), captured

    def observe(self, agent: int) -> np.ndarray:
        n = self.size
        x, y = self.pos[agent]
        if self.sees_target[agent]:
            return np.array([x / n, y / n, self.target[0] / n, self.target[1] / n], np.float32)
        return np.array([x / n, y / n, -1.0, -1.0], np.float32)

    def state(self) -> np.ndarray:
        n = self.size
        return np.array([v / n for p in (*self.pos, self.target) for v in p], np.float32)

    def succeeded(self) -> bool:
        return self._captured()


def build(scenario: Scenario, options: dict) -> CaptureTarget:
    if options["grid"] < 2:
        raise ValueError(f"capture-target: option 'grid' must be at least 2, got {options['grid']}")
    f = scenario.fields
    dynamics, rewards = f.section("dynamics"), f.section("rewards")
    return CaptureTarget(
        grid=options["grid"],
        primitive=options["primitive"],
        slip=dynamics.number("slip_probability"),
        flicker=dynamics.number("flicker_probability"),
        capture_reward=rewards.number("capture"),
        gamma=rewards.number("gamma"),
        horizon=f.section("horizon").integer("default", minimum=1),
    )


class ScriptedPolicy:
    """Chase the target: Move-to-Target always; in the primitive version, the greedy step."""

    def __init__(self, domain: CaptureTarget) -> None:
        self.domain = domain

    def reset(self) -> None:
        pass

    def act(self, decision) -> list[int]:
        d = self.domain
        if not d.primitive:
            return [MOVE_TO_TARGET, MOVE_TO_TARGET]
        return [STAY if d.last_seen[i] is None else d._greedy_direction(i, d.last_seen[i]) for i in range(2)]


def scripted_policy(domain: CaptureTarget) -> ScriptedPolicy:
    return ScriptedPolicy(domain)
