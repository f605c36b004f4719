"""Overcooked as a 2-D scene: counters and stations, vegetables with chop progress, plates, chefs."""

from __future__ import annotations

import rerun as rr

from twin.domains.overcooked import AGENT, DELIVERY, KNIFE, SPACE, VEGETABLES, Overcooked
from twin.viz.common import WALL_COLOR, log_agents, log_grid

STATION_COLORS = {KNIFE: (170, 170, 200), DELIVERY: (250, 220, 90)}
VEGETABLE_COLORS = [(230, 60, 50), (90, 200, 70), (200, 170, 230)]


def _centre(d: Overcooked, cell: int) -> tuple[float, float]:
    """Row x, column y of the kitchen drawn with row 0 at the top."""
    x, y = divmod(cell, d.W)
    return y + 0.5, d.H - x - 0.5


def draw_static(stream: rr.RecordingStream, d: Overcooked) -> None:
    log_grid(stream, "scene/grid", d.W, d.H)
    cells = [c for c, code in enumerate(d.layout.codes) if code not in (SPACE, AGENT)]
    stream.log("scene/counters", rr.Boxes2D(
        centers=[_centre(d, c) for c in cells], half_sizes=[(0.5, 0.5)],
        colors=[STATION_COLORS.get(d.layout.codes[c], WALL_COLOR) for c in cells],
    ), static=True)
    stations = [(c, "knife") for c in d.layout.knives] + [(d.delivery_cell, "delivery")]
    stream.log("scene/stations", rr.Points2D([_centre(d, c) for c, _ in stations], radii=0.05,
                                             labels=[name for _, name in stations]), static=True)


def draw(stream: rr.RecordingStream, d: Overcooked, engine) -> None:
    stream.log("scene/vegetables", rr.Points2D(
        [_centre(d, d.pos[j]) for j in range(3)], radii=0.2, colors=VEGETABLE_COLORS,
        labels=[f"{VEGETABLES[j]} {d.chops[j]}/{d.chops_needed}" for j in range(3)],
    ))
    plates = range(d.P0, d.K0)
    stream.log("scene/plates", rr.Points2D([_centre(d, d.pos[j]) for j in plates], radii=0.28,
                                           colors=[(240, 240, 240)], labels=[d.item_name(j) for j in plates]))
    positions = [_centre(d, d.pos[d.A0 + i]) for i in range(d.n_agents)]
    log_agents(stream, "scene/agents", engine, positions, radius=0.35)
