"""``twin train`` / ``twin eval`` (through the twin.commands plugin hook), presets and bad input."""

import json
import signal
import subprocess
import sys
import time

import pytest

import twin
from learners import checkpoint
from learners.presets import PRESET_DIR, build_configs, matching_preset, presets, PresetError
from learners.registry import learner_names
from twin.cli import main, parse_assignment

TINY = ["box-pushing", "-o", "grid=4", "-o", "primitive=True", "--episodes", "8", "--set", "eval_every=4",
        "--set", "eval_episodes=2", "--set", "episodes_per_train=4", "--envs", "4", "--no-progress"]


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    assert main(["train", *TINY, "--learner", "mac_iaicc", "--out", str(out)]) == 0
    return out


def test_train_writes_log_config_and_checkpoint(trained):
    config = json.loads((trained / "config.json").read_text())
    assert config["learner"] == "mac_iaicc" and config["preset"] == "mac_iaicc/quick"
    assert config["scenario"]["id"] == "box-pushing" and config["scenario"]["version"] == twin.make("box-pushing").version
    assert config["scenario"]["options"] == {"grid": 4, "primitive": True, "horizon": 20}
    assert config["run"]["episodes"] == 8 and config["overrides"]["eval_episodes"] == 2
    assert config["overrides"]["envs"] == 4
    lines = (trained / "log.csv").read_text().splitlines()
    assert lines[0] == "episode,train_return,eval_return,eval_return_undiscounted,epsilon,wall_time"
    assert [line.split(",")[0] for line in lines[1:]] == ["0", "4", "8"]
    assert (trained / "checkpoint.pt").is_file() and not (trained / "checkpoint.pt.tmp").exists()


def test_eval_prints_greedy_and_sampled_returns(trained, capsys):
    code, out, err = run(capsys, "eval", trained / "checkpoint.pt", "--episodes", "3")
    assert code == 0, err
    greedy = next(line for line in out.splitlines() if line.startswith("greedy")).split()
    sampled = next(line for line in out.splitlines() if line.startswith("sampled")).split()
    assert len(greedy) == len(sampled) == 3
    assert all(isinstance(float(x), float) for x in greedy[1:] + sampled[1:])
    assert "mean discounted return" in out


def test_unknown_learner_and_preset_list_what_exists(capsys):
    code, _, err = run(capsys, "train", "box-pushing", "--learner", "mac_iacc")
    assert code == 2 and "unknown learner 'mac_iacc'" in err and "mac_iaicc" in err
    code, _, err = run(capsys, "train", "box-pushing", "--learner", "mac_iac", "--preset", "warehouse-z")
    assert code == 2 and "no preset 'warehouse-z'" in err and "warehouse-a" in err and "quick" in err


def test_bad_settings_are_named(capsys):
    code, _, err = run(capsys, "train", *TINY, "--learner", "mac_iac", "--set", "actor_rate=1")
    assert code == 2 and "actor_rate" in err and "actor_lr" in err
    code, _, err = run(capsys, "train", *TINY, "--learner", "mac_iac", "--set", "actor_lr=fast")
    assert code == 2 and "actor_lr" in err and "float" in err
    code, _, err = run(capsys, "train", *TINY, "--learner", "mac_iaicc", "--set", "critic=joint")
    assert code == 2 and "critic" in err


def test_settings_take_python_literals_and_the_presets_toml_booleans():
    assert parse_assignment("explore_with_history=false") == ("explore_with_history", False)
    assert parse_assignment("explore_with_history=True") == ("explore_with_history", True)
    assert parse_assignment("lr=3e-4") == ("lr", 3e-4)
    assert parse_assignment("exploration=cen") == ("exploration", "cen")
    _, config = build_configs("mac_cen_q", dict([parse_assignment("explore_with_history=true")]))
    assert config.explore_with_history is True


def test_a_learner_rejects_run_settings_it_cannot_use(capsys):
    code, _, err = run(capsys, "train", *TINY, "--learner", "parallel_macdec_ddrqn", "--envs", "1",
                       "--set", "episodes_per_train=1")
    assert code == 2 and "two environments" in err
    code, _, err = run(capsys, "train", *TINY, "--learner", "macdec_ddrqn", "--set", "exploration=both")
    assert code == 2 and "exploration" in err


def test_an_existing_run_needs_resume(trained, capsys):
    code, _, err = run(capsys, "train", *TINY, "--learner", "mac_iaicc", "--out", trained)
    assert code == 2 and "--resume" in err


def test_unreadable_checkpoints(tmp_path, capsys):
    code, _, err = run(capsys, "eval", tmp_path / "missing.pt")
    assert code == 2 and "no checkpoint file" in err
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"not a checkpoint at all")
    code, _, err = run(capsys, "eval", garbage)
    assert code == 2 and "cannot read checkpoint" in err


def test_checkpoints_that_do_not_fit_the_scenario(trained, capsys):
    ckpt = trained / "checkpoint.pt"
    code, _, err = run(capsys, "eval", ckpt, "--scenario", "warehouse-a")
    assert code == 2 and "does not fit" in err and "obs_sizes" in err and "n_actions" in err
    code, _, err = run(capsys, "eval", ckpt, "-o", "grid=6", "-o", "primitive=True", "--episodes", "1")
    assert code == 2 and "options" in err and "--force" in err
    code, _, err = run(capsys, "eval", ckpt, "-o", "grid=6", "-o", "primitive=True", "--episodes", "1", "--force")
    assert code == 0, err


def test_every_preset_names_a_real_scenario_and_valid_settings():
    for learner in learner_names():
        found = presets(learner)
        assert any(p.name == "quick" for p in found), learner
        for p in found:
            assert p.learner == learner and p.path.parent == PRESET_DIR / learner
            build_configs(learner, p.hyperparameters)
            twin.make(p.scenario, **p.scenario_options)
    assert len(presets("mac_iaicc")) >= 13


def test_a_preset_is_chosen_by_scenario_and_options():
    assert matching_preset("mac_iaicc", "warehouse-a", {}).name == "warehouse-a"
    assert matching_preset("mac_iaicc", "box-pushing", {"grid": 10}).name == "box-pushing-10"
    assert matching_preset("mac_cac", "box-pushing", {"grid": 10, "primitive": True}).name == "box-pushing-10-primitive"
    assert matching_preset("mac_iac", "box-pushing", {"grid": 30}) is None
    # run options (a calibration, robot models) keep the task's preset
    assert matching_preset("mac_iaicc", "warehouse-a", {"calibration": "cal.json", "mobile": "turtlebot2"}).name == "warehouse-a"
    with pytest.raises(PresetError, match="unknown setting"):
        build_configs("mac_cac", {"critic": "state"})


def test_sigterm_stops_training_with_a_checkpoint_of_where_it_stopped(tmp_path):
    out = tmp_path / "run"
    argv = [sys.executable, "-m", "twin.cli", "train", *TINY, "--episodes", "100000", "--learner", "mac_iaicc",
            "--out", str(out)]   # the last --episodes counts: a run far longer than the test
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    log = out / "log.csv"
    deadline = time.monotonic() + 120
    while (not log.exists() or len(log.read_text().splitlines()) < 3) and time.monotonic() < deadline:
        time.sleep(0.2)   # two evaluations logged: training is under way
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "--resume" in err
    saved = checkpoint.load(out / "checkpoint.pt")
    assert saved["runner"]["episodes"] >= 4   # the episodes trained before the signal are kept
    assert f"stopped after {saved['runner']['episodes']} episodes" in err
