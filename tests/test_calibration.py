"""Macro-action calibration on the physics twin, and the abstract warehouse sampling from it (issue 5)."""

import json

import pytest
from pettingzoo.test import parallel_api_test

import twin
from twin.calibration import Calibration, CalibrationError, calibrate
from twin.cli import main
from twin.domains.warehouse import scripted_policy


@pytest.fixture(scope="module")
def calibration_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("calibration") / "wa.json"
    assert main(["calibrate", "warehouse-a", "--trials", "1", "--out", str(path), "-o", "horizon=40"]) == 0
    return path


def test_calibrate_writes_a_well_formed_file(calibration_file):
    raw = json.loads(calibration_file.read_text())
    assert raw["scenario"] == "warehouse-a" and raw["version"].startswith("physics-") and raw["trials"] == 1
    families = raw["macro_actions"]
    assert {"Search-Tool", "Pass-to-M", "Go-W", "Go-Tool"} <= set(families)
    for entry in families.values():
        hist = entry["duration"]["histogram"]
        assert sum(hist["counts"]) == entry["count"] and all(t >= 1 for t in hist["ticks"])
        assert 0.0 <= entry["success_rate"] <= 1.0
        q = entry["duration"]["quantiles"]
        assert min(hist["ticks"]) <= q["0.1"] <= q["0.5"] <= q["0.9"] <= max(hist["ticks"])
    assert 0.3 < raw["turtlebot_speed"] < 1.5
    assert Calibration.load(calibration_file).macro_actions == families


def test_abstract_warehouse_with_calibration_passes_the_api_test(calibration_file):
    parallel_api_test(twin.make("warehouse-a", calibration=str(calibration_file)), num_cycles=300)


def _search_durations(env, seed=0):
    decision = env.reset_decision(seed=seed)
    policy = scripted_policy(env.domain)
    fetch = env.domain.fetch
    searches, times = [], []
    while not decision.done:
        decision = env.step_decision(policy.act(decision))
        times.append(decision.t)
        name = env.domain.action_names[fetch][decision.macro[fetch]]
        if decision.ready[fetch] and name.startswith("Search-Tool") and not decision.done:
            searches.append(decision.agent_duration[fetch])
    return searches, times


def test_calibrated_durations_come_from_the_histogram_and_differ_from_nominal(calibration_file):
    cal = Calibration.load(calibration_file)
    calibrated = twin.make("warehouse-a", calibration=str(calibration_file))
    nominal = twin.make("warehouse-a")
    assert calibrated.domain.speed == cal.speed != nominal.domain.speed
    searches, times = _search_durations(calibrated)
    allowed = set(cal.macro_actions["Search-Tool"]["duration"]["histogram"]["ticks"])
    assert searches and set(searches) <= allowed
    nominal_searches, nominal_times = _search_durations(nominal)
    assert set(nominal_searches) == {nominal.domain.fetch_costs[nominal.domain.search_offset]}
    assert times != nominal_times
    assert _search_durations(calibrated, seed=0) == (searches, times)  # drawn from the domain's rng


def test_a_bad_calibration_file_is_named(tmp_path):
    with pytest.raises(CalibrationError, match="no calibration file"):
        twin.make("warehouse-a", calibration=str(tmp_path / "missing.json"))
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"scenario": "warehouse-a", "macro_actions": {"Pass-to-M": {"count": 1}}}))
    with pytest.raises(CalibrationError, match="macro_actions.Pass-to-M"):
        twin.make("warehouse-a", calibration=str(bad))
    with pytest.raises(ValueError, match="--trials must be at least 1"):
        calibrate("warehouse-a", 0)


def test_the_vector_kernel_refuses_a_calibrated_warehouse(calibration_file):
    from twin.registry import OptionError

    with pytest.raises(OptionError, match="nominal durations only"):
        twin.make_vector("warehouse-a", num_envs=2, calibration=str(calibration_file))
