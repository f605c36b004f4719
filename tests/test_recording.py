"""Rerun recordings: written as the episode runs, read back with rerun's own reader."""

import pytest

import twin
from twin.cli import main
from twin.policies import RandomPolicy
from twin.registry import entry
from twin.viz.reader import entity_rows
from twin.viz.recorder import EpisodeRecorder

SCENARIOS = ["box-pushing", "capture-target", "overcooked-a", "overcooked-b", "warehouse-a", "warehouse-e"]


def recorded_episode(tmp_path, scenario_id, seed=0, **options):
    """Run one scripted episode with a recorder; return the decisions taken and the rows read back."""
    env = twin.make(scenario_id, **options)
    recorder = EpisodeRecorder(tmp_path / f"{scenario_id}.rrd", env)
    recorder.attach()
    policy = entry(scenario_id).module.scripted_policy(env.domain)
    decision = env.reset_decision(seed)
    starts = {a: [] for a in env.possible_agents}
    while not decision.done:
        actions = policy.act(decision)
        for i, agent in enumerate(env.possible_agents):
            if decision.ready[i]:
                starts[agent].append((decision.t, env.domain.action_names[i][actions[i]]))
        decision = env.step_decision(actions)
    recorder.close()
    return env, decision, starts, entity_rows(recorder.path)


@pytest.mark.parametrize("scenario_id", SCENARIOS)
def test_one_episode_reads_back(tmp_path, scenario_id):
    env, last, starts, rows = recorded_episode(tmp_path, scenario_id)
    for path in ["scene/agents", "team/reward", "team/return", "scenario"]:
        assert path in rows, f"{path} missing from {sorted(rows)}"
    assert len(rows["team/reward"]) == last.t  # one frame per tick
    assert rows["team/return"][-1]["Scalars:scalars"] == [pytest.approx(env.engine.episode_return)]
    for agent in env.possible_agents:
        assert len(rows[f"macro/{agent}"]) == last.t
        events = [(row["episode_tick"], row["TextLog:text"][0]) for row in rows[f"timeline/{agent}"]]
        started = [(t, text.removeprefix("start ")) for t, text in events if text.startswith("start ")]
        assert started == starts[agent]
        ended = [text for _, text in events if text.startswith("end ")]
        assert len(ended) == len(started)  # every macro-action ends, at the latest with the episode


def test_recording_does_not_change_the_episode(tmp_path):
    plain = twin.make("warehouse-b")
    recorded = twin.make("warehouse-b")
    recorder = EpisodeRecorder(tmp_path / "w.rrd", recorded)
    recorder.attach()
    for env in (plain, recorded):
        policy = RandomPolicy(env.domain, seed=3)
        d = env.reset_decision(3)
        while not d.done:
            d = env.step_decision(policy.act(d))
    recorder.close()
    assert plain.engine.episode_return == recorded.engine.episode_return
    assert plain.engine.t == recorded.engine.t


def test_record_every_keeps_only_every_kth_episode(tmp_path, capsys):
    path = tmp_path / "every.rrd"
    assert main(["rollout", "box-pushing", "--policy", "scripted", "--episodes", "5",
                 "--record", str(path), "--record-every", "2"]) == 0
    assert "recorded 3 episode(s)" in capsys.readouterr().out
    rows = entity_rows(path)
    assert sorted({row["episode"] for row in rows["team/reward"]}) == [0, 1, 2]
    assert len(rows["team/reward"]) == 3 * 6


def test_view_of_a_missing_file_is_a_clear_error(tmp_path, capsys):
    assert main(["view", str(tmp_path / "nothing.rrd")]) == 2
    assert "no recording file" in capsys.readouterr().err


TINY_TRAINING = ["box-pushing", "-o", "grid=4", "--learner", "mac_iac", "--episodes", "8", "--set", "eval_every=4",
                 "--set", "eval_episodes=2", "--set", "episodes_per_train=4", "--envs", "2", "--no-progress"]


def recorded_episodes(path):
    return sorted({row["episode"] for row in entity_rows(path)["team/reward"]})


def test_train_records_every_kth_evaluation(tmp_path, capsys):
    evals = tmp_path / "evals"
    assert main(["train", *TINY_TRAINING, "--out", str(tmp_path / "run"), "--record", str(evals),
                 "--record-every-eval", "2"]) == 0
    assert sorted(p.name for p in evals.iterdir()) == ["eval-0000000.rrd", "eval-0000008.rrd"]  # evaluations 0, 4, 8
    for path in evals.iterdir():  # the episodes the first of the two evaluation environments ran
        assert recorded_episodes(path) == [0]
    one = tmp_path / "all.rrd"
    assert main(["train", *TINY_TRAINING, "--out", str(tmp_path / "run2"), "--record", str(one)]) == 0
    assert recorded_episodes(one) == [0, 1, 2]
    capsys.readouterr()


def test_eval_records_the_greedy_episodes(tmp_path, capsys):
    assert main(["train", *TINY_TRAINING, "--out", str(tmp_path / "run")]) == 0
    path = tmp_path / "eval.rrd"
    assert main(["eval", str(tmp_path / "run" / "checkpoint.pt"), "--episodes", "3", "--envs", "1",
                 "--record", str(path), "--record-every", "2"]) == 0
    assert "recorded 2 episode(s)" in capsys.readouterr().out
    assert recorded_episodes(path) == [0, 1]
