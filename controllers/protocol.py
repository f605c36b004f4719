"""The controller protocol: start with a goal, step once per control tick, report a status.

Every macro-action of the physics twin is a controller.  A controller is bound
to one robot in one simulation (:class:`Sim`); its life is

1. ``start(goal, budget)`` — ``budget`` is the number of control ticks it may
   use; it may finish at once (e.g. ``failed`` for a goal inside an obstacle);
2. ``step()`` once per control tick, before the physics advances by one
   control period; it writes the robot's actuator commands and returns the
   status;
3. it ends ``succeeded``, ``failed`` or ``timed_out`` — at the latest on the
   tick its budget runs out, so every macro-action ends.

After it ended, ``step()`` keeps returning the final status (and holds the
robot still); ``reason`` says why it failed or timed out.  Controllers know
MuJoCo, mink, OMPL and pinocchio and nothing about learning.
"""

from __future__ import annotations

import enum
from operator import itemgetter
from typing import Any

import mujoco


class Status(str, enum.Enum):
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    TIMED_OUT = "timed_out"

    @property
    def done(self) -> bool:
        return self is not Status.RUNNING


class PhysicsFault(RuntimeError):
    """The simulation became unstable (NaN, divergence, MuJoCo warnings)."""


class Sim:
    """A compiled scene and its control clock: one control tick = ``substeps`` physics steps."""

    _WARNINGS = (
        mujoco.mjtWarning.mjWARN_BADQACC,
        mujoco.mjtWarning.mjWARN_BADQVEL,
        mujoco.mjtWarning.mjWARN_BADQPOS,
        mujoco.mjtWarning.mjWARN_CONTACTFULL,
        mujoco.mjtWarning.mjWARN_CNSTRFULL,
    )

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, control_period: float = 0.04) -> None:
        self.model, self.data = model, data
        self.substeps = max(1, round(control_period / model.opt.timestep))
        self.control_dt = self.substeps * model.opt.timestep
        self.ticks = 0
        self.fault: str | None = None
        self._warning_numbers = data.warning.number  # a view on the scene's counters (MjData's buffers never move)
        self._watched = itemgetter(*(int(w) for w in self._WARNINGS))
        self._warned = self._warning_count()

    def _warning_count(self) -> int:
        return sum(self._watched(self._warning_numbers.tolist()))  # plain ints: this runs every control tick

    def reset(self) -> None:
        """After ``mj_resetData``: restart the tick count and the fault watch."""
        self.ticks = 0
        self.fault = None
        self._warned = self._warning_count()

    @property
    def time(self) -> float:
        return float(self.data.time)

    def advance(self, ticks: int = 1) -> None:
        """Advance the physics by ``ticks`` control periods; raise :class:`PhysicsFault` on instability."""
        for _ in range(ticks):
            mujoco.mj_step(self.model, self.data, self.substeps)
            self.ticks += 1
        count = self._warning_count()
        if count != self._warned:
            self._warned = count
            names = [w.name for w in self._WARNINGS if self.data.warning[int(w)].number]
            self.fault = f"physics fault at t={self.data.time:.3f}s: {', '.join(names)}"
            raise PhysicsFault(self.fault)

    def forward(self) -> None:
        mujoco.mj_forward(self.model, self.data)


class Controller:
    """Base class: budget bookkeeping and the status life cycle; subclasses implement ``_start`` / ``_step``."""

    def __init__(self, sim: Sim) -> None:
        self.sim = sim
        self.status = Status.SUCCEEDED
        self.reason = ""
        self.ticks = 0
        self.budget = 0
        self.goal: Any = None

    def start(self, goal: Any, budget: int) -> Status:
        if budget < 1:
            raise ValueError(f"a controller's tick budget must be at least 1, got {budget}")
        self.goal, self.budget, self.ticks = goal, int(budget), 0
        self.status, self.reason = Status.RUNNING, ""
        result = self._start(goal)
        if result is not None and result is not Status.RUNNING:
            self._finish(result, self.reason)
        return self.status

    def step(self) -> Status:
        if self.status is not Status.RUNNING:
            self._hold()
            return self.status
        self.ticks += 1
        result = self._step()
        if result is not Status.RUNNING:
            self._finish(result, self.reason)
        elif self.ticks >= self.budget:
            self._finish(Status.TIMED_OUT, self.reason or f"tick budget of {self.budget} used up")
        return self.status

    def cancel(self, reason: str = "cancelled") -> None:
        if self.status is Status.RUNNING:
            self._finish(Status.FAILED, reason)

    def fail(self, reason: str) -> Status:
        self.reason = reason
        return Status.FAILED

    def _finish(self, status: Status, reason: str) -> None:
        self.status, self.reason = status, reason
        self._stop()

    # -- hooks -------------------------------------------------------------------------

    def _start(self, goal: Any) -> Status | None:
        return None

    def _step(self) -> Status:
        raise NotImplementedError

    def _stop(self) -> None:
        """Called once when the controller ends: leave the robot in a safe state."""

    def _hold(self) -> None:
        """Called on every step after the end."""


def run(sim: Sim, controllers: list[Controller], max_ticks: int | None = None) -> int:
    """Step every controller and the physics until all of them ended; returns the ticks used."""
    n = 0
    while any(c.status is Status.RUNNING for c in controllers):
        for c in controllers:
            c.step()
        sim.advance()
        n += 1
        if max_ticks is not None and n >= max_ticks:
            break
    return n
