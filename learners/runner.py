"""Training and evaluation runs: collection over several environments, the thesis's evaluation
protocol, logs, checkpoints and exact resumption.

A run alternates (thesis Algorithms, outer loop): collect ``episodes_per_train``
episodes with the ε-soft behaviour policy on ``envs`` environment slots stepped
in lockstep (one batched network forward per decision round; on abstract
scenarios the slots are one compiled vector environment, :mod:`learners.sources`),
give them to the learner, advance the episode-counted schedules.  Every ``eval_every`` training
episodes it measures the mean discounted return of ``eval_episodes`` test
episodes (greedy by default; γ of the scenario), writes a CSV row, and every
``checkpoint_every`` episodes it writes a checkpoint.

Reproducibility: every episode's environment seed is derived from the run
seed and the episode's index, action sampling draws from one numpy generator,
and a checkpoint (taken between training iterations, when no episode is in
flight) holds the learner's networks and optimizers, the random generators'
states and the counters — so a resumed run continues exactly as the
uninterrupted one would have.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import gc
import json
import os
import platform
import random
import time
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from statistics import mean
from typing import Any, Callable, Sequence

import numpy as np
import torch
from tqdm import tqdm

import twin
from twin.registry import OptionError
from twin.workers import EnvWorkers
from learners import checkpoint
from learners.actors import Controller
from learners.base import EnvSpec
from learners.buffers import Episode, EpisodeRecorder
from learners.collection import run_first_finished
from learners.exploration import LinearSchedule
from learners.registry import learner_class
from learners.sources import EnvSlots, PythonSlots, VectorSlots, as_slots
from learners.targets import crossed

try:
    from torch.utils.tensorboard import SummaryWriter
except ImportError:
    SummaryWriter = None

CSV_COLUMNS = ("episode", "train_return", "eval_return", "eval_return_undiscounted", "epsilon", "wall_time")
TRAIN_STREAM, EVAL_STREAM = 0, 1


@dataclass
class RunConfig:
    """Settings of the run itself (the learner's hyper-parameters are in its own config)."""

    episodes: int = 40_000
    episodes_per_train: int = 8
    envs: int = 0                       # environment slots; 0 = one per episode of a training batch
    epsilon_start: float = 1.0
    epsilon_end: float = 0.01
    epsilon_decay_episodes: int = 4_000
    eval_every: int = 100
    eval_episodes: int = 10
    eval_mode: str = "greedy"           # "greedy" or "sample" (the reference samples without ε)
    checkpoint_every: int = 1_000
    processes: int = 0                  # rollout worker processes for the training envs: 0 = one per core on the
                                        # physics twin, none (this process) on abstract scenarios; 1 = none
    collection: str = "every"           # "every": each batch episode runs to its end; "first-finished": the
                                        # reference's first episodes to finish on envs in lockstep (learners.collection)
    vector: bool = True                 # step abstract scenarios on their compiled vector kernel (learners.sources;
                                        # the same episodes); False = one Python environment per slot

    def __post_init__(self) -> None:
        for name in ("episodes", "episodes_per_train", "eval_every", "eval_episodes", "checkpoint_every"):
            if getattr(self, name) < 1:
                raise ValueError(f"setting {name!r} must be at least 1, got {getattr(self, name)}")
        if self.envs < 0:
            raise ValueError(f"setting 'envs' must be >= 0, got {self.envs}")
        if self.processes < 0:
            raise ValueError(f"setting 'processes' must be >= 0, got {self.processes}")
        if self.eval_mode not in ("greedy", "sample"):
            raise ValueError(f"setting 'eval_mode' must be 'greedy' or 'sample', got {self.eval_mode!r}")
        if self.collection not in ("every", "first-finished"):
            raise ValueError(f"setting 'collection' must be 'every' or 'first-finished', got {self.collection!r}")

    @property
    def slots(self) -> int:
        return self.envs or self.episodes_per_train


@dataclass
class TrainSetup:
    """Everything that defines a run; its snapshot is ``config.json``."""

    scenario: str
    scenario_options: dict[str, Any]
    learner: str
    run: RunConfig
    learner_config: Any
    seed: int = 0
    preset: str | None = None
    overrides: dict[str, Any] = field(default_factory=dict)
    fidelity: str = "abstract"

    def __post_init__(self) -> None:
        if self.seed < 0:
            raise ValueError(f"the seed must be >= 0, got {self.seed}")
        check = getattr(learner_class(self.learner), "check_run", None)
        if check:
            check(self.run)

    def make_env(self):
        return twin.make(self.scenario, fidelity=self.fidelity, **self.scenario_options)

    def snapshot(self, env) -> dict[str, Any]:
        return {
            "learner": self.learner,
            "preset": self.preset,
            "overrides": self.overrides,
            "run": dataclasses.asdict(self.run),
            "hyperparameters": dataclasses.asdict(self.learner_config),
            "scenario": {"id": env.scenario_id, "fidelity": self.fidelity, "options": dict(self.scenario_options),
                         "resolved_options": dict(env.options), "version": env.version},
            "seed": self.seed,
            "software": {"macro-twin": _version("macro-twin"), "torch": str(torch.__version__),
                         "python": platform.python_version()},
        }


@dataclass
class EvalResult:
    discounted_return: float
    ret: float
    episodes: int


@dataclass
class TrainResult:
    out_dir: Path
    episodes: int
    evaluations: list[tuple[int, float, float]]   # (episode, discounted, undiscounted)
    wall_time: float
    finished: bool


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "unknown"


def _episode_slots(setup: TrainSetup, count: int, workers: EnvWorkers | None = None) -> EnvSlots:
    """``count`` slots: the scenario's vector kernel when it runs these options, else Python environments."""
    if workers:
        return PythonSlots(workers.envs)
    if setup.run.vector and setup.fidelity == "abstract":
        try:
            return VectorSlots(twin.make_vector(setup.scenario, num_envs=count, **setup.scenario_options))
        except OptionError:
            pass  # no kernel for this domain, or options it does not run (e.g. a calibrated warehouse)
    return PythonSlots([setup.make_env() for _ in range(count)])


def _rollout_workers(setup: TrainSetup) -> EnvWorkers | None:
    """The training envs in worker processes (setting ``processes``), or None to keep them in this one."""
    run = setup.run
    processes = run.processes or ((os.cpu_count() or 1) if setup.fidelity == "physics" else 1)
    if min(processes, run.slots) <= 1:
        return None
    return EnvWorkers(setup.scenario, run.slots, setup.fidelity, processes, **setup.scenario_options)


def episode_seed(seed: int, stream: int, index: int) -> int:
    """The environment seed of episode ``index`` of a stream (training or evaluation) of a run."""
    return int(np.random.SeedSequence([seed, stream, index]).generate_state(1)[0])


def run_episodes(envs: "EnvSlots | Sequence", controller: Controller, seeds: Sequence[int], mode: str,
                 epsilon: float, rng: np.random.Generator) -> list[Episode]:
    """Run one episode per seed on the environment slots in lockstep; episodes come back in seed order.

    Each round, every slot that is mid-episode sits at a decision point; the
    controller acts for all of them at once, then each slot advances to its
    next decision point.  A slot whose episode ended starts the next pending seed.
    """
    envs = as_slots(envs)
    slots = min(len(envs), len(seeds))
    memory = controller.initial_memory(slots)
    results: list[Episode | None] = [None] * len(seeds)
    active: dict[int, list] = {}  # slot -> [episode index, recorder, current decision]
    pending = iter(range(len(seeds)))

    def start(free: Sequence[int]) -> None:
        chosen = {}
        for slot in free:
            k = next(pending, None)
            if k is None:
                break
            chosen[slot] = k
        firsts = envs.reset({slot: seeds[k] for slot, k in chosen.items()})
        for slot, k in chosen.items():
            controller.reset(memory, slot)
            active[slot] = [k, EpisodeRecorder(firsts[slot], envs.gamma, slot), firsts[slot]]

    start(range(slots))
    while active:
        order = sorted(active)
        actions = controller.act(memory, order, [active[s][2] for s in order], mode, epsilon, rng)
        decisions = envs.step(order, actions)
        ended = []
        for slot, decision in zip(order, decisions):
            entry = active[slot]
            entry[1].add(decision)
            entry[2] = decision
            if decision.done:
                results[entry[0]] = entry[1].finish()
                del active[slot]
                ended.append(slot)
        if ended:
            start(ended)
    return results


def evaluate(envs: Sequence, controller: Controller, seeds: Sequence[int], mode: str,
             rng: np.random.Generator) -> EvalResult:
    episodes = run_episodes(envs, controller, seeds, mode, 0.0, rng)
    return EvalResult(mean(e.discounted_return for e in episodes), mean(e.ret for e in episodes), len(episodes))


def policy_of(learner) -> Controller:
    """What is evaluated: the learner's ``policy`` if it acts differently while training, else its controller."""
    return getattr(learner, "policy", learner.controller)


@contextlib.contextmanager
def _cyclic_gc_paused():
    """No cyclic garbage collection during a learner's update (reference counting still frees its temporaries).

    An update allocates thousands of tensors (a recurrent pass keeps every step's gates for its backward), which
    set off the collector's young passes over whatever is alive at the time — on Warehouse-A's Mac-Dec-Q half its
    young passes, ≈ 0.1 CPU s per 100 episodes.  Nothing an update leaves behind waits long: the next allocations
    after it start a pass.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def _rng_states(rng: np.random.Generator) -> dict[str, Any]:
    return {"python": random.getstate(), "torch": torch.get_rng_state(), "numpy": rng.bit_generator.state}


def _restore_rng_states(states: dict[str, Any], rng: np.random.Generator) -> None:
    random.setstate(_as_tuples(states["python"]))
    torch.set_rng_state(states["torch"])
    rng.bit_generator.state = states["numpy"]


def _as_tuples(x):
    return tuple(_as_tuples(v) for v in x) if isinstance(x, (list, tuple)) else x


# Run settings each session of a run may choose anew: the same episodes in any number of rollout processes,
# and on the vector kernel or on Python environments.
PER_SESSION_SETTINGS = ("processes", "vector")


def _comparable(snapshot: dict[str, Any]) -> dict[str, Any]:
    """A snapshot without what may change between sessions of one run (length, rollout processes, software)."""
    out = json.loads(json.dumps(snapshot))
    out["run"].pop("episodes", None)
    out.get("overrides", {}).pop("episodes", None)   # the length, also when given as --episodes
    for name in PER_SESSION_SETTINGS:
        out["run"].pop(name, None)
    out.pop("software", None)
    return out


def _with_later_settings(saved: dict[str, Any], setup: TrainSetup) -> dict[str, Any]:
    """A recorded snapshot with the settings added to the code since it was written, at their defaults: a run
    recorded before a setting existed ran as its default does, so it still resumes unless that is changed."""
    defaults = {"run": dataclasses.asdict(RunConfig()),
                "hyperparameters": dataclasses.asdict(learner_class(setup.learner).Config())}
    out = json.loads(json.dumps(saved))
    for section, values in defaults.items():
        for key, value in values.items():
            out.setdefault(section, {}).setdefault(key, value)
    return out


def _differences(a: Any, b: Any, prefix: str = "") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        return [d for k in sorted(set(a) | set(b)) for d in _differences(a.get(k), b.get(k), f"{prefix}{k}.")]
    return [] if a == b else [f"{prefix.rstrip('.')}: {a!r} vs {b!r}"]


def _format_row(row: dict[str, Any]) -> list[str]:
    return [repr(row[c]) if isinstance(row[c], float) else str(row[c]) for c in CSV_COLUMNS]


def train(setup: TrainSetup, out_dir: Path | str, resume: bool = False, progress: bool = True,
          stop_at: int | None = None, recordings=None, stop_requested: Callable[[], bool] | None = None) -> TrainResult:
    """Train (or continue training) and return the evaluation history.

    ``recordings`` (a :class:`twin.viz.outputs.EvaluationRecordings`) records every k-th evaluation.

    ``stop_requested`` is asked between training iterations, when no episode is in
    flight; once it answers true the run writes a checkpoint and returns unfinished,
    so a stopped run loses nothing and ``resume`` continues it exactly.

    ``stop_at`` ends the session abruptly once that many episodes are done, as a
    crash would: whatever happened after the last checkpoint is lost to a resume
    (used to test resumption).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    config_path, csv_path, ckpt_path = out / "config.json", out / "log.csv", out / "checkpoint.pt"
    run = setup.run

    random.seed(setup.seed)
    torch.manual_seed(setup.seed)
    rng = np.random.default_rng(setup.seed)
    workers = _rollout_workers(setup)
    train_slots = _episode_slots(setup, run.slots, workers)
    eval_count = min(run.slots, run.eval_episodes)
    if run.eval_mode == "greedy" and setup.fidelity == "abstract" and not recordings:
        eval_count = run.eval_episodes   # greedy play draws no random numbers: all in lockstep, the same episodes
    if recordings:  # recorders watch Python environments
        eval_envs = [setup.make_env() for _ in range(eval_count)]
        eval_slots: EnvSlots = PythonSlots(eval_envs)
    else:
        eval_slots = _episode_slots(setup, eval_count)
    env = setup.make_env()  # the scenario's facts: spaces, snapshot, checkpoint checks
    spec = EnvSpec.of(env)
    learner = learner_class(setup.learner)(spec, setup.learner_config)
    snapshot = setup.snapshot(env)
    facts = checkpoint.scenario_facts(env, spec)
    epsilon_schedule = LinearSchedule(run.epsilon_start, run.epsilon_end, run.epsilon_decay_episodes)
    warm_up = getattr(learner, "warm_up_episodes", 0)

    def epsilon_at(episodes: int) -> float:
        """ε after ``episodes`` collected: it starts moving when the learner's warm-up (if any) is over."""
        return epsilon_schedule(max(0, episodes - warm_up))
    eval_seeds = [episode_seed(setup.seed, EVAL_STREAM, j) for j in range(run.eval_episodes)]

    state = {"episodes": 0, "started": 0, "next_eval": 0, "rows": 0, "wall_time": 0.0, "pending_returns": []}
    evaluations: list[tuple[int, float, float]] = []
    if resume:
        payload = checkpoint.load(ckpt_path)
        saved_snapshot = payload["snapshot"]
        diff = _differences(_comparable(_with_later_settings(saved_snapshot, setup)), _comparable(snapshot))
        if diff:
            raise checkpoint.CheckpointError(f"cannot resume {out}: the run's configuration differs: {'; '.join(diff)}")
        fatal, soft = checkpoint.mismatches(payload["scenario"], facts)
        if fatal or soft:
            raise checkpoint.CheckpointError(f"cannot resume {out}: the scenario changed: {'; '.join(fatal + soft)}")
        learner.load_state_dict(payload["learner"])
        state = dict(payload["runner"])
        state.setdefault("started", state["episodes"])
        evaluations = [tuple(e) for e in state.pop("evaluations")]
        _restore_rng_states(payload["rng"], rng)
        lines = csv_path.read_text().splitlines(keepends=True) if csv_path.exists() else []
        csv_path.write_text("".join(lines[: 1 + state["rows"]]))
    else:
        config_path.write_text(json.dumps(snapshot, indent=2) + "\n")
        with open(csv_path, "w", newline="") as f:
            csv.writer(f).writerow(CSV_COLUMNS)

    writer = SummaryWriter(str(out / "tensorboard"), purge_step=state["episodes"]) if SummaryWriter else None
    session_start = time.perf_counter()
    bar = tqdm(total=run.episodes, initial=state["episodes"], disable=not progress, unit="ep",
               desc=f"{setup.learner} {setup.scenario}", dynamic_ncols=True)

    def wall_time() -> float:
        return state["wall_time"] + time.perf_counter() - session_start

    def log_evaluation() -> None:
        with (recordings.evaluation(eval_envs[0], len(evaluations), state["episodes"]) if recordings
              else contextlib.nullcontext()):
            result = evaluate(eval_slots, policy_of(learner), eval_seeds, run.eval_mode, rng)
        pending = state["pending_returns"]
        row = {"episode": state["episodes"], "train_return": float(mean(pending)) if pending else float("nan"),
               "eval_return": result.discounted_return, "eval_return_undiscounted": result.ret,
               "epsilon": epsilon_at(state["episodes"]), "wall_time": round(wall_time(), 3)}
        with open(csv_path, "a", newline="") as f:
            csv.writer(f).writerow(_format_row(row))
        state["rows"] += 1
        state["pending_returns"] = []
        evaluations.append((state["episodes"], result.discounted_return, result.ret))
        bar.set_postfix(eval=f"{result.discounted_return:.2f}", eps=f"{row['epsilon']:.3f}")
        if writer:
            writer.add_scalar("return/eval_discounted", result.discounted_return, state["episodes"])
            writer.add_scalar("return/eval", result.ret, state["episodes"])

    def save_checkpoint() -> None:
        runner_state = {**state, "wall_time": wall_time(), "evaluations": [list(e) for e in evaluations]}
        checkpoint.save(ckpt_path, {"snapshot": snapshot, "scenario": facts, "learner": learner.state_dict(),
                                    "runner": runner_state, "rng": _rng_states(rng)})

    finished = False
    try:
        while True:
            done = state["episodes"]
            if done >= state["next_eval"] or (done >= run.episodes and (not evaluations or evaluations[-1][0] != done)):
                log_evaluation()
                while state["next_eval"] <= done:
                    state["next_eval"] += run.eval_every
            if done >= run.episodes:
                save_checkpoint()
                finished = True
                break
            if stop_requested is not None and stop_requested():
                save_checkpoint()
                break
            n = min(run.episodes_per_train, run.episodes - done)
            epsilon = epsilon_at(done)
            if run.collection == "first-finished":
                first = state["started"]
                batch, started = run_first_finished(
                    train_slots, learner.controller, n, lambda k: episode_seed(setup.seed, TRAIN_STREAM, first + k),
                    "explore", epsilon, rng)
                state["started"] = first + started
            else:
                seeds = [episode_seed(setup.seed, TRAIN_STREAM, done + k) for k in range(n)]
                batch = run_episodes(train_slots, learner.controller, seeds, "explore", epsilon, rng)
            with _cyclic_gc_paused():
                stats = learner.update(batch, epsilon)
            learner.after_episodes(done, done + n)
            state["episodes"] = done + n
            state["pending_returns"].extend(e.discounted_return for e in batch)
            bar.update(n)
            if writer:
                writer.add_scalar("return/train_discounted", mean(e.discounted_return for e in batch), done + n)
                writer.add_scalar("epsilon", epsilon, done + n)
                for key, value in stats.items():
                    writer.add_scalar(f"loss/{key}", value, done + n)
            if crossed(done, done + n, run.checkpoint_every):
                save_checkpoint()
            if stop_at is not None and state["episodes"] >= stop_at:
                break
    finally:
        bar.close()
        if workers:
            workers.close()
        if writer:
            writer.close()
        if recordings:
            recordings.close()
    return TrainResult(out, state["episodes"], evaluations, wall_time(), finished)


@dataclass
class TrainedPolicy:
    """A checkpoint's policy, ready to act on a scenario it fits."""

    learner: str
    episodes: int
    trained_on: dict[str, Any]
    controller: Controller
    make_env: Any
    make_trained_env: Any  # the scenario at the fidelity (and options) the policy was trained on


def load_policy(path: Path | str, scenario: str | None = None, options: dict[str, Any] | None = None,
                fidelity: str | None = None, force: bool = False) -> TrainedPolicy:
    """Rebuild a checkpoint's learner for evaluation on its scenario, or on another that fits.

    Observation/action sizes must match; a different scenario id, version or
    options is refused unless ``force`` (then the policy just runs on it).
    Another ``fidelity`` of the same scenario (e.g. a policy trained on the
    abstract scenario, evaluated on the physics twin) is what the fidelities
    are for: the checkpoint is checked against the scenario at its training
    fidelity, and of its options only those the other fidelity takes carry over.
    """
    payload = checkpoint.load(Path(path))
    snap = payload["snapshot"]
    try:
        cls = learner_class(snap["learner"])
        config = cls.Config(**snap["hyperparameters"])
    except (KeyError, TypeError, ValueError) as exc:
        raise checkpoint.CheckpointError(f"checkpoint {path} has an unusable learner configuration: {exc}") from exc
    saved_scenario = snap["scenario"]
    scenario_id = scenario or saved_scenario["id"]
    scenario_options = dict(options) if options is not None else (
        dict(saved_scenario["options"]) if scenario is None else {})
    saved_fidelity = saved_scenario.get("fidelity", "abstract")
    chosen_fidelity = fidelity or saved_fidelity
    trained_options = dict(scenario_options)
    if chosen_fidelity != saved_fidelity:
        accepted = twin.registry.entry(scenario_id).options_for(chosen_fidelity)
        scenario_options = {k: v for k, v in scenario_options.items() if k in accepted}

    def make_env():
        return twin.make(scenario_id, fidelity=chosen_fidelity, **scenario_options)

    def make_trained_env():
        return twin.make(scenario_id, fidelity=saved_fidelity, **trained_options)

    env = make_env()
    spec = EnvSpec.of(env)
    facts = checkpoint.scenario_facts(env, spec)
    saved_facts = dict(payload["scenario"])
    if chosen_fidelity != saved_fidelity:
        item = twin.registry.entry(scenario_id)
        trained = twin.registry.resolve_options(item, trained_options, saved_fidelity)
        trained.pop("horizon", None)
        facts["version"] = item.version_for(saved_fidelity, trained)
        saved_facts["options"] = {k: v for k, v in saved_facts["options"].items() if k in facts["options"]}
        facts["options"] = {k: v for k, v in facts["options"].items() if k in saved_facts["options"]}
    fatal, soft = checkpoint.mismatches(saved_facts, facts)
    if fatal:
        raise checkpoint.CheckpointError(
            f"checkpoint {path} does not fit scenario {scenario_id!r}: {'; '.join(fatal)}")
    if soft and not force:
        raise checkpoint.CheckpointError(
            f"checkpoint {path} was trained on another scenario: {'; '.join(soft)} (--force evaluates anyway)")
    learner = cls(spec, config)
    learner.load_state_dict(payload["learner"])
    return TrainedPolicy(snap["learner"], int(payload["runner"]["episodes"]), saved_scenario, policy_of(learner),
                         make_env, make_trained_env)
