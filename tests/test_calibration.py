"""Macro-action calibration on the physics twin, and the abstract warehouse sampling from it (issue 5)."""

import json
import warnings
from pathlib import Path

import pytest
from pettingzoo.test import parallel_api_test

import twin
from twin.calibration import Calibration, CalibrationError, StaleCalibrationWarning, calibrate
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


def test_the_fetch_macro_actions_have_their_own_entries(calibration_file):
    families = json.loads(calibration_file.read_text())["macro_actions"]
    passes = families["Pass-to-M"]["per_action"]
    assert set(passes) == {"Pass-to-M0", "Pass-to-M1"}  # the scripted team passes to both TurtleBots in 40 ticks
    for name in ("Pass-to-M", "Search-Tool"):
        pooled, own = families[name], families[name]["per_action"]
        assert sum(e["count"] for e in own.values()) == pooled["count"]
        assert sum(e["success_rate"] * e["count"] for e in own.values()) == pytest.approx(
            pooled["success_rate"] * pooled["count"], abs=1e-3)
        pooled_counts = dict(zip(*pooled["duration"]["histogram"].values()))
        for entry in own.values():
            for tick, count in zip(*entry["duration"]["histogram"].values()):
                assert count <= pooled_counts[tick]
    assert not any("per_action" in entry for name, entry in families.items()
                   if name not in ("Pass-to-M", "Search-Tool"))  # the TurtleBots' and Wait-M: one entry per family


def _calibration(tmp_path, per_receiver: bool):
    """A calibration whose passes take 3 ticks to TurtleBot 0 and 7 to TurtleBot 1 (pooled: 3 or 7)."""
    def entry(ticks, counts):
        return {"count": sum(counts), "success_rate": 1.0, "duration": {"histogram": {"ticks": ticks, "counts": counts}}}

    passes = entry([3, 7], [1, 1])
    if per_receiver:
        passes["per_action"] = {"Pass-to-M0": entry([3], [1]), "Pass-to-M1": entry([7], [1])}
    path = tmp_path / ("per-receiver.json" if per_receiver else "pooled.json")
    path.write_text(json.dumps({"scenario": "warehouse-a", "macro_actions": {"Pass-to-M": passes}}))
    return str(path)


def _pass_durations(env, seeds=range(3)):
    """Each receiving TurtleBot's set of pass durations under the scripted team."""
    fetch, names = env.domain.fetch, env.domain.action_names[env.domain.fetch]
    out = {}
    for seed in seeds:
        decision = env.reset_decision(seed=seed)
        policy = scripted_policy(env.domain)
        while not decision.done:
            decision = env.step_decision(policy.act(decision))
            name = names[decision.macro[fetch]]
            if decision.ready[fetch] and name.startswith("Pass-to-M") and not decision.done:
                out.setdefault(name, set()).add(decision.agent_duration[fetch])
    return out


def test_a_pass_lasts_what_its_receiver_took_on_the_twin(tmp_path):
    per_receiver = _pass_durations(twin.make("warehouse-a", calibration=_calibration(tmp_path, True)))
    assert per_receiver == {"Pass-to-M0": {3}, "Pass-to-M1": {7}}
    pooled = _pass_durations(twin.make("warehouse-a", calibration=_calibration(tmp_path, False)))
    assert pooled == {"Pass-to-M0": {3, 7}, "Pass-to-M1": {3, 7}}  # an older file: one distribution for both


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
    entry = {"count": 2, "success_rate": 1.0, "duration": {"histogram": {"ticks": [4, 5], "counts": [1, 1]}}}
    for per_action, problem in [({"Search-Tool0": entry}, "per_action.Search-Tool0 is not a Pass-to-M"),
                                ({"Pass-to-M1": {**entry, "count": 3}}, "per_action.Pass-to-M1 needs count"),
                                ([entry], "per_action must map")]:
        bad.write_text(json.dumps({"scenario": "warehouse-a", "macro_actions": {"Pass-to-M": {**entry, "per_action": per_action}}}))
        with pytest.raises(CalibrationError, match=problem):
            twin.make("warehouse-a", calibration=str(bad))
    bad.write_text(json.dumps({"scenario": "warehouse-a", "macro_actions": [entry]}))
    with pytest.raises(CalibrationError, match="'macro_actions' must map"):
        twin.make("warehouse-a", calibration=str(bad))
    with pytest.raises(ValueError, match="--trials must be at least 1"):
        calibrate("warehouse-a", 0)


def test_the_vector_kernel_refuses_a_calibrated_warehouse(calibration_file):
    from twin.registry import OptionError

    with pytest.raises(OptionError, match="nominal durations only"):
        twin.make_vector("warehouse-a", num_envs=2, calibration=str(calibration_file))


def test_a_calibration_of_a_changed_twin_is_warned_of(calibration_file, tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        twin.make("warehouse-a", calibration=str(calibration_file))  # measured on today's twin: no warning
    raw = json.loads(calibration_file.read_text())
    assert raw["options"] == {"horizon": 40}
    stale = tmp_path / "stale.json"
    stale.write_text(json.dumps({**raw, "version": "physics-1.1+00000000"}))
    with pytest.warns(StaleCalibrationWarning, match=r"stale.json was measured on the twin version physics-1.1\+00000000.*"
                                                     r"re-run `twin calibrate warehouse-a`"):
        twin.make("warehouse-a", calibration=str(stale))


@pytest.mark.parametrize("scenario", ["warehouse-a", "warehouse-c"])
def test_the_shipped_calibrations_measured_todays_twin(scenario):
    """benchmarks/data's files are what RESULTS trains on: a scene edit must come with new files."""
    cal = Calibration.load(Path(__file__).parents[1] / "benchmarks" / "data" / f"{scenario}-calibration.json")
    assert cal.version == twin.make(scenario, fidelity="physics").version == cal.twin_version_now()


def test_a_policy_is_held_to_the_calibration_it_trained_on(tmp_path):
    """The calibration's content is part of the scenario version: rewriting the file (``twin calibrate`` again)
    makes a policy trained on the old one a policy of another scenario, refused unless forced."""
    from learners.checkpoint import CheckpointError
    from learners.runner import load_policy

    path = tmp_path / "cal.json"
    path.write_text((Path(__file__).parents[1] / "benchmarks/data/warehouse-a-calibration.json").read_text())
    out = tmp_path / "run"
    assert main(["train", "warehouse-a", "--learner", "mac_iac", "-o", f"calibration={path}", "--episodes", "2",
                 "--envs", "1", "--set", "eval_every=2", "--set", "eval_episodes=1", "--set", "episodes_per_train=1",
                 "--no-progress", "--out", str(out)]) == 0
    assert "+calibration." in json.loads((out / "config.json").read_text())["scenario"]["version"]
    for fidelity in ("abstract", "physics"):
        load_policy(out / "checkpoint.pt", fidelity=fidelity)
    raw = json.loads(path.read_text())
    raw["macro_actions"]["Wait-M"]["success_rate"] = 0.5
    path.write_text(json.dumps(raw))
    for fidelity in ("abstract", "physics"):
        with pytest.raises(CheckpointError, match="version.*--force"):
            load_policy(out / "checkpoint.pt", fidelity=fidelity)
        load_policy(out / "checkpoint.pt", fidelity=fidelity, force=True)
