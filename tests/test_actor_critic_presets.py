"""Every actor-critic preset runs the reference's protocol, not only its hyper-parameters.

All of MacroMARL's actor-critic commands (Mac-IAC, Mac-CAC, Naive Mac-IACC,
Mac-IAICC and their primitive IAC/CAC baselines, on Box Pushing, Overcooked
and Warehouse) go through ``pg_based_main.py`` and the same ``EnvsRunner.run``:
each batch is the first ``train_freq`` episodes to finish on ``n_env`` lockstep
environments, and evaluation samples the policy without ε (benchmarks/RESULTS.md,
"The reference's protocol for every actor-critic preset").  A preset left at the
runner's defaults ("every" episode to its end, greedy evaluation) trains and
scores another protocol.  Box Pushing keeps greedy evaluation on purpose: SPEC §9
measures it against the optimal return, a deterministic policy's figure.  The
``quick`` presets are test smoke settings, not reference runs, and keep the defaults.
Each learner also trains under that protocol with a batch larger than its row of
environments (``ma_iac_bp12``: 16 episodes on 8), which the reference allows.
"""

import pytest

from learners import checkpoint
from learners.presets import presets, resolve_setup
from learners.runner import train

ACTOR_CRITIC = ("mac_iac", "mac_cac", "naive_mac_iacc", "mac_iaicc")
CASES = [(learner, p) for learner in ACTOR_CRITIC for p in presets(learner)]


def expected_protocol(preset) -> tuple[str, str]:
    if preset.name == "quick":
        return "every", "greedy"
    if preset.scenario == "box-pushing":
        return "first-finished", "greedy"
    assert preset.scenario.startswith(("warehouse-", "overcooked-")), f"no protocol rule for {preset.scenario}"
    return "first-finished", "sample"


@pytest.mark.parametrize("learner, chosen", CASES, ids=[f"{learner}/{p.name}" for learner, p in CASES])
def test_every_actor_critic_preset_follows_the_reference_runner(learner, chosen):
    setup = resolve_setup(learner, chosen.scenario, preset_name=chosen.name)
    assert setup.preset == f"{learner}/{chosen.name}"
    assert (setup.run.collection, setup.run.eval_mode) == expected_protocol(chosen)


def test_the_four_learners_have_reference_presets_on_every_domain():
    scenarios = {(learner, p.scenario.split("-")[0]) for learner, p in CASES if p.name != "quick"}
    assert scenarios == {(learner, domain) for learner in ACTOR_CRITIC for domain in ("box", "warehouse", "overcooked")}


@pytest.mark.parametrize("scenario", ["warehouse-c", "warehouse-e"])
def test_mac_iaicc_warehouse_batches_equal_the_envs(scenario):
    setup = resolve_setup("mac_iaicc", scenario)
    assert setup.run.slots == setup.run.episodes_per_train     # --n_env equals --train_freq in both commands


@pytest.mark.parametrize("learner", ACTOR_CRITIC)
def test_each_learner_trains_with_its_presets_protocol_on_fewer_envs_than_a_batch(learner, tmp_path):
    short = {"episodes": 12, "eval_every": 4, "eval_episodes": 2, "episodes_per_train": 4, "envs": 2}
    setup = resolve_setup(learner, "warehouse-a", overrides=short)
    assert (setup.run.collection, setup.run.eval_mode) == ("first-finished", "sample")
    result = train(setup, tmp_path, progress=False)
    assert result.finished and [e[0] for e in result.evaluations] == [0, 4, 8, 12]
    state = checkpoint.load(tmp_path / "checkpoint.pt")["runner"]
    assert state["episodes"] == 12 and state["started"] >= 12     # batches of 4 from 2 restarting envs
