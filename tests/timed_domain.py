"""A hand-checkable two-agent domain for the buffer and squeezing tests (the thesis's squeezing figures)."""

import numpy as np

from learners.buffers import Episode, EpisodeRecorder
from twin.core import SUCCEEDED, Domain
from twin.env import MacroParallelEnv


class Timed(Domain):
    """Two agents; macro-action ``a`` lasts ``a + 1`` ticks; tick ``t`` pays ``2**(t-1)``; the task ends at tick 4."""

    agents = ("a", "b")
    action_names = (("one", "two", "three"), ("one", "two", "three"))
    obs_sizes = (2, 2)
    state_size = 1
    horizon = 10
    gamma = 0.5

    def reset(self):
        self.t = 0
        self.left = [0, 0]

    def start(self, agent, action):
        self.left[agent] = action + 1

    def tick(self):
        self.t += 1
        for i in range(2):
            self.left[i] -= 1
            if self.left[i] == 0:
                self.status[i] = SUCCEEDED
        return float(2 ** (self.t - 1)), self.t == 4

    def observe(self, agent):
        return np.array([agent, self.t], np.float32)

    def state(self):
        return np.array([self.t], np.float32)


def record(joint_actions) -> tuple[Episode, MacroParallelEnv]:
    """Play ``joint_actions`` (busy agents' entries are ignored) to the task's end at tick 4 and record it."""
    env = MacroParallelEnv(Timed(), "timed", "0", {"horizon": 10})
    decision = env.reset_decision(0)
    recorder = EpisodeRecorder(decision, env.gamma)
    for actions in joint_actions:
        decision = env.step_decision(actions)
        recorder.add(decision)
    assert decision.terminated and decision.t == 4
    return recorder.finish(), env
