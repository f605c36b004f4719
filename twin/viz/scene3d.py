"""The physics twin as a 3-D rerun scene (SPEC §7).

:class:`ModelScene` turns a compiled MuJoCo model into rerun geometry and
poses: every visible geom (groups 0–2) of a body becomes part of a static
shape batch under ``world/bodies/<body>`` (boxes, spheres and ellipsoids,
capsules, cylinders, planes as thin boxes, meshes), logged once; per frame one
``Transform3D`` per body whose pose (as rerun stores it, float32) changed
since it was last logged (the world pose from ``mjData.xpos``/``xquat``), so
resting tools and the fixed furniture cost nothing.  Bodies welded to the world get their pose once, statically.

:class:`TwinDrawer` is the drawer an :class:`~twin.viz.recorder.EpisodeRecorder`
uses for a physics-twin domain (one with ``arena``, ``team`` and
``control_listeners``): the model scene, body poses every ``control_every``
control periods and at every tick's end, and what the controllers are doing —
each navigation's OMPL path (``world/plans/<robot>``), the arm's IK target and
the waypoint it moves to (``world/ik/...``), and grasp and release events plus
the team's and the domain's log lines, e.g. a human taking a tool (``world/events``).

Timelines: besides the recorder's ``tick``, ``episode`` and ``episode_tick``
(rows logged while a tick is simulated carry that tick), every row carries
``control_tick``, the control periods across all recorded episodes — the
timeline to watch the motion on.
"""

from __future__ import annotations

import mujoco
import numpy as np
import rerun as rr

from controllers.protocol import Status
from twin.viz.common import agent_color
from twin.viz.video import world_bounds

VISIBLE_GROUPS = 3  # MuJoCo's viewer shows geom groups 0, 1 and 2 by default
DEFAULT_RGBA = (0.5, 0.5, 0.5, 1.0)  # a geom with this rgba and a material takes the material's colour
PLANE_MARGIN = 0.5  # m beyond the world's other geoms that an infinite plane is drawn
PLAN_HEIGHT = 0.03  # m above the floor that planned paths are drawn
AXIS_LENGTH = 0.08  # m, IK target axes
IK_AXIS_COLORS = [(230, 50, 50), (50, 200, 50), (60, 90, 240)]  # x, y, z
MAX_BUFFERED_FRAMES = 200  # pose frames kept before they are sent: few large chunks, bounded memory

G = mujoco.mjtGeom


def body_path(model: mujoco.MjModel, body: int) -> str:
    """``world/bodies/<body name>`` (the name escaped: MJCF names contain ``/``)."""
    name = model.body(body).name or f"body_{body}"
    return f"world/bodies/{rr.escape_entity_path_part(name)}"


def _xyzw(wxyz) -> list[float]:
    w, x, y, z = (float(v) for v in wxyz)
    return [x, y, z, w]


def _rgba(model: mujoco.MjModel, g: int) -> np.ndarray:
    rgba = model.geom_rgba[g]
    mat = int(model.geom_matid[g])
    if mat >= 0 and np.allclose(rgba, DEFAULT_RGBA):
        rgba = model.mat_rgba[mat]
    return np.clip(np.round(np.asarray(rgba) * 255), 0, 255).astype(np.uint8)


def _rot(wxyz) -> np.ndarray:
    out = np.zeros(9)
    mujoco.mju_quat2Mat(out, np.asarray(wxyz, dtype=float))
    return out.reshape(3, 3)


class ModelScene:
    """A MuJoCo model's geometry (static, per body) and its bodies' poses (per frame) in a rerun stream."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        self.model, self.data = model, data
        bodies = range(1, model.nbody)
        self.paths = [body_path(model, b) for b in range(model.nbody)]
        fixed = [b for b in bodies if model.body_weldid[b] == 0 and model.body_mocapid[b] < 0]
        self.fixed = np.array(fixed, dtype=int)
        self.moving = np.array([b for b in bodies if b not in set(fixed)], dtype=int)
        self._last_pos: np.ndarray | None = None
        self._last_quat: np.ndarray | None = None
        self._frames: list[tuple[dict[str, int], np.ndarray, np.ndarray, np.ndarray]] = []

    # -- geometry, once --------------------------------------------------------------------------

    def log_geometry(self, stream: rr.RecordingStream) -> None:
        """Every visible geom, batched per body and shape; the world frame is z-up."""
        m = self.model
        stream.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        by_body: dict[int, list[int]] = {}
        for g in range(m.ngeom):
            if m.geom_group[g] < VISIBLE_GROUPS and m.geom_rgba[g][3] > 0:
                by_body.setdefault(int(m.geom_bodyid[g]), []).append(g)
        for body, geoms in by_body.items():
            for kind, archetype in self._shapes(geoms).items():
                stream.log(f"{self.paths[body]}/{kind}", archetype, static=True)
        for b in self.fixed:
            stream.log(self.paths[b], self._transform(b), static=True)

    def _shapes(self, geoms: list[int]) -> dict[str, object]:
        """Rerun archetypes for one body's geoms, in the body's frame, keyed by entity name."""
        m = self.model
        batches: dict[int, list[int]] = {}
        for g in geoms:
            batches.setdefault(int(m.geom_type[g]), []).append(g)
        out: dict[str, object] = {}
        solid = rr.components.FillMode.Solid

        def poses(gs):
            return [m.geom_pos[g] for g in gs], [_xyzw(m.geom_quat[g]) for g in gs], [_rgba(m, g) for g in gs]

        if G.mjGEOM_BOX in batches:
            gs = batches[G.mjGEOM_BOX]
            centres, quats, colours = poses(gs)
            out["boxes"] = rr.Boxes3D(half_sizes=[m.geom_size[g] for g in gs], centers=centres, quaternions=quats,
                                      colors=colours, fill_mode=solid)
        round_ones = batches.get(G.mjGEOM_SPHERE, []) + batches.get(G.mjGEOM_ELLIPSOID, [])
        if round_ones:
            centres, quats, colours = poses(round_ones)
            half = [m.geom_size[g] if m.geom_type[g] == G.mjGEOM_ELLIPSOID else [m.geom_size[g][0]] * 3
                    for g in round_ones]
            out["ellipsoids"] = rr.Ellipsoids3D(half_sizes=half, centers=centres, quaternions=quats, colors=colours,
                                                fill_mode=solid)
        if G.mjGEOM_CAPSULE in batches:
            gs = batches[G.mjGEOM_CAPSULE]
            _, quats, colours = poses(gs)
            # rerun's capsule runs from its origin along +z; MuJoCo's is centred on the geom's frame
            bases = [m.geom_pos[g] - _rot(m.geom_quat[g])[:, 2] * m.geom_size[g][1] for g in gs]
            out["capsules"] = rr.Capsules3D(lengths=[2 * m.geom_size[g][1] for g in gs],
                                            radii=[m.geom_size[g][0] for g in gs], translations=bases,
                                            quaternions=quats, colors=colours)
        if G.mjGEOM_CYLINDER in batches:
            gs = batches[G.mjGEOM_CYLINDER]
            centres, quats, colours = poses(gs)
            out["cylinders"] = rr.Cylinders3D(lengths=[2 * m.geom_size[g][1] for g in gs],
                                              radii=[m.geom_size[g][0] for g in gs], centers=centres,
                                              quaternions=quats, colors=colours, fill_mode=solid)
        if G.mjGEOM_PLANE in batches:
            gs = batches[G.mjGEOM_PLANE]
            centres, quats, colours = poses(gs)
            half = [self._plane_half_size(g) for g in gs]
            lowered = [c - _rot(m.geom_quat[g])[:, 2] * 0.001 for c, g in zip(centres, gs)]  # top face at the plane
            out["planes"] = rr.Boxes3D(half_sizes=half, centers=lowered, quaternions=quats, colors=colours,
                                       fill_mode=solid)
        for g in batches.get(G.mjGEOM_MESH, []):
            out[f"mesh_{g}"] = self._mesh(g)
        return out

    def _plane_half_size(self, g: int) -> list[float]:
        """A finite plane's own size; an infinite one spans the world's other geoms plus a margin."""
        m = self.model
        hx, hy = float(m.geom_size[g][0]), float(m.geom_size[g][1])
        if hx > 0 and hy > 0:
            return [hx, hy, 0.001]
        low, high = world_bounds(m)
        centre = m.geom_pos[g][:2]
        reach = np.maximum(np.abs(low[:2] - centre), np.abs(high[:2] - centre)) + PLANE_MARGIN
        return [float(reach[0]), float(reach[1]), 0.001]

    def _mesh(self, g: int) -> rr.Mesh3D:
        m = self.model
        k = int(m.geom_dataid[g])
        v0, nv = int(m.mesh_vertadr[k]), int(m.mesh_vertnum[k])
        f0, nf = int(m.mesh_faceadr[k]), int(m.mesh_facenum[k])
        vertices = m.mesh_vert[v0:v0 + nv] @ _rot(m.geom_quat[g]).T + m.geom_pos[g]
        return rr.Mesh3D(vertex_positions=vertices, triangle_indices=m.mesh_face[f0:f0 + nf],
                         albedo_factor=_rgba(m, g))

    # -- poses, per frame --------------------------------------------------------------------------

    def _transform(self, b: int) -> rr.Transform3D:
        d = self.data
        return rr.Transform3D(translation=d.xpos[b], quaternion=rr.Quaternion(xyzw=_xyzw(d.xquat[b])))

    def capture(self, times: dict[str, int], everything: bool = False) -> None:
        """Keep the world pose of every moving body whose stored pose changed (all with ``everything``).

        rerun stores poses as float32, so a body counts as moved when its float32 pose differs from the
        last one kept: physics noise far below that resolution (the standing Fetch's base) costs no rows,
        and what is stored is exactly what a row per frame would have stored.  ``times`` are the frame's
        timeline values.  Frames are sent by :meth:`flush`, one batch per body: a rerun call and a chunk
        cost far more than a row, so poses go out a few hundred frames at a time.
        """
        d = self.data
        pos = d.xpos[self.moving].astype(np.float32)
        quat = d.xquat[self.moving].astype(np.float32)
        if everything or self._last_pos is None:
            changed = np.ones(len(self.moving), dtype=bool)
            self._last_pos, self._last_quat = pos.copy(), quat.copy()  # the frame keeps its own arrays
        else:
            changed = np.any(pos != self._last_pos, axis=1) | np.any(quat != self._last_quat, axis=1)
            self._last_pos[changed], self._last_quat[changed] = pos[changed], quat[changed]
        if changed.any():
            self._frames.append((dict(times), pos, quat, changed))

    @property
    def pending(self) -> int:
        """Captured frames not yet sent."""
        return len(self._frames)

    def flush(self, stream: rr.RecordingStream) -> None:
        """Send the captured frames: per body that moved, its poses as columns on the frames' timelines."""
        if not self._frames:
            return
        changed = np.array([f[3] for f in self._frames])
        pos = np.array([f[1] for f in self._frames])
        quat = np.array([f[2] for f in self._frames])[:, :, [1, 2, 3, 0]]  # MuJoCo wxyz -> rerun xyzw
        times = {name: np.array([f[0][name] for f in self._frames]) for name in self._frames[0][0]}
        self._frames.clear()
        for j in np.flatnonzero(changed.any(axis=0)):
            rows = changed[:, j]
            stream.send_columns(
                self.paths[self.moving[j]],
                indexes=[rr.TimeColumn(name, sequence=values[rows]) for name, values in times.items()],
                columns=rr.Transform3D.columns(translation=pos[rows, j], quaternion=quat[rows, j]),
            )


class TwinDrawer:
    """Draws a physics-twin domain for :class:`~twin.viz.recorder.EpisodeRecorder`: 3-D scene and controllers.

    It keeps the recorder's ``tick``, ``episode`` and ``episode_tick`` counts itself (it is drawn once at each
    episode start and after each tick), so rows logged between ticks carry the tick they belong to.
    """

    def __init__(self, domain, control_every: int = 1) -> None:
        if control_every < 1:
            raise ValueError(f"body poses are logged every K control periods; K must be at least 1, got {control_every}")
        self.domain = domain
        self.control_every = control_every
        self.scene = ModelScene(domain.arena.model, domain.arena.data)
        self.stream: rr.RecordingStream | None = None
        self.tick = 0
        self.episode = -1
        self.episode_tick = 0
        self.control_tick = 0
        self._since_poses = 0
        self._plans: dict[int, int | None] = {}
        self._ik_last = None
        self._ik_frames: list[tuple[dict[str, int], tuple | None]] = []
        self._held: object | None = None
        self._logs: dict[str, tuple[list | None, int]] = {}

    def _times(self, in_progress: bool) -> dict[str, int]:
        ahead = int(in_progress)  # between ticks: the tick being simulated
        return {"tick": self.tick + ahead, "episode": self.episode, "episode_tick": self.episode_tick + ahead,
                "control_tick": self.control_tick}

    # -- the recorder's drawer interface -----------------------------------------------------------

    def draw_static(self, stream: rr.RecordingStream, domain) -> None:
        self.scene.log_geometry(stream)
        stream.log("world/ik/target", rr.Arrows3D.from_fields(colors=IK_AXIS_COLORS, radii=0.004), static=True)
        stream.log("world/ik/waypoint", rr.Points3D.from_fields(colors=[(250, 200, 40)], radii=0.012), static=True)

    def draw(self, stream: rr.RecordingStream, domain, engine) -> None:
        """At an episode's start (every pose) and at every tick's end (the poses since the last frame)."""
        self.stream = stream
        starting = engine.t == 0
        if starting:
            self.episode += 1
            self._plans, self._held, self._logs = {}, None, {}
            stream.log("world/plans", rr.Clear(recursive=True))
        else:
            self.tick += 1
        self.episode_tick = engine.t
        stream.set_time("control_tick", sequence=self.control_tick)
        times = self._times(False)
        if starting or self._since_poses:
            self.scene.capture(times, everything=starting)
            self._since_poses = 0
        self._controllers(stream, times)
        if self.scene.pending + len(self._ik_frames) >= MAX_BUFFERED_FRAMES:
            self.flush(stream)

    def attach(self, stream: rr.RecordingStream) -> None:
        """Follow the physics between ticks (poses every ``control_every`` control periods)."""
        self.stream = stream
        if self.after_control not in self.domain.control_listeners:
            self.domain.control_listeners.append(self.after_control)

    def detach(self) -> None:
        if self.after_control in self.domain.control_listeners:
            self.domain.control_listeners.remove(self.after_control)
        if self.stream is not None:
            self.flush(self.stream)

    def flush(self, stream: rr.RecordingStream) -> None:
        """Send the buffered frames (poses, IK targets)."""
        self.scene.flush(stream)
        self._flush_ik(stream)

    def after_control(self) -> None:
        """Called by the domain after every control period."""
        self.control_tick += 1
        self._since_poses += 1
        if self.stream is None:
            return
        self.stream.set_time("control_tick", sequence=self.control_tick)  # for the rows the tick's end logs
        if self._since_poses < self.control_every:
            return
        self._since_poses = 0
        times = self._times(True)
        self.scene.capture(times)
        for name, value in times.items():
            self.stream.set_time(name, sequence=value)
        self._controllers(self.stream, times)
        if self.scene.pending + len(self._ik_frames) >= MAX_BUFFERED_FRAMES:
            self.flush(self.stream)

    # -- controllers -------------------------------------------------------------------------------

    def _controllers(self, stream: rr.RecordingStream, times: dict[str, int]) -> None:
        team = self.domain.team
        self._log_plans(stream, team)
        self._capture_ik(times, team.manip)
        self._log_events(stream, team)

    def _log_plans(self, stream: rr.RecordingStream, team) -> None:
        for i, nav in enumerate(team.navs):
            path = nav.path if nav.status is Status.RUNNING else None
            shown = self._plans.get(i)
            if (None if path is None else id(path)) == shown:
                continue
            entity = f"world/plans/turtlebot_{i}"
            if path is None:
                stream.log(entity, rr.Clear(recursive=False))
            else:
                strip = [(x, y, PLAN_HEIGHT) for x, y in path]
                stream.log(entity, rr.LineStrips3D([strip], colors=[agent_color(i)], radii=0.015,
                                                   labels=[f"turtlebot_{i} plan"]))
            self._plans[i] = None if path is None else id(path)

    def _capture_ik(self, times: dict[str, int], manip) -> None:
        """Keep the IK target (a pose) and the waypoint it moves to, when they changed; none while the arm rests."""
        target = manip.ik.frame_task.transform_target_to_world if manip.status is Status.RUNNING else None
        if target is None:
            state = None
        else:
            segment = manip.segment
            waypoint = segment["p1"] if segment is not None and "p1" in segment else None
            state = (np.asarray(target.translation(), float), np.asarray(target.rotation().as_matrix(), float),
                     None if waypoint is None else np.asarray(waypoint, float))
        if _same_ik(state, self._ik_last):
            return
        self._ik_last = state
        self._ik_frames.append((times, state))

    def _flush_ik(self, stream: rr.RecordingStream) -> None:
        """Send the IK frames as columns: three axis arrows and a point per frame, none while the arm rests."""
        if not self._ik_frames:
            return
        frames, self._ik_frames = self._ik_frames, []
        indexes = [rr.TimeColumn(name, sequence=[t[name] for t, _ in frames]) for name in frames[0][0]]
        moving = [state for _, state in frames if state is not None]
        origins = np.array([state[0] for state in moving for _ in range(3)]).reshape(-1, 3)
        vectors = np.array([(state[1] * AXIS_LENGTH).T for state in moving]).reshape(-1, 3)
        stream.send_columns("world/ik/target", indexes=indexes, columns=rr.Arrows3D.columns(
            origins=origins, vectors=vectors).partition([0 if state is None else 3 for _, state in frames]))
        points = [state[2] for _, state in frames if state is not None and state[2] is not None]
        stream.send_columns("world/ik/waypoint", indexes=indexes, columns=rr.Points3D.columns(
            positions=np.array(points).reshape(-1, 3)).partition(
            [0 if state is None or state[2] is None else 1 for _, state in frames]))

    def _log_events(self, stream: rr.RecordingStream, team) -> None:
        held = team.manip.held
        if held is not self._held:
            if self._held is not None:
                x, y, z = self.domain.arena.data.xpos[self._held.body]
                stream.log("world/events", rr.TextLog(
                    f"released {self._held.name} ({self._held.type_name}) at ({x:.2f}, {y:.2f}, {z:.2f})", level="INFO"))
            if held is not None:
                stream.log("world/events", rr.TextLog(f"grasped {held.name} ({held.type_name})", level="INFO"))
            self._held = held
        for source, lines in (("team", team.log), ("domain", getattr(self.domain, "log", []))):
            owner, seen = self._logs.get(source, (None, 0))
            if owner is not lines:  # a new episode's list
                seen = 0
            for line in lines[seen:]:
                level = "WARN" if "refused" in line or "fault" in line else "INFO"
                stream.log("world/events", rr.TextLog(line, level=level))
            self._logs[source] = (lines, len(lines))



def _same_ik(a, b) -> bool:
    if a is None or b is None:
        return a is b
    if (a[2] is None) != (b[2] is None):
        return False
    return all(x is None or np.array_equal(x, y) for x, y in zip(a, b))
