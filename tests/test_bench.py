"""``twin bench``: a tiny suite runs end to end, a rerun skips what finished, an unfinished run resumes
exactly, parallel jobs give the serial results, and bad suites fail naming the file and field."""

import csv
import json

import pytest

from learners.bench import RESULT_FILE, read_record, run_bench
from learners.runner import train
from learners.suite import SuiteError, load_suite, suite_names
from twin.cli import main

TINY = """
description = "two learners, two seeds, a few episodes"
seeds = 2

[[scenario]]
name = "bp4"
id = "box-pushing"
options = { grid = 4, primitive = true, horizon = 20 }
learners = ["mac_iac", "mac_cen_q"]
preset = "quick"
settings = { episodes = 40, eval_every = 20, eval_episodes = 3, checkpoint_every = 20 }
"""


def _suite(tmp_path, text=TINY, name="tiny"):
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return load_suite(path)


@pytest.fixture(scope="module")
def finished_bench(tmp_path_factory):
    root = tmp_path_factory.mktemp("bench")
    suite = _suite(root)
    result = run_bench(suite, root / "out", progress=False)
    return suite, root / "out", result


def test_bench_writes_results_and_curves(finished_bench):
    suite, out, result = finished_bench
    assert (result.runs, result.trained, result.skipped, result.failures) == (4, 4, 0, [])
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [(r["scenario"], r["learner"]) for r in rows] == [("bp4", "mac_iac"), ("bp4", "mac_cen_q"),
                                                             ("bp4", "random")]
    for row in rows[:2]:
        records = [read_record(out / "bp4" / row["learner"] / f"seed{k}") for k in range(2)]
        assert row["seeds"] == "2" and row["episodes"] == "40"
        assert float(row["final_return_mean"]) == pytest.approx(sum(r.final_return for r in records) / 2)
        assert float(row["final_return_se"]) >= 0
    assert float(rows[2]["final_return_mean"]) < 0  # random play on the 4x4 Box Pushing mostly bumps walls
    md = (out / "results.md").read_text()
    assert "| mac_iac | mac_iac/quick | 2/2 | 40 |" in md and "| random policy |" in md
    assert (out / "curves" / "bp4.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_rerun_skips_finished_runs(finished_bench):
    suite, out, _ = finished_bench
    files = [out / "bp4" / learner / f"seed{k}" / name for learner in ("mac_iac", "mac_cen_q") for k in range(2)
             for name in (RESULT_FILE, "checkpoint.pt", "log.csv")]
    stamps = [f.stat().st_mtime_ns for f in files]
    result = run_bench(suite, out, progress=False)
    assert (result.trained, result.skipped) == (0, 4)
    assert [f.stat().st_mtime_ns for f in files] == stamps


def test_unfinished_run_resumes_from_its_checkpoint(finished_bench, tmp_path):
    suite, reference_out, _ = finished_bench
    run = suite.runs()[1]  # mac_iac, seed 1
    out = tmp_path / "out"
    train(run.setup, run.directory(out), progress=False, stop_at=30)  # a crash after the checkpoint at 20
    assert not (run.directory(out) / RESULT_FILE).exists()
    small = _suite(tmp_path, TINY.replace('["mac_iac", "mac_cen_q"]', '["mac_iac"]'), name="tiny")
    result = run_bench(small, out, progress=False)
    assert (result.trained, result.skipped) == (2, 0)
    resumed, uninterrupted = read_record(run.directory(out)), read_record(run.directory(reference_out))
    assert resumed.episodes == 40
    assert (resumed.final_return, resumed.final_return_undiscounted) == (
        uninterrupted.final_return, uninterrupted.final_return_undiscounted)
    def columns(run_dir):  # all but the wall time
        return [line.split(",")[:5] for line in (run_dir / "log.csv").read_text().splitlines()]

    assert columns(run.directory(out)) == columns(run.directory(reference_out))


def test_parallel_jobs_give_the_serial_results(finished_bench, tmp_path):
    _, reference_out, _ = finished_bench
    suite = _suite(tmp_path, TINY.replace('["mac_iac", "mac_cen_q"]', '["mac_cen_q"]'))
    result = run_bench(suite, tmp_path / "out", jobs=2, progress=False)
    assert (result.trained, result.failures) == (2, [])
    for k in range(2):
        a = read_record(tmp_path / "out" / "bp4" / "mac_cen_q" / f"seed{k}")
        b = read_record(reference_out / "bp4" / "mac_cen_q" / f"seed{k}")
        assert (a.final_return, a.episodes) == (b.final_return, b.episodes)


def test_a_run_directory_with_other_settings_is_refused(finished_bench, tmp_path):
    _, reference_out, _ = finished_bench
    suite = _suite(tmp_path, TINY.replace("eval_episodes = 3", "eval_episodes = 4"))
    with pytest.raises(ValueError, match=r"seed0 holds a run with other settings \(run differ"):
        run_bench(suite, reference_out, progress=False)


def test_shipped_suites_resolve_every_run():
    assert {"quick", "box-pushing", "overcooked", "warehouse", "capture-target"} <= set(suite_names())
    for name in suite_names():
        runs = load_suite(name).runs(seeds=1)
        assert runs and all(run.setup.preset for run in runs), name


def test_unknown_suite_lists_the_shipped_ones(capsys):
    with pytest.raises(SuiteError, match=r"unknown suite 'nosuch' \(shipped suites: box-pushing, capture-target"):
        load_suite("nosuch")
    assert main(["bench", "nosuch"]) == 2
    assert "quick" in capsys.readouterr().err


@pytest.mark.parametrize("change, field", [
    (('learners = ["mac_iac", "mac_cen_q"]', 'learners = "mac_iac"'), "scenario[0].learners"),
    (("seeds = 2", "seeds = 0"), "seeds"),
    (('id = "box-pushing"', 'id = "box-pushing"\ngrids = 4'), "scenario[0].grids"),
    (('preset = "quick"', 'preset = "quick"\nfidelity = "phys"'), "scenario[0].fidelity"),
    (('preset = "quick"', 'preset = "quick"\nname = "bp4"'), None),  # a TOML error: a key defined twice
])
def test_malformed_suite_file_names_file_and_field(tmp_path, change, field):
    path = tmp_path / "bad.toml"
    path.write_text(TINY.replace(*change))
    with pytest.raises(SuiteError) as info:
        load_suite(path)
    assert str(path) in str(info.value)
    assert (f"field {field!r}" if field else "not valid TOML") in str(info.value)


def test_bad_learner_or_setting_names_the_scenario_and_learner(tmp_path):
    with pytest.raises(SuiteError, match=r"scenario\[0\] \(bp4\), learner 'mac_iacc': unknown learner"):
        _suite(tmp_path, TINY.replace('"mac_iac",', '"mac_iacc",')).runs()
    with pytest.raises(SuiteError, match=r"learner 'mac_iac': unknown setting\(s\) \['eval_evry'\]"):
        _suite(tmp_path, TINY.replace("eval_every", "eval_evry")).runs()


def test_twin_list_shows_learners_and_suites(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "learners: mac_iac, mac_cac" in out and "benchmark suites (twin bench):" in out and "quick" in out


def test_result_file_holds_the_final_evaluation(finished_bench):
    _, out, _ = finished_bench
    run_dir = out / "bp4" / "mac_iac" / "seed0"
    record = json.loads((run_dir / RESULT_FILE).read_text())
    with open(run_dir / "log.csv", newline="") as f:
        last = list(csv.DictReader(f))[-1]
    assert record["episodes"] == int(last["episode"]) == 40
    assert record["final_return"] == float(last["eval_return"])
