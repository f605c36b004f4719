"""Environment slots: where the runner's episodes are stepped, decision point by decision point.

Both collection modes (:func:`learners.runner.run_episodes`,
:func:`learners.collection.run_first_finished`) drive a row of *slots*: they
reset some slots with episode seeds and advance several slots with joint
actions, recording each slot's decisions into an episode.  What steps the
slots sits behind :class:`EnvSlots`:

* :class:`PythonSlots` — one Python environment per slot (the physics twin,
  options no kernel runs, or environments in rollout worker processes);
* :class:`VectorSlots` — one compiled vector environment (``twin.make_vector``)
  whose rows are the slots: one kernel call per round instead of one Python
  step per slot.  The kernels are exact, so the episodes are the same.
"""

from __future__ import annotations

from typing import Mapping, Protocol, Sequence

import numpy as np

from twin.core import Decision
from twin.vector import VectorDecision, VectorEnv
from twin.workers import step_all


class EnvSlots(Protocol):
    gamma: float

    def __len__(self) -> int: ...

    def reset(self, seeds: Mapping[int, int]) -> dict[int, Decision]:
        """Start a new episode on each given slot (slot -> seed); their first decision points."""

    def step(self, slots: Sequence[int], actions: Sequence[np.ndarray]) -> list[Decision]:
        """Advance the given slots (one joint action each) to their next decision points."""


class PythonSlots:
    """One Python environment (or rollout worker's :class:`twin.workers.RemoteEnv`) per slot."""

    def __init__(self, envs: Sequence) -> None:
        self.envs = list(envs)
        self.gamma = self.envs[0].gamma

    def __len__(self) -> int:
        return len(self.envs)

    def reset(self, seeds: Mapping[int, int]) -> dict[int, Decision]:
        return {slot: self.envs[slot].reset_decision(seed) for slot, seed in seeds.items()}

    def step(self, slots: Sequence[int], actions: Sequence[np.ndarray]) -> list[Decision]:
        return step_all([self.envs[s] for s in slots], [a.tolist() for a in actions])


class VectorSlots:
    """The rows of a vector environment (made without ``auto_reset``) as slots.

    The kernel steps every row each call; rows not asked to step are either
    finished (a finished row ignores its actions) or will be restarted before
    their episode is used again (first-finished collection's rows past the
    cutoff), so acting for them with action 0 changes no recorded episode.
    """

    def __init__(self, vec: VectorEnv) -> None:
        if vec.auto_reset:
            raise ValueError("VectorSlots needs a vector environment made with auto_reset=False")
        self.vec = vec
        self.gamma = vec.gamma
        vec.reset(0)  # every row in a defined state before any is stepped

    def __len__(self) -> int:
        return self.vec.num_envs

    def reset(self, seeds: Mapping[int, int]) -> dict[int, Decision]:
        if not seeds:
            return {}
        mask = np.zeros(self.vec.num_envs, np.bool_)
        per_env = [0] * self.vec.num_envs
        for slot, seed in seeds.items():
            mask[slot], per_env[slot] = True, seed
        batch = self.vec.reset(per_env, mask)
        return dict(zip(seeds, _rows(batch, list(seeds))))

    def step(self, slots: Sequence[int], actions: Sequence[np.ndarray]) -> list[Decision]:
        joint = np.zeros((self.vec.num_envs, len(self.vec.agents)), np.int64)
        joint[list(slots)] = np.asarray(actions, np.int64).reshape(len(slots), -1)
        batch = self.vec.step_decision(joint)
        return _rows(batch, slots)


def _rows(batch: VectorDecision, slots: Sequence[int]) -> list[Decision]:
    """The given rows of a batch as decisions; each field converted to Python values once for the whole batch."""
    ready, macro, status = batch.ready.tolist(), batch.macro.tolist(), batch.status.tolist()
    agent_reward, agent_duration = batch.agent_reward.tolist(), batch.agent_duration.tolist()
    joint_reward, joint_duration = batch.joint_reward.tolist(), batch.joint_duration.tolist()
    reward, terminated, truncated, t = (batch.reward.tolist(), batch.terminated.tolist(), batch.truncated.tolist(),
                                        batch.t.tolist())
    return [Decision(
        obs=[o[b] for o in batch.obs],
        state=batch.state[b],
        ready=tuple(ready[b]),
        macro=tuple(macro[b]),
        status=tuple(status[b]),
        agent_reward=tuple(agent_reward[b]),
        agent_duration=tuple(agent_duration[b]),
        joint_reward=joint_reward[b],
        joint_duration=joint_duration[b],
        reward=reward[b],
        terminated=terminated[b],
        truncated=truncated[b],
        t=t[b],
    ) for b in slots]


def as_slots(envs: "EnvSlots | Sequence") -> EnvSlots:
    """Slots as given, or a list of environments as :class:`PythonSlots`."""
    return envs if isinstance(envs, (PythonSlots, VectorSlots)) else PythonSlots(envs)
