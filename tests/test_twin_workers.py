"""Environments in worker processes (twin.workers) and training on the physics twin with them (issue 5)."""

import json

from twin.cli import main
from twin.registry import make
from twin.workers import EnvWorkers, reset_all, step_all


def _play(envs, seeds, ticks):
    """Fixed actions (the ready agents' first macro-action) from each seed: the decisions' (t, state) trace."""
    trace = [[] for _ in envs]
    decisions = reset_all(envs, seeds)
    for _ in range(ticks):
        live = [k for k, d in enumerate(decisions) if not d.done]
        if not live:
            break
        stepped = step_all([envs[k] for k in live], [[0] * len(decisions[k].ready) for k in live])
        for k, d in zip(live, stepped):
            decisions[k] = d
            trace[k].append((d.t, d.state.tolist(), d.reward))
    return trace


def test_remote_envs_give_the_decisions_of_local_ones():
    seeds = [5, 6]
    with EnvWorkers("warehouse-a", n_envs=2, fidelity="physics", processes=2, horizon=4) as pool:
        remote = _play(pool.envs, seeds, 6)
        assert pool.envs[0].domain.obs_sizes == make("warehouse-a").domain.obs_sizes
        assert pool.envs[1].version.startswith("physics-") and pool.envs[1].horizon == 4
    local = [make("warehouse-a", fidelity="physics", horizon=4) for _ in seeds]
    assert _play(local, seeds, 6) == remote


def test_train_on_the_twin_with_rollout_workers(tmp_path):
    out = tmp_path / "run"
    code = main(["train", "warehouse-a", "--fidelity", "physics", "-o", "horizon=6", "--learner", "mac_iac",
                 "--episodes", "2", "--envs", "2", "--set", "episodes_per_train=2", "--set", "eval_every=2",
                 "--set", "eval_episodes=1", "--set", "processes=2", "--no-progress", "--out", str(out)])
    assert code == 0
    config = json.loads((out / "config.json").read_text())
    assert config["scenario"]["fidelity"] == "physics" and config["run"]["processes"] == 2
    assert [line.split(",")[0] for line in (out / "log.csv").read_text().splitlines()[1:]] == ["0", "2"]
