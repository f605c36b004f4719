"""Warehouse Tool Delivery as a 2-D scene (metres): rooms, table, waypoints, robots, humans, tools."""

from __future__ import annotations

import rerun as rr

from twin.domains.warehouse import Warehouse
from twin.viz.common import BOX_COLOR, WALL_COLOR, agent_color, log_agents


def draw_static(stream: rr.RecordingStream, d: Warehouse) -> None:
    width, height = d.map_size
    boundary = d.layout["room_boundary_x"]
    stream.log("scene/walls", rr.LineStrips2D(
        [[(0, 0), (width, 0), (width, height), (0, height), (0, 0)], [(boundary, 0), (boundary, height)]],
        colors=[WALL_COLOR], radii=0.03,
    ), static=True)
    stream.log("scene/table", rr.Boxes2D(centers=[d.layout["table_centre"]], sizes=[d.layout["table_size"]],
                                         colors=[BOX_COLOR], labels=["table"]), static=True)
    points = [*d.workshops, d.wait_spot, *d.table_spots]
    labels = [f"W{i}" for i in range(d.n_humans)] + ["TR"] + [f"T{i}" for i in range(d.n_tbs)]
    stream.log("scene/waypoints", rr.Points2D(points, radii=0.06, colors=[(220, 60, 60)], labels=labels),
               static=True)


def draw(stream: rr.RecordingStream, d: Warehouse, engine) -> None:
    positions = [(d.tb_x[i], d.tb_y[i]) for i in range(d.n_tbs)] + [d.fetch_position]
    log_agents(stream, "scene/agents", engine, positions, radius=0.18)
    baskets = [
        ", ".join(f"{d.tool_types[k]} x{n}" for k, n in enumerate(d.basket[i]) if n) or "empty"
        for i in range(d.n_tbs)
    ]
    stream.log("scene/baskets", rr.Points2D([(d.tb_x[i], d.tb_y[i] - 0.25) for i in range(d.n_tbs)], radii=0.02,
                                            colors=[agent_color(i) for i in range(d.n_tbs)], labels=baskets))
    staged = [d.tool_types[k] for k in d.staged]
    cx, cy = d.layout["table_centre"]
    stream.log("scene/staging", rr.Points2D([(cx, cy - 0.2 * s) for s in range(len(staged))], radii=0.08,
                                            colors=[(240, 160, 40)], labels=staged))
    humans = [
        f"human {h}: sub-task {d.h_step[h] + 1}/{d.n_subtasks}"
        + (" done" if d.h_finished[h] else (" waiting" if d.h_left[h] <= 0 and not d.h_obtained[h] else ""))
        for h in range(d.n_humans)
    ]
    stream.log("scene/humans", rr.Points2D([(x + 0.4, y) for x, y in d.workshops], radii=0.2,
                                           colors=[(200, 200, 120)], labels=humans))
