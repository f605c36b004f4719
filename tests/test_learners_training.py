"""Every learner learns: a few hundred episodes beat random play by a clear margin."""

import numpy as np
import pytest

import twin
from learners.presets import build_configs, preset
from learners.runner import TrainSetup, train
from twin.policies import RandomPolicy
from twin.rollout import run_episode

LEARNERS = ["mac_iac", "mac_cac", "naive_mac_iacc", "mac_iaicc", "mac_dec_q", "mac_cen_q", "macdec_ddrqn",
            "parallel_macdec_ddrqn"]


@pytest.fixture(scope="module")
def random_play():
    """Random play on the quick scenario, scored like an evaluation: means of 10 discounted returns.

    Returns (mean, best window of 10 over 40 seeds' windows).
    """
    quick = preset("mac_iac", "quick")
    env = twin.make(quick.scenario, **quick.scenario_options)
    returns = np.array([run_episode(env, RandomPolicy(env.domain, s), seed=s).discounted_return for s in range(400)])
    return returns.mean(), returns.reshape(40, 10).mean(1).max()


@pytest.mark.parametrize("learner", LEARNERS)
def test_learner_beats_random_play(learner, random_play, tmp_path):
    quick = preset(learner, "quick")
    episodes = quick.hyperparameters["episodes"]
    run, config = build_configs(learner, {**quick.hyperparameters, "eval_every": episodes // 2,
                                          "checkpoint_every": episodes})
    setup = TrainSetup(quick.scenario, quick.scenario_options, learner, run, config, seed=0)
    result = train(setup, tmp_path, progress=False)
    random_mean, random_best = random_play
    first, final = result.evaluations[0][1], result.evaluations[-1][1]
    assert result.finished and result.episodes == run.episodes
    # random play averages about -24 and its best 10-episode windows stay below about +6 (pushing
    # a small box is worth about +18; the big box +282, but random play rarely manages it)
    assert final > random_best + 10, (learner, final, random_mean, random_best, result.evaluations)
    assert final > first + 10


@pytest.mark.parametrize("learner", ["mac_cen_q", "macdec_ddrqn"])
def test_q_learners_train_on_short_windows_of_macro_action_episodes(learner, tmp_path):
    """Windows of a few ticks often hold no transition of some agent; training must take that in stride."""
    settings = {**preset(learner, "quick").hyperparameters, "episodes": 12, "trace_ticks": 3,
                "train_every_ticks": 5, "start_train_episodes": 2, "eval_every": 12, "eval_episodes": 1}
    run, config = build_configs(learner, settings)
    result = train(TrainSetup("box-pushing", {"grid": 4, "horizon": 20}, learner, run, config), tmp_path,
                   progress=False)
    assert result.finished and result.episodes == 12


def test_q_learners_explore_fully_through_the_warm_up_and_start_their_schedules_after_it(tmp_path, monkeypatch):
    """As in the reference: ε stays at its start and the hysteresis β starts at its first value when training
    begins, both moving linearly from the end of the warm-up."""
    from learners.mac_dec_q import MacDecQ

    betas = []
    step = MacDecQ.train_step
    monkeypatch.setattr(MacDecQ, "train_step", lambda self, beta: betas.append(beta) or step(self, beta))
    settings = {**preset("mac_dec_q", "quick").hyperparameters, "episodes": 8, "eval_every": 1, "eval_episodes": 1,
                "epsilon_start": 1.0, "epsilon_end": 0.2, "epsilon_decay_episodes": 4, "start_train_episodes": 4,
                "hysteresis_start": 0.2, "hysteresis_end": 0.6, "hysteresis_decay_episodes": 4,
                "train_every_ticks": 1, "episodes_per_train": 1}
    run, config = build_configs("mac_dec_q", settings)
    train(TrainSetup("box-pushing", {"grid": 4, "horizon": 20}, "mac_dec_q", run, config), tmp_path, progress=False)
    rows = (tmp_path / "log.csv").read_text().splitlines()[1:]
    epsilon = {int(r.split(",")[0]): float(r.split(",")[4]) for r in rows}
    assert [epsilon[k] for k in range(9)] == pytest.approx([1.0] * 5 + [0.8, 0.6, 0.4, 0.2])
    assert betas[0] == pytest.approx(0.2) and betas[-1] == pytest.approx(0.2 + 0.4 * 4 / 4)
    assert sorted(set(np.round(betas, 6))) == pytest.approx([0.2, 0.3, 0.4, 0.5, 0.6])
