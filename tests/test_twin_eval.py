"""A policy trained on the abstract warehouse runs on the physics twin: ``twin eval --fidelity physics`` (issue 5)."""

import re

import pytest

from learners.runner import load_policy
from twin.cli import main

TINY = ["warehouse-a", "-o", "horizon=20", "--learner", "mac_iaicc", "--episodes", "4", "--set", "eval_every=4",
        "--set", "eval_episodes=1", "--set", "episodes_per_train=4", "--envs", "2", "--no-progress"]


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    out = tmp_path_factory.mktemp("abstract-run")
    assert main(["train", *TINY, "--out", str(out)]) == 0
    return out / "checkpoint.pt"


def test_an_abstract_checkpoint_loads_on_the_twin(checkpoint):
    policy = load_policy(checkpoint, fidelity="physics")
    env = policy.make_env()
    assert env.fidelity == "physics" and env.horizon == 20
    assert policy.make_trained_env().fidelity == "abstract"


def test_eval_on_the_twin_prints_both_returns_side_by_side(checkpoint, capsys):
    code = main(["eval", str(checkpoint), "--fidelity", "physics", "--episodes", "2", "--envs", "1"])
    out, err = capsys.readouterr()
    assert code == 0, err
    number = r"-?\d+\.\d+ ± \d+\.\d+"
    for label in ("greedy", "sampled"):
        rows = {m.group(1): m.group(0) for m in re.finditer(rf"^{label}\s+(abstract|physics)\s+{number}\s+{number}$",
                                                            out, re.M)}
        assert set(rows) == {"abstract", "physics"}, out
        assert re.search(rf"^{label}\s+transfer gap \(physics - abstract, discounted\): [-+]\d", out, re.M), out
