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
