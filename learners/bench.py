"""``twin bench``: a suite's scenario × learner × seed runs, resumable, summarised as tables and curves.

Each run trains in ``OUT/<scenario>/<learner>/seed<k>/`` through the runner,
which checkpoints atomically.  When a run has finished, ``result.json`` is
written there (atomically too) — that file is what marks it done.  So a bench
that is interrupted and started again skips the runs with a result, resumes
those with only a checkpoint, and starts the others afresh: no finished result
is lost.  ``results.csv`` and ``results.md`` are rewritten after every run, the
learning curves (``curves/<scenario>.png``) at the end.

Every run uses one torch thread; ``jobs`` runs go in parallel processes.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import multiprocessing
import os
from dataclasses import dataclass
from pathlib import Path
from statistics import mean, stdev
from typing import Any

from tqdm import tqdm

from learners.suite import Run, Suite

RESULT_FILE = "result.json"
RANDOM_EPISODES = 100
RESULT_COLUMNS = ("scenario", "learner", "preset", "seeds", "seeds_planned", "episodes", "final_return_mean",
                  "final_return_se", "final_return_undiscounted_mean", "final_return_undiscounted_se",
                  "wall_time_mean_s", "wall_time_total_s")


class BenchError(ValueError):
    pass


@dataclass(frozen=True)
class RunRecord:
    """A finished run's final evaluation (the content of its ``result.json``)."""

    scenario: str
    learner: str
    seed: int
    preset: str | None
    episodes: int
    final_return: float
    final_return_undiscounted: float
    wall_time: float


@dataclass(frozen=True)
class Baseline:
    """The uniformly random policy's discounted and undiscounted return: mean and standard error over episodes."""

    ret: tuple[float, float]
    undiscounted: tuple[float, float]


@dataclass
class BenchResult:
    out: Path
    runs: int
    skipped: int
    trained: int
    failures: list[tuple[Run, str]]
    markdown: str


def read_record(run_dir: Path) -> RunRecord | None:
    path = run_dir / RESULT_FILE
    if not path.is_file():
        return None
    try:
        return RunRecord(**json.loads(path.read_text()))
    except (json.JSONDecodeError, TypeError) as exc:
        raise BenchError(f"{path} is not a bench result ({exc}); delete it to retrain the run") from exc


def _write_atomically(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _settings(snapshot: dict[str, Any]) -> dict[str, Any]:
    """What must agree between a run directory and the suite's run for it to be skipped or resumed."""
    run = {k: v for k, v in snapshot["run"].items() if k != "episodes"}
    return {"learner": snapshot["learner"], "seed": snapshot["seed"], "run": run,
            "hyperparameters": snapshot["hyperparameters"], "scenario options": snapshot["scenario"]["options"],
            "fidelity": snapshot["scenario"].get("fidelity", "abstract")}


def _check_directory(run: Run, out: Path) -> None:
    """Refuse a run directory that holds a run with other settings (it would be skipped or resumed wrongly)."""
    config = run.directory(out) / "config.json"
    if not config.is_file():
        return
    setup = run.setup
    wanted = json.loads(json.dumps({
        "learner": setup.learner, "seed": setup.seed, "run": dataclasses.asdict(setup.run),
        "hyperparameters": dataclasses.asdict(setup.learner_config),
        "scenario": {"options": setup.scenario_options, "fidelity": setup.fidelity}}))
    try:
        found = _settings(json.loads(config.read_text()))
    except (json.JSONDecodeError, KeyError) as exc:
        raise BenchError(f"{config} is not a run configuration ({exc}); delete the directory to retrain") from exc
    differ = sorted(k for k, v in _settings(wanted).items() if found[k] != v)
    if differ:
        raise BenchError(f"{config.parent} holds a run with other settings ({', '.join(differ)} differ from the "
                         f"suite's); delete it or choose another --out")


def is_finished(run: Run, out: Path) -> bool:
    record = read_record(run.directory(out))
    return record is not None and record.episodes >= run.setup.run.episodes


def execute(run: Run, out: Path, progress: bool = False) -> RunRecord:
    """Train one run to its end (resuming from its checkpoint if it has one) and write its result."""
    import torch

    from learners.presets import resumed_setup
    from learners.runner import train

    torch.set_num_threads(1)
    run_dir = run.directory(out)
    resume = (run_dir / "checkpoint.pt").is_file()
    setup = resumed_setup(run.setup, run_dir) if resume else run.setup
    result = train(setup, run_dir, resume=resume, progress=progress)
    episode, discounted, undiscounted = result.evaluations[-1]
    record = RunRecord(run.scenario, run.learner, run.seed, run.setup.preset, result.episodes, discounted,
                       undiscounted, round(result.wall_time, 3))
    _write_atomically(run_dir / RESULT_FILE, json.dumps(dataclasses.asdict(record), indent=2) + "\n")
    return record


def _execute_guarded(run: Run, out: Path, progress: bool = False) -> tuple[Run, str | None]:
    """Run ``execute``; a failure is reported, not raised, so one broken run costs the others nothing."""
    try:
        execute(run, out, progress)
        return run, None
    except Exception as exc:
        return run, f"{type(exc).__name__}: {exc}"


def _execute_in_worker(task: tuple[Run, Path]) -> tuple[Run, str | None]:
    return _execute_guarded(*task)


def random_baseline(run: Run, episodes: int = RANDOM_EPISODES) -> Baseline:
    from twin.policies import RandomPolicy
    from twin.rollout import run_episode

    env = run.setup.make_env()
    policy = RandomPolicy(env.domain, seed=0)
    results = [run_episode(env, policy, seed=k) for k in range(episodes)]
    return Baseline(_mean_se([r.discounted_return for r in results]), _mean_se([r.ret for r in results]))


def _mean_se(values: list[float]) -> tuple[float, float]:
    if len(values) < 2:
        return (values[0] if values else math.nan), math.nan
    return mean(values), stdev(values) / math.sqrt(len(values))


def run_bench(suite: Suite, out: Path | str, seeds: int | None = None, jobs: int = 1, episodes: int | None = None,
              progress: bool = True) -> BenchResult:
    """Run (or continue) a suite into ``out`` and write its tables and curves."""
    if jobs < 1:
        raise BenchError(f"--jobs must be at least 1, got {jobs}")
    out = Path(out)
    runs = suite.runs(seeds, episodes)
    for run in runs:
        _check_directory(run, out)
    out.mkdir(parents=True, exist_ok=True)
    pending = [run for run in runs if not is_finished(run, out)]
    first_runs = {}
    for run in runs:
        first_runs.setdefault(run.scenario, run)
    baselines = {name: random_baseline(run) for name, run in first_runs.items()}
    failures: list[tuple[Run, str]] = []
    bar = tqdm(total=len(runs), initial=len(runs) - len(pending), unit="run", desc=f"bench {suite.name}",
               disable=not progress, dynamic_ncols=True)

    def done(run: Run, error: str | None) -> None:
        if error is not None:
            failures.append((run, error))
            tqdm.write(f"twin bench: run {run.scenario}/{run.learner}/seed{run.seed} failed: {error}")
        bar.update(1)
        write_tables(suite, runs, out, baselines)

    try:
        if jobs == 1:
            for run in pending:
                bar.set_postfix_str(f"{run.scenario}/{run.learner}/seed{run.seed}")
                done(*_execute_guarded(run, out, progress))
        elif pending:
            pool = multiprocessing.get_context("spawn").Pool(min(jobs, len(pending)))
            try:
                for outcome in pool.imap_unordered(_execute_in_worker, [(run, out) for run in pending]):
                    done(*outcome)
                pool.close()
            except BaseException:  # an interrupt stops the runs in flight (their checkpoints stay)
                pool.terminate()
                raise
            finally:
                pool.join()
    finally:
        bar.close()
    markdown = write_tables(suite, runs, out, baselines)
    write_curves(runs, out, baselines)
    return BenchResult(out, len(runs), len(runs) - len(pending), len(pending) - len(failures), failures, markdown)


def _groups(runs: list[Run]) -> dict[tuple[str, str], list[Run]]:
    groups: dict[tuple[str, str], list[Run]] = {}
    for run in runs:
        groups.setdefault((run.scenario, run.learner), []).append(run)
    return groups


def summary_rows(runs: list[Run], out: Path, baselines: dict[str, Baseline]) -> list[dict[str, Any]]:
    """One row per (scenario, learner) over its finished seeds, then the scenario's random-policy row."""
    rows = []
    for scenario in dict.fromkeys(run.scenario for run in runs):
        for (name, learner), group in _groups(runs).items():
            if name != scenario:
                continue
            records = [r for r in (read_record(run.directory(out)) for run in group) if r is not None]
            ret = _mean_se([r.final_return for r in records])
            und = _mean_se([r.final_return_undiscounted for r in records])
            walls = [r.wall_time for r in records]
            rows.append({"scenario": scenario, "learner": learner, "preset": group[0].setup.preset or "",
                         "seeds": len(records), "seeds_planned": len(group),
                         "episodes": max((r.episodes for r in records), default=0),
                         "final_return_mean": ret[0], "final_return_se": ret[1],
                         "final_return_undiscounted_mean": und[0], "final_return_undiscounted_se": und[1],
                         "wall_time_mean_s": mean(walls) if walls else math.nan,
                         "wall_time_total_s": sum(walls) if walls else math.nan})
        base = baselines[scenario]
        rows.append({"scenario": scenario, "learner": "random", "preset": "", "seeds": 0, "seeds_planned": 0,
                     "episodes": 0, "final_return_mean": base.ret[0], "final_return_se": base.ret[1],
                     "final_return_undiscounted_mean": base.undiscounted[0],
                     "final_return_undiscounted_se": base.undiscounted[1],
                     "wall_time_mean_s": math.nan, "wall_time_total_s": math.nan})
    return rows


def _csv_value(value: Any) -> str:
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.6g}"
    return str(value)


def _pm(mean_value: float, se: float) -> str:
    if math.isnan(mean_value):
        return "—"
    return f"{mean_value:.2f}" if math.isnan(se) else f"{mean_value:.2f} ± {se:.2f}"


def write_tables(suite: Suite, runs: list[Run], out: Path, baselines: dict[str, Baseline]) -> str:
    """``results.csv`` and ``results.md`` from the finished runs' results; returns the Markdown."""
    rows = summary_rows(runs, out, baselines)
    lines = [",".join(RESULT_COLUMNS)] + [",".join(_csv_value(r[c]) for c in RESULT_COLUMNS) for r in rows]
    _write_atomically(out / "results.csv", "\n".join(lines) + "\n")
    setups = {run.scenario: run.setup for run in runs}
    md = [f"# Bench `{suite.name}`", "", suite.description.strip(), "",
          "Final return: the mean discounted return of each run's last evaluation (greedy test episodes), "
          "mean ± standard error over seeds.  Random policy: uniformly random actions, "
          f"{RANDOM_EPISODES} episodes, mean ± standard error over episodes.  Wall time per run includes "
          "its evaluations.", ""]
    for scenario in setups:
        setup = setups[scenario]
        options = ", ".join(f"{k}={v}" for k, v in setup.scenario_options.items())
        md += [f"## {scenario} (`{setup.scenario}`{', ' + options if options else ''})", "",
               "| learner | preset | seeds | episodes | final return | final return (undiscounted) "
               "| wall time per run (s) |", "|---|---|---|---|---|---|---|"]
        for r in (r for r in rows if r["scenario"] == scenario):
            if r["learner"] == "random":
                md.append(f"| random policy | — | — | — | {_pm(r['final_return_mean'], r['final_return_se'])} | "
                          f"{_pm(r['final_return_undiscounted_mean'], r['final_return_undiscounted_se'])} | — |")
                continue
            wall = "—" if math.isnan(r["wall_time_mean_s"]) else f"{r['wall_time_mean_s']:.1f}"
            md.append(f"| {r['learner']} | {r['preset'] or 'defaults'} | {r['seeds']}/{r['seeds_planned']} | "
                      f"{r['episodes']} | {_pm(r['final_return_mean'], r['final_return_se'])} | "
                      f"{_pm(r['final_return_undiscounted_mean'], r['final_return_undiscounted_se'])} | {wall} |")
        md += ["", f"![{scenario} learning curves](curves/{scenario}.png)", ""]
    text = "\n".join(md)
    _write_atomically(out / "results.md", text)
    return text


def read_curve(run_dir: Path) -> tuple[list[int], list[float]]:
    """A run's evaluation history from its ``log.csv``: (episodes, mean discounted returns)."""
    with open(run_dir / "log.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return [int(r["episode"]) for r in rows], [float(r["eval_return"]) for r in rows]


def write_curves(runs: list[Run], out: Path, baselines: dict[str, Baseline]) -> list[Path]:
    """One learning-curve figure per scenario, from its finished runs."""
    from learners.curves import plot_learning_curves

    paths = []
    for scenario in dict.fromkeys(run.scenario for run in runs):
        curves = {}
        for (name, learner), group in _groups(runs).items():
            finished = [run for run in group if read_record(run.directory(out)) is not None]
            if name == scenario and finished:
                curves[learner] = [read_curve(run.directory(out)) for run in finished]
        if not curves:
            continue
        path = out / "curves" / f"{scenario}.png"
        plot_learning_curves(path, scenario, curves, baselines[scenario].ret[0])
        paths.append(path)
    return paths
