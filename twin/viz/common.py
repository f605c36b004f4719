"""Pieces every 2-D drawing shares: colours, grid lines, agent labels."""

from __future__ import annotations

import rerun as rr

from twin.core import NO_MACRO, MacroEngine

AGENT_COLORS = [(60, 120, 230), (60, 180, 90), (210, 80, 190), (240, 160, 40), (120, 120, 120)]
BOX_COLOR = (150, 100, 50)
GOAL_COLOR = (250, 220, 90, 90)
WALL_COLOR = (90, 90, 90)


def agent_color(i: int) -> tuple[int, int, int]:
    return AGENT_COLORS[i % len(AGENT_COLORS)]


def macro_label(engine: MacroEngine, i: int) -> str:
    """``agent_0: Push`` — the agent and its running macro-action."""
    name = engine.domain.agents[i]
    macro = engine.macro[i]
    return name if macro == NO_MACRO else f"{name}: {engine.domain.action_names[i][macro]}"


def log_grid(stream: rr.RecordingStream, path: str, width: int, height: int) -> None:
    """Cell borders of a width x height grid with unit cells, logged once."""
    strips = [[(x, 0), (x, height)] for x in range(width + 1)]
    strips += [[(0, y), (width, y)] for y in range(height + 1)]
    stream.log(path, rr.LineStrips2D(strips, colors=[(200, 200, 200)], radii=0.01), static=True)


def log_agents(stream: rr.RecordingStream, path: str, engine: MacroEngine, positions, radius: float) -> None:
    stream.log(path, rr.Points2D(
        positions,
        radii=radius,
        colors=[agent_color(i) for i in range(len(positions))],
        labels=[macro_label(engine, i) for i in range(len(positions))],
    ))
