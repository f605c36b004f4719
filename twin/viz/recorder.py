"""Record episodes to a rerun ``.rrd`` file as they run.

:class:`EpisodeRecorder` is an engine observer: attached to an environment's
engine, it logs the scene after every tick (drawn by the scenario's domain
drawer in :mod:`twin.viz`), the team reward and return, and each agent's
macro-action timeline — a text event when a macro-action starts and when it
ends (with its status and duration) plus a per-tick series of the running
macro-action's index.  Entity paths:

* ``scene/...`` — the domain's drawing (static geometry logged once),
* ``team/reward``, ``team/return`` — one row per tick,
* ``macro/<agent>`` — the running macro-action index, one row per tick,
* ``timeline/<agent>`` — start and end events.

A physics-twin episode (``fidelity="physics"``) is drawn in 3-D instead
(:mod:`twin.viz.scene3d`: ``world/...``, body poses every ``control_every``
control periods, planned paths, IK targets, grasps and releases); rewards and
timelines are the same.

Timelines: ``tick`` counts ticks across all recorded episodes (so several
episodes share one file without overlap), ``episode`` is the episode index
and ``episode_tick`` the tick within the episode.  Data goes to disk as it is
logged, so long runs do not grow memory.
"""

from __future__ import annotations

import importlib
from pathlib import Path

import rerun as rr

from twin.core import STATUS_NAMES, MacroEngine
from twin.env import MacroParallelEnv
from twin.registry import entry
from twin.viz.observer import EngineObserver


def drawer_for(env: MacroParallelEnv, control_every: int = 1):
    """What draws the scene: the 3-D twin drawer for a physics-twin domain, else ``twin.viz.<domain>`` (2-D).

    A drawer has ``draw_static(stream, domain)`` and ``draw(stream, domain, engine)``; one that follows
    the physics between ticks also has ``attach(stream)`` and ``detach()``.
    """
    if env.fidelity == "physics":
        from twin.viz.scene3d import TwinDrawer

        return TwinDrawer(env.domain, control_every)
    domain_module = entry(env.scenario_id).scenario.domain
    return importlib.import_module(f"twin.viz.{domain_module}")


class EpisodeRecorder(EngineObserver):
    """Writes the episodes of one environment to a rerun recording file.

    ``every``: of the episodes run while attached, record the first and then every K-th (an environment
    run in lockstep with others cannot be attached per episode from outside).  ``control_every``: twin
    body poses every K control periods.
    """

    def __init__(self, path: str | Path, env: MacroParallelEnv, control_every: int = 1, every: int = 1) -> None:
        if every < 1:
            raise ValueError(f"record every K-th episode: K must be at least 1, got {every}")
        self.path = Path(path)
        self.env = env
        self.every = every
        self.drawer = drawer_for(env, control_every)
        self.stream = rr.RecordingStream("macro-twin", recording_id=f"{env.scenario_id}-{self.path.stem}")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.stream.save(str(self.path))
        self.stream.log("scenario", rr.TextDocument(f"{env.scenario_id} version {env.version}"), static=True)
        self.drawer.draw_static(self.stream, env.domain)
        self.names = env.possible_agents
        self.tick = 0
        self.episode = -1  # index of the recorded episode
        self.seen = 0  # episodes started while attached
        self.recording = False
        self.started_at = [0] * len(self.names)

    @property
    def recorded(self) -> int:
        return self.episode + 1

    def summary(self) -> str:
        return f"recorded {self.recorded} episode(s) to {self.path}"

    def _follow_physics(self, on: bool) -> None:
        if hasattr(self.drawer, "attach"):
            self.drawer.attach(self.stream) if on else self.drawer.detach()

    def _set_time(self, engine: MacroEngine) -> None:
        self.stream.set_time("tick", sequence=self.tick)
        self.stream.set_time("episode", sequence=self.episode)
        self.stream.set_time("episode_tick", sequence=engine.t)

    def episode_started(self, engine: MacroEngine) -> None:
        self.recording = self.seen % self.every == 0
        self.seen += 1
        self._follow_physics(self.recording)
        if not self.recording:
            return
        self.episode += 1
        self._set_time(engine)
        self.drawer.draw(self.stream, engine.domain, engine)

    def macro_started(self, engine: MacroEngine, agent: int) -> None:
        if not self.recording:
            return
        self._set_time(engine)
        self.started_at[agent] = engine.t
        name = engine.domain.action_names[agent][engine.macro[agent]]
        self.stream.log(f"timeline/{self.names[agent]}", rr.TextLog(f"start {name}", level="INFO"))

    def after_tick(self, engine: MacroEngine, reward: float) -> None:
        if not self.recording:
            return
        self.tick += 1
        self._set_time(engine)
        domain = engine.domain
        self.stream.log("team/reward", rr.Scalars(reward))
        self.stream.log("team/return", rr.Scalars(engine.episode_return))
        for i, name in enumerate(self.names):
            self.stream.log(f"macro/{name}", rr.Scalars(float(engine.macro[i])))
            if engine.ready[i]:
                macro = domain.action_names[i][engine.macro[i]]
                status = STATUS_NAMES[domain.status[i]]
                ticks = engine.t - self.started_at[i]
                self.stream.log(f"timeline/{name}", rr.TextLog(f"end {macro} {status} after {ticks} ticks", level="INFO"))
        self.drawer.draw(self.stream, domain, engine)

    def close(self) -> None:
        self.detach()
        self.stream.flush()
        self.stream.disconnect()
