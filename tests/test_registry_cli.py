"""Scenario registry, scenario files and the command line: clear errors for bad input."""

import shutil
from pathlib import Path

import pytest

import twin
from twin import registry
from twin.cli import main
from twin.scenario import ScenarioFileError, scenario_dir

EXPECTED_IDS = {
    "capture-target", "box-pushing", "overcooked-a", "overcooked-b", "warehouse-single", "warehouse-a",
    "warehouse-a-fast", "warehouse-b", "warehouse-c", "warehouse-d", "warehouse-e",
}


def test_every_thesis_scenario_is_registered():
    assert EXPECTED_IDS <= set(twin.scenario_ids())


def test_unknown_scenario_suggests_the_closest():
    with pytest.raises(registry.UnknownScenarioError, match="did you mean 'box-pushing'"):
        twin.make("box-pushin")


def test_bad_options_are_named():
    with pytest.raises(registry.OptionError, match="takes no option 'gird'"):
        twin.make("box-pushing", gird=6)
    with pytest.raises(registry.OptionError, match="'grid' of scenario 'box-pushing' must be int"):
        twin.make("box-pushing", grid="6")
    with pytest.raises(registry.OptionError, match="'primitive' .* must be bool"):
        twin.make("capture-target", primitive=1)
    with pytest.raises(registry.OptionError, match="fidelity"):
        twin.make("box-pushing", fidelity="hyper")
    with pytest.raises(registry.OptionError, match="horizon"):
        twin.make("box-pushing", horizon=0)


def test_versions_are_reported_and_follow_the_file(tmp_path):
    original = scenario_dir() / "box-pushing.toml"
    copy = tmp_path / "bp.toml"
    shutil.copy(original, copy)
    v1 = twin.make(str(copy)).version
    copy.write_text(original.read_text().replace("big_box = 300.0", "big_box = 301.0"))
    assert twin.make(str(copy)).version != v1
    assert twin.make("box-pushing").version == v1


def test_a_scenario_file_can_be_made_by_path(tmp_path):
    copy = tmp_path / "mine.toml"
    copy.write_text((scenario_dir() / "box-pushing.toml").read_text().replace("grid = 6", "grid = 8"))
    env = twin.make(str(copy))
    assert env.domain.n == 8


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda t: t.replace("big_box = 300.0\n", ""), "field 'rewards.neurips.big_box' is missing"),
        (lambda t: t.replace("small_box = 20.0", 'small_box = "twenty"'), "'rewards.neurips.small_box' must be float"),
        (lambda t: t.replace("version = 1", "version = 0"), "field 'version' must be at least 1"),
        (lambda t: t.replace('domain = "box_pushing"', 'domain = "boxes"'), "field 'domain' names no domain"),
        (lambda t: t + "\n[[[", "cannot read scenario file"),
    ],
)
def test_malformed_scenario_files_name_file_and_field(tmp_path, edit, message):
    path = tmp_path / "broken.toml"
    path.write_text(edit((scenario_dir() / "box-pushing.toml").read_text()))
    with pytest.raises(ScenarioFileError, match=message) as err:
        twin.make(str(path))
    assert str(path) in str(err.value)


def test_cli_list_shows_every_scenario(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for scenario_id in EXPECTED_IDS:
        assert f"{scenario_id}  (version" in out
    assert "gamma 0.98" in out and "fetch: obs 5" in out
    assert "turtlebot3_waffle_pi (mobile)" in out and "fetch (arm)" in out


def test_cli_rollout_reports_returns(capsys):
    assert main(["rollout", "box-pushing", "--policy", "scripted", "--episodes", "3", "-o", "grid=10"]) == 0
    out = capsys.readouterr().out
    assert "mean discounted return 244.13" in out and "success rate           1.00" in out


def test_cli_errors_are_short_and_clear(capsys):
    assert main(["rollout", "warehouse-z"]) == 2
    assert "unknown scenario 'warehouse-z'" in capsys.readouterr().err
    assert main(["rollout", "box-pushing", "-o", "grid=5"]) == 2
    assert "even number" in capsys.readouterr().err
