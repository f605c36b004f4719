"""Capture Target as a 2-D scene: torus grid, the agents, the target and what each agent last saw."""

from __future__ import annotations

import rerun as rr

from twin.domains.capture_target import CaptureTarget
from twin.viz.common import agent_color, log_agents, log_grid


def draw_static(stream: rr.RecordingStream, d: CaptureTarget) -> None:
    log_grid(stream, "scene/grid", d.size, d.size)


def draw(stream: rr.RecordingStream, d: CaptureTarget, engine) -> None:
    log_agents(stream, "scene/agents", engine, [(x + 0.5, y + 0.5) for x, y in d.pos], radius=0.3)
    stream.log("scene/target", rr.Points2D([(d.target[0] + 0.5, d.target[1] + 0.5)], radii=0.2,
                                           colors=[(230, 40, 40)], labels=["target"]))
    seen = [(i, p) for i, p in enumerate(d.last_seen) if p is not None]
    stream.log("scene/last_seen", rr.Points2D([(x + 0.5, y + 0.5) for _, (x, y) in seen], radii=0.1,
                                              colors=[agent_color(i) for i, _ in seen]))
