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
