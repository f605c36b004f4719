"""Box Pushing as a 2-D scene: grid, goal row, boxes, waypoints, robots with headings."""

from __future__ import annotations

import rerun as rr

from twin.domains.box_pushing import BB, STEP, BoxPushing
from twin.viz.common import BOX_COLOR, GOAL_COLOR, agent_color, log_agents, log_grid


def draw_static(stream: rr.RecordingStream, d: BoxPushing) -> None:
    log_grid(stream, "scene/grid", d.n, d.n)
    stream.log("scene/goal", rr.Boxes2D(mins=[(0, d.n - 1)], sizes=[(d.n, 1)], colors=[GOAL_COLOR],
                                        labels=["goal"]), static=True)
    names = ["SB0", "SB1", "BB0", "BB1"]
    stream.log("scene/waypoints", rr.Points2D([(c + 0.5, r + 0.5) for c, r in d.waypoints], radii=0.08,
                                              colors=[(220, 60, 60)], labels=names), static=True)


def draw(stream: rr.RecordingStream, d: BoxPushing, engine) -> None:
    centres = [(c + (1.0 if k == BB else 0.5), r + 0.5) for k, (c, r) in enumerate(d.boxes)]
    stream.log("scene/boxes", rr.Boxes2D(
        centers=centres,
        half_sizes=[(1.0 if k == BB else 0.5, 0.5) for k in range(len(d.boxes))],
        colors=[BOX_COLOR], labels=["small box", "small box", "big box"],
    ))
    positions = [(c + 0.5, r + 0.5) for c, r in d.pos]
    log_agents(stream, "scene/agents", engine, positions, radius=0.3)
    stream.log("scene/headings", rr.Arrows2D(
        origins=positions,
        vectors=[(0.4 * STEP[o][0], 0.4 * STEP[o][1]) for o in d.ori],
        colors=[agent_color(i) for i in range(len(positions))],
    ))
