"""Warehouse macro-actions as controllers (SPEC §4), on top of navigation and manipulation.

TurtleBot: ``Go-W(i)``, ``Go-TR``, ``Go-Tool``.  Fetch: ``Wait-M``,
``Pass-to-M(i)``, ``Search-Tool(j)`` — the macro-action indices of the abstract
domain (:mod:`twin.domains.warehouse`).  Each is a
:class:`~controllers.protocol.Controller` with a tick budget, so every
macro-action ends.  They read the arena through :class:`WarehouseLayout`
(plain data filled by ``twin.arena``) and the physical state of the scene.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from controllers.navigation import Map2D


@dataclass
class ToolInfo:
    """One tool in the scene: its free body, grasp site, type and size."""

    name: str
    type: int
    type_name: str
    body: int  # the body with the tool's geoms (frame = the tool's frame)
    joint: int  # its free joint
    grasp_site: int
    height: float
    half_extent: float  # footprint radius about the tool's origin
    geoms: list[int] = field(default_factory=list)
    bodies: list[int] = field(default_factory=list)


@dataclass
class WarehouseLayout:
    """Where things are in a warehouse arena (world frame, metres)."""

    map: Map2D
    workshops: list[tuple[float, float]]
    wait_spot: tuple[float, float]
    table_spots: list[tuple[float, float]]
    starts: list[tuple[float, float]]
    supply: list[tuple[float, float, float]]  # per tool type: x, y, yaw of its stack
    staging_slots: list[tuple[float, float]]
    table_z: float
    table_rect: tuple[float, float, float, float]
    tool_types: list[str]
    tools: list[ToolInfo]
    tick_seconds: float
    humans: list[tuple[float, float]]
    table_geom: int = -1
