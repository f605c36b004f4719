"""Every learner learns only from macro-actions that terminated (hand-worked, as the reference squeezes).

The end of an episode cuts still-running macro-actions short.  The reference
keeps a per-agent transition only where the agent's macro-action is done
(Mac-IAC, Mac-IAICC, the actors of Naive Mac-IACC, the Q-learners' Mac-CERTs)
and a joint transition only where some agent's is (Mac-CAC, the critic of
Naive Mac-IACC, the Mac-JERTs of Mac-Cen-Q and the centralized Q-nets); the
transition before a dropped one is then bootstrapped rather than terminal.
"""

import numpy as np
import pytest
import torch

from learners.actor_critic import ActorCriticConfig, CentralizedCriticConfig, TransitionBatch
from learners.base import EnvSpec
from learners.buffers import (EpisodeRecorder, episode_from_state, episode_state, mac_certs, mac_iaicc, mac_jerts,
                              terminated_mac_certs, terminated_mac_jerts)
from learners.mac_cac import MacCAC
from learners.mac_iac import MacIAC
from learners.mac_cen_q import jert_rows
from learners.mac_iaicc import MacIAICC
from learners.naive_mac_iacc import NaiveMacIACC
from learners.targets import td_targets
from learners.value_based import Window, cert_rows
from timed_domain import Timed, record
from twin.env import MacroParallelEnv

SPEC = EnvSpec(agents=("a", "b"), obs_sizes=(2, 2), n_actions=(3, 3), state_size=1, gamma=0.5)


def cut_episode():
    """a runs 2 ticks, then a 3-tick macro-action the task's end (tick 4) cuts off; b runs 1 + 3 ticks and finishes."""
    return record(([1, 0], [1, 2], [2, 2]))[0]


def all_cut_episode():
    """Both run 3 ticks, then 3-tick macro-actions that the task's end (tick 4) cuts off after one tick."""
    return record(([2, 2], [2, 2]))[0]


def truncated_episode(joint_actions, horizon=2):
    """Play ``joint_actions`` until the horizon cuts the episode."""
    env = MacroParallelEnv(Timed(), "timed", "0", {"horizon": horizon})
    decision = env.reset_decision(0)
    recorder = EpisodeRecorder(decision, env.gamma)
    for actions in joint_actions:
        decision = env.step_decision(actions)
        recorder.add(decision)
    assert decision.truncated
    return recorder.finish()


def test_the_episode_records_whose_macro_action_the_end_cut_off():
    ep = cut_episode()
    assert ep.tick.tolist() == [0, 1, 2, 4]
    assert ep.cut.tolist() == [True, False]
    assert all_cut_episode().cut.tolist() == [True, True]
    assert episode_from_state(episode_state(ep)).cut.tolist() == [True, False]


def test_a_cut_macro_action_leaves_no_transition_and_the_one_before_bootstraps():
    ep = cut_episode()
    assert mac_certs(ep, 0).start.tolist() == [0, 2]                 # plain Mac-CERTs keep the cut one, as terminal
    a = terminated_mac_certs(ep, 0)
    assert a.start.tolist() == [0] and a.end.tolist() == [2]
    assert a.reward.tolist() == pytest.approx([1 + 0.5 * 2]) and a.duration.tolist() == [2]
    assert a.terminal is False
    assert mac_iaicc(ep, 0).transitions is a
    b = terminated_mac_certs(ep, 1)                                   # b's last macro-action terminated: kept, terminal
    assert b.start.tolist() == [0, 1] and b.end.tolist() == [1, 3]
    assert b.reward.tolist() == pytest.approx([1, 2 + 0.5 * 4 + 0.25 * 8])
    assert b.terminal is True


def test_a_joint_transition_survives_while_one_agents_macro_action_terminated():
    j = terminated_mac_jerts(cut_episode())                           # b finished on the last tick: all three kept
    assert j.start.tolist() == [0, 1, 2] and j.end.tolist() == [1, 2, 3]
    assert j.reward.tolist() == pytest.approx([1, 2, 4 + 0.5 * 8])
    assert j.duration.tolist() == [1, 1, 2]
    assert j.terminal is True


def test_the_last_joint_transition_falls_out_when_every_agents_macro_action_was_cut():
    ep = all_cut_episode()
    assert ep.tick.tolist() == [0, 3, 4]
    assert mac_jerts(ep).start.tolist() == [0, 1]                     # plain Mac-JERTs keep the cut one, as terminal
    j = terminated_mac_jerts(ep)
    assert j.start.tolist() == [0] and j.end.tolist() == [1]
    assert j.reward.tolist() == pytest.approx([1 + 0.5 * 2 + 0.25 * 4]) and j.duration.tolist() == [3]
    assert j.terminal is False
    for agent in (0, 1):                                              # and each agent keeps only its first
        t = terminated_mac_certs(ep, agent)
        assert t.end.tolist() == [1] and t.duration.tolist() == [3] and t.terminal is False


def test_the_td_targets_of_the_cut_episodes_by_hand():
    ep = cut_episode()
    v_next = torch.tensor([[7.0, 9.0]])                               # V^-(x) at each transition's end, made up
    a = TransitionBatch.of([terminated_mac_certs(ep, 0)], ep.gamma)
    y_a = td_targets(a.reward, a.discount, v_next[:, :1] * a.not_done, a.mask)
    assert y_a[0].tolist() == pytest.approx([2.0 + 0.25 * 7.0])         # bootstrapped from x at a's decision point k=2
    b = TransitionBatch.of([terminated_mac_certs(ep, 1)], ep.gamma)
    y_b = td_targets(b.reward, b.discount, v_next * b.not_done, b.mask)
    assert y_b[0].tolist() == pytest.approx([1.0 + 0.5 * 7.0, 6.0])     # b's last one ends the task: no bootstrap
    j = TransitionBatch.of([terminated_mac_jerts(all_cut_episode())], ep.gamma)
    y_j = td_targets(j.reward, j.discount, v_next[:, :1] * j.not_done, j.mask)
    assert y_j[0].tolist() == pytest.approx([3.0 + 0.125 * 7.0])        # gamma^3: the joint macro-action lasted 3 ticks


def test_the_q_learners_rows_leave_the_cut_macro_actions_out():
    """Rows' columns: start, end, action, reward, gamma**duration, gamma**start tick, done."""
    ep = cut_episode()
    whole = Window(0, int(ep.tick[-1]) - 1)
    a, b = cert_rows(ep, whole, 0, ep.gamma).columns, cert_rows(ep, whole, 1, ep.gamma).columns
    assert a[:, [0, 1, 6]].tolist() == [[0, 2, 0]]                   # a's cut last macro-action: no row, no done
    assert a[0, 3] == pytest.approx(1 + 0.5 * 2) and a[0, 4] == pytest.approx(0.25)
    assert b[:, [0, 1, 6]].tolist() == [[0, 1, 0], [1, 3, 1]]       # b's last one ended the task
    spec = EnvSpec(agents=("a", "b"), obs_sizes=(2, 2), n_actions=(3, 3), state_size=1, gamma=ep.gamma)
    assert jert_rows(ep, whole, spec, True).columns[:, [0, 1, 6]].tolist() == [[0, 1, 0], [1, 2, 0], [2, 3, 1]]
    every_cut = all_cut_episode()
    joint = jert_rows(every_cut, Window(0, int(every_cut.tick[-1]) - 1), spec, True)
    assert joint.columns[:, [0, 1, 6]].tolist() == [[0, 1, 0]] and len(joint.history) == 2


def _parameters(learner, names):
    return {n: [p.detach().clone() for p in learner.modules[n].parameters()] for n in names}


def _unchanged(before, learner):
    return {n: all(torch.equal(p, q) for p, q in zip(ps, learner.modules[n].parameters())) for n, ps in before.items()}


LEARNERS = [
    (MacIAC, ActorCriticConfig(), ["actor_0", "critic_0", "actor_1", "critic_1"]),
    (MacIAICC, CentralizedCriticConfig(critic="state"), ["actor_0", "critic_0", "actor_1", "critic_1"]),
    (NaiveMacIACC, CentralizedCriticConfig(critic="history"), ["actor_0", "actor_1", "critic"]),
]


@pytest.mark.parametrize("cls, config, names", LEARNERS, ids=[c.name for c, _, _ in LEARNERS])
def test_an_agent_whose_only_macro_action_was_cut_learns_nothing(cls, config, names):
    """a's first macro-action runs past the horizon (no terminated transition); b's two one-tick ones terminate."""
    episodes = [truncated_episode([[2, 0], [2, 0]]) for _ in range(2)]
    assert episodes[0].cut.tolist() == [True, False] and len(terminated_mac_certs(episodes[0], 0)) == 0
    torch.manual_seed(0)
    learner = cls(SPEC, config)
    before = _parameters(learner, names)
    losses = learner.update(episodes, epsilon=0.1)
    assert all(np.isfinite(v) for v in losses.values())
    unchanged = _unchanged(before, learner)
    assert {n for n, same in unchanged.items() if same} == {n for n in names if n.endswith("_0")}


def test_mac_cac_learns_nothing_from_an_episode_whose_only_joint_macro_action_was_cut():
    episodes = [truncated_episode([[2, 2]])]
    assert len(mac_jerts(episodes[0])) == 1 and len(terminated_mac_jerts(episodes[0])) == 0
    learner = MacCAC(SPEC, ActorCriticConfig())
    before = _parameters(learner, ["actor", "critic"])
    losses = learner.update(episodes, epsilon=0.1)
    assert all(np.isfinite(v) for v in losses.values())
    assert _unchanged(before, learner) == {"actor": True, "critic": True}


@pytest.mark.parametrize("cls, config", [(MacCAC, ActorCriticConfig()), *[(c, k) for c, k, _ in LEARNERS]],
                         ids=["mac_cac", *[c.name for c, _, _ in LEARNERS]])
def test_every_actor_critic_learner_updates_on_episodes_with_cut_macro_actions(cls, config):
    learner = cls(SPEC, config)
    before = _parameters(learner, [n for n in learner.optimizers])
    losses = learner.update([cut_episode(), all_cut_episode()], epsilon=0.1)
    assert all(np.isfinite(v) for v in losses.values())
    assert not any(_unchanged(before, learner).values())
