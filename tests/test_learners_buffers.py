"""Squeezing, TD targets and acting, on hand-worked examples (thesis Ch. 5 squeezing figures)."""

import numpy as np
import pytest
import torch

import twin
from learners.actors import (CentralizedController, DecentralizedController, conditional_mask, greedy_head,
                             softmax_head)
from learners.buffers import EpisodeRecorder, joint_observations, mac_certs, mac_iaicc, mac_jerts
from learners.exploration import LinearSchedule, epsilon_soft_log_probs, epsilon_soft_probs, sample
from learners.mac_cen_q import next_point_masks
from learners.networks import RecurrentNet
from learners.runner import run_episodes
from learners.sources import as_slots
from learners.targets import lambda_returns, n_step_returns
from learners.value_based import EpisodeReplay, Window, sample_episodes, within
from timed_domain import Timed, record
from twin.env import MacroParallelEnv


def hand_worked_episode():
    """Agent a runs 2 + 2 ticks, agent b 1 + 3 ticks (the thesis's Mac-CAC figure, with rewards 1, 2, 4, 8)."""
    return record(([1, 0], [1, 2], [1, 2]))


def test_the_recorded_decision_points():
    ep, env = hand_worked_episode()
    assert ep.tick.tolist() == [0, 1, 2, 4]
    assert ep.ready.tolist() == [[True, True], [False, True], [True, False], [True, True]]
    assert ep.macro.tolist() == [[1, 0], [1, 2], [1, 2]]
    assert ep.ret == 15.0
    # 1 + .5*2 + .25*4 + .125*8, and the core's own book agrees
    assert ep.discounted_return == pytest.approx(4.0)
    assert ep.discounted_return == pytest.approx(env.engine.episode_discounted_return)


def test_mac_certs_keep_each_agents_own_decision_points():
    ep, _ = hand_worked_episode()
    a = mac_certs(ep, 0)
    assert a.start.tolist() == [0, 2] and a.end.tolist() == [2, 3]          # joint point 1 is squeezed out
    assert a.action.tolist() == [1, 1]
    assert a.reward.tolist() == pytest.approx([1 + 0.5 * 2, 4 + 0.5 * 8])   # r^c discounted within the macro
    assert a.duration.tolist() == [2, 2]
    b = mac_certs(ep, 1)
    assert b.start.tolist() == [0, 1] and b.end.tolist() == [1, 3]          # joint point 2 is squeezed out
    assert b.action.tolist() == [0, 2]
    assert b.reward.tolist() == pytest.approx([1, 2 + 0.5 * 4 + 0.25 * 8])
    assert b.duration.tolist() == [1, 3]
    assert b.start_tick.tolist() == [0, 1]
    assert a.terminal and b.terminal


def test_mac_jerts_keep_every_joint_termination():
    ep, _ = hand_worked_episode()
    j = mac_jerts(ep)
    assert j.start.tolist() == [0, 1, 2] and j.end.tolist() == [1, 2, 3]
    assert j.action.tolist() == [[1, 0], [1, 2], [1, 2]]
    assert j.reward.tolist() == pytest.approx([1, 2, 4 + 0.5 * 8])
    assert j.duration.tolist() == [1, 1, 2]


def test_mac_iaicc_reads_the_joint_sequence_but_learns_at_the_agents_terminations():
    ep, _ = hand_worked_episode()
    view = mac_iaicc(ep, 1)
    assert view.joint_length == 4                                            # the critic's GRU sees k = 0..3
    assert view.transitions.start.tolist() == [0, 1] and view.transitions.end.tolist() == [1, 3]
    assert view.transitions.reward.tolist() == pytest.approx([1, 6])
    x = joint_observations(ep)
    assert x.shape == (4, 4)
    assert x[2].tolist() == [0, 2, 1, 1]    # agent b is busy at k=2: it holds its macro-observation from k=1


def test_a_truncated_episode_is_bootstrapped_and_a_busy_agents_last_macro_is_cut():
    env = MacroParallelEnv(Timed(), "timed", "0", {"horizon": 3})
    decision = env.reset_decision(0)
    recorder = EpisodeRecorder(decision, env.gamma)
    while not decision.done:
        decision = env.step_decision([2, 2])
        recorder.add(decision)
    ep = recorder.finish()
    assert ep.truncated and not ep.terminated
    a = mac_certs(ep, 0)
    assert a.terminal is False and a.duration.tolist() == [3]
    assert a.reward.tolist() == pytest.approx([1 + 0.5 * 2 + 0.25 * 4])


def test_n_step_and_lambda_returns_by_hand():
    r = torch.tensor([[1.0, 2.0, 4.0, 0.0]])
    d = torch.tensor([[0.5, 0.25, 0.5, 1.0]])        # gamma ** tau per transition
    v = torch.tensor([[10.0, 20.0, 40.0, 0.0]])      # V^-(h') per transition, terminal already zeroed
    mask = torch.tensor([[1.0, 1.0, 1.0, 0.0]])
    one = n_step_returns(r, d, v, mask, 1)
    assert one[0, :3].tolist() == pytest.approx([1 + 0.5 * 10, 2 + 0.25 * 20, 4 + 0.5 * 40])
    two = n_step_returns(r, d, v, mask, 2)
    assert two[0, :3].tolist() == pytest.approx([1 + 0.5 * (2 + 0.25 * 20), 2 + 0.25 * (4 + 0.5 * 40), 24])
    mc = 1 + 0.5 * (2 + 0.25 * (4 + 0.5 * 40))
    assert n_step_returns(r, d, v, mask, 5)[0, 0].item() == pytest.approx(mc)
    assert lambda_returns(r, d, v, mask, 1.0)[0, 0].item() == pytest.approx(mc)
    assert lambda_returns(r, d, v, mask, 1e-9)[0].tolist() == pytest.approx(one[0].tolist())
    assert one[0, 3].item() == 0.0


def test_the_conditional_argmax_keeps_running_macro_actions_fixed():
    ready = np.array([[True, False], [False, False], [True, True]])
    macro = np.array([[0, 2], [1, 3], [0, 0]])
    mask = conditional_mask(ready, macro, (3, 4))
    assert np.flatnonzero(mask[0]).tolist() == [2, 6, 10]          # (any, 2)
    assert np.flatnonzero(mask[1]).tolist() == [1 * 4 + 3]          # (1, 3)
    assert mask[2].all()
    assert conditional_mask(np.zeros((0, 2), bool), np.zeros((0, 2), int), (3, 4)).shape == (0, 12)


def test_mac_cen_q_targets_keep_the_still_running_macro_actions():
    ep, _ = hand_worked_episode()
    masks = next_point_masks(ep, mac_jerts(ep), (3, 3))
    # after joint transition 0 agent a is still running macro 1; after transition 1, b runs macro 2
    assert np.flatnonzero(masks[0]).tolist() == [3, 4, 5]
    assert np.flatnonzero(masks[1]).tolist() == [2, 5, 8]
    assert masks[2].all()                       # the episode's end: nobody is busy


def test_epsilon_soft_policy_and_schedule():
    logits = torch.tensor([[2.0, 0.0, -1.0]])
    allowed = torch.tensor([[True, False, True]])
    p = epsilon_soft_log_probs(logits, 0.3, allowed).exp()[0]
    pi = torch.softmax(torch.tensor([2.0, -1.0]), 0).tolist()
    assert p.tolist() == pytest.approx([0.7 * pi[0] + 0.15, 0.0, 0.7 * pi[1] + 0.15])
    assert epsilon_soft_probs(logits.numpy(), 0.3, allowed.numpy())[0] == pytest.approx(p.numpy())
    schedule = LinearSchedule(1.0, 0.1, 100)
    assert [schedule(0), schedule(50), schedule(100), schedule(1000)] == pytest.approx([1.0, 0.55, 0.1, 0.1])
    draws = sample(np.tile([[0.2, 0.0, 0.8]], (20000, 1)), np.random.default_rng(0))
    assert 1 not in draws and abs((draws == 2).mean() - 0.8) < 0.02


def test_numpy_acting_step_matches_the_training_forward():
    torch.manual_seed(0)
    net = RecurrentNet(5, 3, (16, 8), 12)
    x = torch.randn(4, 7, 5)
    expected = net(x).detach().numpy()
    step, memory = net.snapshot(), net.initial_memory(4)
    for t in range(7):
        out, memory = step(x[:, t].numpy(), memory)
        assert out == pytest.approx(expected[:, t], abs=1e-5)


def _acting_setup(centralized: bool, head, **options):
    """Fresh random networks, a controller over them and two Box Pushing environments."""
    if centralized:
        nets = [RecurrentNet(10, 64)]
        controller = CentralizedController(nets[0], (8, 8), head, **options)
    else:
        nets = [RecurrentNet(5, 8), RecurrentNet(5, 8)]
        controller = DecentralizedController(nets, head, **options)
    return nets, controller, [twin.make("box-pushing", grid=6), twin.make("box-pushing", grid=6)]


def _assert_choices_are_argmaxes(ep, nets, centralized: bool, with_history: bool) -> None:
    """Every choice of ``ep`` is the argmax of a training-time forward over the squeezed history, or over each
    decision point's macro-observation alone (a one-step history each)."""
    def forward(net, x):
        x = torch.from_numpy(x)
        return (net(x[None])[0] if with_history else net(x[:, None])[:, 0]).detach()

    if centralized:
        scores = forward(nets[0], joint_observations(ep)[:-1])
        allowed = torch.from_numpy(conditional_mask(ep.ready[:-1], ep.macro, (8, 8)))
        chosen = scores.masked_fill(~allowed, -torch.inf).argmax(-1).numpy()
        assert chosen.tolist() == np.ravel_multi_index(ep.macro.T, (8, 8)).tolist()
    else:
        for i, net in enumerate(nets):
            t = mac_certs(ep, i)
            assert forward(net, ep.obs[i][t.start]).argmax(-1).tolist() == t.action.tolist()


@pytest.mark.parametrize("centralized", [False, True])
def test_acting_memory_follows_the_histories_the_learner_trains_on(centralized):
    """Greedy actions taken while acting are the argmax of a training-time forward over the squeezed history."""
    torch.manual_seed(1)
    nets, controller, envs = _acting_setup(centralized, softmax_head)
    for ep in run_episodes(envs, controller, [3, 4], "greedy", 0.0, np.random.default_rng(0)):
        assert ep.length > 2
        _assert_choices_are_argmaxes(ep, nets, centralized, with_history=True)


@pytest.mark.parametrize("centralized", [False, True])
def test_exploring_without_history_acts_on_the_current_macro_observation_alone(centralized):
    """The reference's Q-learners without --h_explore: every exploring choice is the network's on a one-step
    history, and only greedy play moves the memory."""
    torch.manual_seed(2)
    nets, controller, envs = _acting_setup(centralized, greedy_head, explore_with_history=False)
    for ep in run_episodes(envs, controller, [3, 4], "explore", 0.0, np.random.default_rng(0)):
        _assert_choices_are_argmaxes(ep, nets, centralized, with_history=False)
    decision = as_slots(envs[:1]).reset({0: 3})[0]
    for mode, keeps in (("explore", False), ("greedy", True)):
        memory = controller.initial_memory(1)
        controller.act(memory, [0], [decision], mode, 0.0, np.random.default_rng(0))
        assert bool(np.any(memory[0])) == keeps, mode


def test_traces_keep_the_transitions_that_end_inside_them():
    ep, _ = hand_worked_episode()          # decision points at ticks 0, 1, 2, 4: steps 0 … 3
    kept = {}
    for step in range(4):
        w = Window(step, step)
        kept[step] = (within(mac_jerts(ep), w, ep).start.tolist(), within(mac_certs(ep, 0), w, ep).start.tolist(),
                      within(mac_certs(ep, 1), w, ep).start.tolist())
    assert kept == {0: ([0], [], [0]), 1: ([1], [0], []), 2: ([], [], []), 3: ([2], [2], [1])}
    last = within(mac_certs(ep, 1), Window(3, 3), ep)
    assert last.terminal and not within(mac_certs(ep, 1), Window(0, 0), ep).terminal


def test_traces_are_drawn_like_the_reference_trace_replay():
    ep, _ = hand_worked_episode()
    replay = EpisodeReplay(0, 0)
    replay.add(ep)
    _, whole = sample_episodes(replay, 3, 0, np.random.default_rng(0))
    assert whole == [Window(0, 3)] * 3
    _, windows = sample_episodes(replay, 5000, 2, np.random.default_rng(0))
    counts = {w: windows.count(w) for w in set(windows)}
    # 4 ticks hold 4 + 2 - 1 = 5 traces: front-padded, full and end-padded windows
    assert set(counts) == {Window(0, 0), Window(0, 1), Window(1, 2), Window(2, 3), Window(3, 3)}
    assert all(abs(c / 5000 - 0.2) < 0.03 for c in counts.values())
