"""A run stopped after a checkpoint and resumed continues exactly as the uninterrupted run."""

import csv
import dataclasses
import json

import pytest
import torch

from learners import checkpoint
from learners.presets import build_configs, preset, resumed_setup
from learners.runner import TrainSetup, train


def quick_setup(learner):
    quick = preset(learner, "quick")
    settings = {**quick.hyperparameters, "episodes": 48, "eval_every": 8, "checkpoint_every": 16,
                "episodes_per_train": 4, "envs": 4}
    run, config = build_configs(learner, settings)
    return TrainSetup(quick.scenario, quick.scenario_options, learner, run, config, seed=3)


def rows(path):
    with open(path) as f:
        return [{k: v for k, v in row.items() if k != "wall_time"} for row in csv.DictReader(f)]


def assert_same_state(a, b, where=""):
    if isinstance(a, torch.Tensor):
        assert torch.equal(a, b), where
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            assert_same_state(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same_state(x, y, f"{where}[{i}]")
    else:
        assert a == b, where


@pytest.mark.parametrize("learner", ["mac_iaicc", "mac_cen_q"])
def test_resume_continues_bit_for_bit(learner, tmp_path):
    whole, pieces = tmp_path / "whole", tmp_path / "pieces"
    train(quick_setup(learner), whole, progress=False)

    crashed = train(quick_setup(learner), pieces, progress=False, stop_at=28)
    assert not crashed.finished and crashed.episodes == 28
    saved = checkpoint.load(pieces / "checkpoint.pt")
    assert saved["runner"]["episodes"] == 16          # what the crash lost is redone from here
    assert len(rows(pieces / "log.csv")) > saved["runner"]["rows"]

    resumed = train(quick_setup(learner), pieces, resume=True, progress=False)
    assert resumed.finished and resumed.episodes == 48
    assert rows(pieces / "log.csv") == rows(whole / "log.csv")
    a, b = checkpoint.load(whole / "checkpoint.pt"), checkpoint.load(pieces / "checkpoint.pt")
    assert_same_state(a["learner"], b["learner"], "learner")
    assert_same_state(a["rng"], b["rng"], "rng")


def test_resume_refuses_a_different_configuration(tmp_path):
    setup = quick_setup("mac_iac")
    train(setup, tmp_path, progress=False, stop_at=16)
    setup.learner_config.actor_lr = 0.1
    with pytest.raises(checkpoint.CheckpointError, match="actor_lr"):
        train(setup, tmp_path, resume=True, progress=False)


def test_a_stop_request_checkpoints_where_it_stops_and_resume_continues_bit_for_bit(tmp_path):
    whole, pieces = tmp_path / "whole", tmp_path / "pieces"
    train(quick_setup("mac_iaicc"), whole, progress=False)

    asked = []

    def stop_on_third_ask():
        asked.append(1)
        return len(asked) >= 3

    stopped = train(quick_setup("mac_iaicc"), pieces, progress=False, stop_requested=stop_on_third_ask)
    assert not stopped.finished and stopped.episodes == 8      # two iterations of 4 episodes, then the stop
    assert checkpoint.load(pieces / "checkpoint.pt")["runner"]["episodes"] == 8   # nothing lost

    resumed = train(quick_setup("mac_iaicc"), pieces, resume=True, progress=False)
    assert resumed.finished and rows(pieces / "log.csv") == rows(whole / "log.csv")
    a, b = checkpoint.load(whole / "checkpoint.pt"), checkpoint.load(pieces / "checkpoint.pt")
    assert_same_state(a["learner"], b["learner"], "learner")


def test_a_finished_run_resumed_with_more_episodes_continues(tmp_path):
    """``twin train --episodes N --resume`` lengthens a run (N is recorded as an override, not a new configuration)."""
    setup = quick_setup("mac_iaicc")
    setup.run.episodes, setup.overrides = 16, {"episodes": 16}
    assert train(setup, tmp_path, progress=False).finished
    longer = quick_setup("mac_iaicc")
    longer.run.episodes, longer.overrides = 24, {"episodes": 24}
    resumed = train(longer, tmp_path, resume=True, progress=False)
    assert resumed.finished and resumed.episodes == 24


def test_a_run_resumes_with_its_recorded_settings_after_its_preset_changed(tmp_path):
    """A preset edited since the run started does not block ``--resume``: the run keeps the settings it recorded."""
    setup = quick_setup("mac_iac")
    assert not train(setup, tmp_path, progress=False, stop_at=16).finished
    edited = quick_setup("mac_iac")
    edited.learner_config.actor_lr, edited.run.collection = 0.1, "first-finished"
    edited.run.vector = not setup.run.vector      # a rollout choice this session may make anew
    with pytest.raises(checkpoint.CheckpointError, match="actor_lr"):
        train(edited, tmp_path, resume=True, progress=False)
    continued = resumed_setup(edited, tmp_path)
    assert continued.learner_config == setup.learner_config
    assert continued.run == dataclasses.replace(setup.run, vector=edited.run.vector)
    assert train(continued, tmp_path, resume=True, progress=False).finished


def test_a_resuming_command_that_changes_a_setting_is_refused(tmp_path):
    setup = quick_setup("mac_iac")
    train(setup, tmp_path, progress=False, stop_at=16)
    changed = quick_setup("mac_iac")
    changed.overrides = {"actor_lr": 0.1}
    with pytest.raises(checkpoint.CheckpointError, match="actor_lr"):
        train(resumed_setup(changed, tmp_path), tmp_path, resume=True, progress=False)


def test_a_run_recorded_before_a_setting_existed_resumes_with_its_default(tmp_path):
    """Settings added to the code later (here the Q-learners' ``explore_with_history``) take their defaults for
    an older run; changing one is still refused."""
    setup = quick_setup("mac_dec_q")
    train(setup, tmp_path, progress=False, stop_at=16)
    config = tmp_path / "config.json"
    recorded = json.loads(config.read_text())
    del recorded["hyperparameters"]["explore_with_history"]
    config.write_text(json.dumps(recorded))
    changed = quick_setup("mac_dec_q")
    changed.learner_config.explore_with_history = False
    with pytest.raises(checkpoint.CheckpointError, match="explore_with_history"):
        train(changed, tmp_path, resume=True, progress=False)
    assert train(resumed_setup(setup, tmp_path), tmp_path, resume=True, progress=False).finished
