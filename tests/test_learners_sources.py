"""Training on the compiled vector environments gives the very run the Python environments give."""

import csv

import pytest

from learners import checkpoint
from learners.presets import build_configs
from learners.runner import TrainSetup, _episode_slots, train
from learners.sources import PythonSlots, VectorSlots
from test_learners_resume import assert_same_state

CASES = [  # (learner, scenario, options, collection): decentralized, centralized and two-policy acting
    ("mac_iaicc", "box-pushing", {"grid": 4}, "first-finished"),
    ("mac_cen_q", "box-pushing", {"grid": 4}, "every"),
    ("parallel_macdec_ddrqn", "capture-target", {}, "every"),
    ("mac_iac", "warehouse-a", {}, "every"),
]


def setup_for(learner, scenario, options, collection, vector):
    settings = {"episodes": 24, "eval_every": 8, "eval_episodes": 3, "episodes_per_train": 4, "envs": 4,
                "collection": collection, "vector": vector}
    run, config = build_configs(learner, settings)
    return TrainSetup(scenario, options, learner, run, config, seed=5)


def rows(path):
    with open(path) as f:
        return [{k: v for k, v in row.items() if k != "wall_time"} for row in csv.DictReader(f)]


@pytest.mark.parametrize("learner,scenario,options,collection", CASES)
def test_vector_run_equals_python_run(learner, scenario, options, collection, tmp_path):
    runs = {}
    for vector in (False, True):
        setup = setup_for(learner, scenario, options, collection, vector)
        assert isinstance(_episode_slots(setup, 2), VectorSlots if vector else PythonSlots)
        train(setup, tmp_path / str(vector), progress=False)
        runs[vector] = checkpoint.load(tmp_path / str(vector) / "checkpoint.pt")
    assert rows(tmp_path / "True" / "log.csv") == rows(tmp_path / "False" / "log.csv")
    assert_same_state(runs[True]["learner"], runs[False]["learner"], "learner")
    assert_same_state(runs[True]["rng"], runs[False]["rng"], "rng")

