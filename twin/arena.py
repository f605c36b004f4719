"""Warehouse arenas for the physics twin, composed with ``dm_control.mjcf`` (SPEC §4).

:func:`compose` builds one warehouse scene from the scenario file and the MJCF
files under ``scenes/``: the arena template (``arenas/warehouse.xml``: floor,
light, options), walls along the map's edges and the tool-room wall at
``map.room_boundary_x`` with its doorway, partitions between neighbouring
workshops on the same side of the corridor, the table (``objects/table.xml``,
resized to ``[table]``) with its supply stacks and staging slots, the tools
(``objects/<type>.xml``) stacked on it, a worker (``objects/human.xml``) beside
each workshop waypoint, the arm (``fetch`` by default) at its base position and
the mobile robots (``turtlebot2`` by default) at their starts.  Robots come from
the robot registry (:mod:`twin.robots`) by name.

Positions the physics needs changed (the Fetch closer to the table, hand-over
spots within reach, supply stacks and staging slots) are the ``[physics]``
table of the scenario file; everything else (map, rooms, waypoints, starts,
workshops) is the abstract scenario's data.

:func:`build` compiles the scene and returns an :class:`Arena`: the MuJoCo
model and data, the control clock, the robot handles the controllers use, the
tools, and the :class:`~controllers.warehouse.WarehouseLayout` the warehouse
macro-actions read.  ``Arena.team()`` gives the robots' macro-actions
(:class:`~controllers.warehouse.WarehouseTeam`), ``Arena.reset()`` restacks the
tools and puts the robots back (optionally perturbed), ``Arena.move_tool`` /
``restock`` are the scripted human's hand.  :func:`robot_scene` puts one
registered robot alone on the floor (for tests and new robots).

Physics settings (``[physics]``): 20 ms steps, implicit-fast integration,
elliptic friction cones, sleeping of resting bodies (tools; standing mobile
robots); one controller tick = 0.08 s; one abstract tick = ``tick_seconds``.
Tools touch the world with their bounding box and the arm and each other
with their shape (``scenes/objects``: fewer contacts, the same support).
The world's walls are excluded against the arm links that cannot reach them
(:mod:`twin.contact_filter`: the same trajectories, bit for bit, for less work).
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")  # dm_control imports a renderer; no display here

from dm_control import mjcf  # noqa: E402

from controllers.handles import Arm, MobileBase  # noqa: E402
from controllers.navigation import Map2D  # noqa: E402
from controllers.protocol import Sim  # noqa: E402
from controllers.warehouse import ToolInfo, WarehouseLayout, WarehouseTeam  # noqa: E402
from twin import robots  # noqa: E402
from twin.contact_filter import exclude_unreachable  # noqa: E402
from twin.registry import entry  # noqa: E402
from twin.scenario import Fields, Scenario, ScenarioFileError, load_scenario  # noqa: E402

WALL_THICKNESS = 0.1
WALL_HEIGHT = 1.0
HUMAN_RADIUS = 0.2
PARTITION_GAP = 0.35  # a partition ends this far from the waypoints, on the corridor side
STACK_OVERLAP = 0.0002  # m, a stacked tool starts this deep in the one under it (resting depth ~1 mm)


def scenes_dir() -> Path:
    from importlib import resources

    return Path(str(resources.files("scenes")))


@dataclass(frozen=True)
class PhysicsConfig:
    """The ``[physics]`` table of a warehouse scenario, checked."""

    mobile: str
    arm: str
    timestep: float
    control_period: float
    tick_seconds: float
    table_height: float
    fetch_position: tuple[float, float]
    fetch_yaw: float
    table_spots: list[tuple[float, float]]
    doorway: tuple[float, float]
    human_offset: float
    supply: list[tuple[float, float, float]]
    staging_slots: list[tuple[float, float]]
    starts: list[tuple[float, float]] | None = None  # TurtleBot starts where the abstract ones do not work physically


def physics_config(scenario: Scenario) -> PhysicsConfig:
    f = scenario.fields
    if "physics" not in f:
        raise ScenarioFileError(f"{scenario.path}: the physics twin needs a [physics] table")
    p = f.section("physics")
    n_spots = len(f.section("turtlebots").points("table_spots"))
    n_types = len(f.section("tools").get("types", list))
    capacity = f.section("fetch").integer("staging_capacity", minimum=1)
    spots = p.points("table_spots")
    if len(spots) != n_spots:
        raise ScenarioFileError(f"{scenario.path}: field 'physics.table_spots' must have {n_spots} entries, one per TurtleBot")
    supply = p.get("supply", list)
    if len(supply) != n_types or not all(isinstance(s, list) and len(s) == 3 for s in supply):
        raise ScenarioFileError(f"{scenario.path}: field 'physics.supply' must list [x, y, yaw] for each of the {n_types} tool types")
    slots = p.points("staging_slots")
    if len(slots) != capacity:
        raise ScenarioFileError(f"{scenario.path}: field 'physics.staging_slots' must have fetch.staging_capacity = {capacity} entries")
    door = p.numbers("doorway", 2)
    if not 0 <= door[0] < door[1] <= f.section("map").number("height"):
        raise ScenarioFileError(f"{scenario.path}: field 'physics.doorway' must be [y_low, y_high] inside the map")
    cfg = PhysicsConfig(
        mobile=p.get("mobile", str),
        arm=p.get("arm", str),
        timestep=p.number("timestep"),
        control_period=p.number("control_period"),
        tick_seconds=p.number("tick_seconds"),
        table_height=p.number("table_height"),
        fetch_position=tuple(p.numbers("fetch_position", 2)),
        fetch_yaw=p.number("fetch_yaw"),
        table_spots=spots,
        doorway=(door[0], door[1]),
        human_offset=p.number("human_offset"),
        supply=[tuple(float(v) for v in s) for s in supply],
        staging_slots=slots,
        starts=p.points("starts") if "starts" in p else None,
    )
    if cfg.starts is not None and len(cfg.starts) != n_spots:
        raise ScenarioFileError(f"{scenario.path}: field 'physics.starts' must have {n_spots} entries, one per TurtleBot")
    for name in ("timestep", "control_period", "tick_seconds", "table_height"):
        if getattr(cfg, name) <= 0:
            raise ScenarioFileError(f"{scenario.path}: field 'physics.{name}' must be positive")
    if cfg.control_period < cfg.timestep:
        raise ScenarioFileError(f"{scenario.path}: field 'physics.control_period' must be at least physics.timestep")
    return cfg


def _scenario(scenario: str | Scenario | Path) -> Scenario:
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, Path) or str(scenario).endswith(".toml"):
        return load_scenario(Path(scenario))
    return entry(str(scenario)).scenario


def tool_file(type_name: str, path: Path) -> Path:
    """``objects/<type with underscores>.xml`` for a tool type named in ``tools.types``."""
    f = scenes_dir() / "objects" / (type_name.strip().lower().replace(" ", "_").replace("-", "_") + ".xml")
    if not f.is_file():
        raise ScenarioFileError(f"{path}: field 'tools.types' names {type_name!r}, which has no model {f}")
    return f


# the arena template and the fixed objects, under scenes/: composed into every arena, digested by its version
ARENA_FILE, TABLE_FILE, HUMAN_FILE = Path("arenas/warehouse.xml"), Path("objects/table.xml"), Path("objects/human.xml")


def scene_files(scenario: str | Scenario | Path, mobile: str | None = None, arm: str | None = None) -> list[Path]:
    """Every file :func:`compose` builds this scenario's arena from (the physics version digests them)."""
    s = _scenario(scenario)
    cfg = physics_config(s)
    types = s.fields.section("tools").get("types", list)
    robot_specs = [robots.get(mobile or cfg.mobile, kind="mobile"), robots.get(arm or cfg.arm, kind="arm")]
    return ([scenes_dir() / f for f in (ARENA_FILE, TABLE_FILE, HUMAN_FILE)]
            + [tool_file(t, s.path) for t in types]
            + [f for spec in robot_specs for f in (spec.path, spec.mjcf_path)])


def _quat_z(yaw: float) -> list[float]:
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]


@dataclass
class _Facts:
    """The scenario data the composer needs, read once."""

    width: float
    height: float
    boundary: float
    table_centre: tuple[float, float]
    table_size: tuple[float, float]
    workshops: list[tuple[float, float]]
    wait_spot: tuple[float, float]
    starts: list[tuple[float, float]]
    types: list[str]
    per_type: int


def _facts(s: Scenario) -> _Facts:
    f = s.fields
    world, table, bots, tools = f.section("map"), f.section("table"), f.section("turtlebots"), f.section("tools")
    return _Facts(
        width=world.number("width"),
        height=world.number("height"),
        boundary=world.number("room_boundary_x"),
        table_centre=tuple(table.numbers("centre", 2)),
        table_size=tuple(table.numbers("size", 2)),
        workshops=[tuple(w.numbers("waypoint", 2)) for w in f.sections("workshops")],
        wait_spot=tuple(bots.numbers("tool_room_wait_spot", 2)),
        starts=bots.points("starts"),
        types=list(tools.get("types", list)),
        per_type=tools.integer("per_type", minimum=1),
    )


def walls(facts: _Facts, cfg: PhysicsConfig) -> list[tuple[str, tuple[float, float, float, float]]]:
    """The walls as (name, (xmin, ymin, xmax, ymax)): outer walls, tool-room wall with doorway, partitions."""
    W, H, t = facts.width, facts.height, WALL_THICKNESS
    out = [
        ("wall_south", (-t, -t, W + t, 0.0)),
        ("wall_north", (-t, H, W + t, H + t)),
        ("wall_west", (-t, 0.0, 0.0, H)),
        ("wall_east", (W, 0.0, W + t, H)),
    ]
    b = facts.boundary
    y0, y1 = cfg.doorway
    if y0 > 0:
        out.append(("wall_toolroom_south", (b - t / 2, 0.0, b + t / 2, y0)))
    if y1 < H:
        out.append(("wall_toolroom_north", (b - t / 2, y1, b + t / 2, H)))
    mid = H / 2
    for side in (1, -1):
        shops = sorted(w for w in facts.workshops if (w[1] >= mid) == (side == 1))
        for k, (a, c) in enumerate(zip(shops, shops[1:])):
            if abs(c[0] - a[0]) < 0.5:
                continue
            x = (a[0] + c[0]) / 2
            if side == 1:
                y_from = max(a[1], c[1]) + PARTITION_GAP
                out.append((f"wall_partition_n{k}", (x - t / 2, y_from, x + t / 2, H)))
            else:
                y_to = min(a[1], c[1]) - PARTITION_GAP
                out.append((f"wall_partition_s{k}", (x - t / 2, 0.0, x + t / 2, y_to)))
    return out


def human_positions(facts: _Facts, cfg: PhysicsConfig) -> list[tuple[float, float, float]]:
    """(x, y, yaw) of each worker: beside its waypoint, away from the corridor, facing the waypoint."""
    out = []
    for wx, wy in facts.workshops:
        side = 1.0 if wy >= facts.height / 2 else -1.0
        out.append((wx, wy + side * cfg.human_offset, -side * math.pi / 2))
    return out


def compose(
    scenario: str | Scenario | Path,
    mobile: str | None = None,
    arm: str | None = None,
    **overrides,
) -> tuple[mjcf.RootElement, dict]:
    """The scene as a ``dm_control.mjcf`` model, and the facts needed to bind it.

    ``overrides`` replace fields of the ``[physics]`` table (e.g. ``timestep=0.002``).
    """
    s = _scenario(scenario)
    cfg = physics_config(s)
    if overrides:
        unknown = set(overrides) - set(PhysicsConfig.__dataclass_fields__)
        if unknown:
            raise ScenarioFileError(f"{s.path}: no [physics] field(s) {sorted(unknown)} to override")
        cfg = dataclasses.replace(cfg, **overrides)
    facts = _facts(s)
    if cfg.starts is not None:
        facts.starts = list(cfg.starts)
    mobile_spec = robots.get(mobile or cfg.mobile, kind="mobile")
    arm_spec = robots.get(arm or cfg.arm, kind="arm")
    root = mjcf.from_path(str(scenes_dir() / ARENA_FILE))
    root.model = s.id
    root.option.timestep = cfg.timestep

    # walls
    for name, (x0, y0, x1, y1) in walls(facts, cfg):
        root.worldbody.add(
            "geom", name=name, dclass="world", type="box", material="wall",
            size=[(x1 - x0) / 2, (y1 - y0) / 2, WALL_HEIGHT / 2],
            pos=[(x0 + x1) / 2, (y0 + y1) / 2, WALL_HEIGHT / 2],
        )

    # table
    table = mjcf.from_path(str(scenes_dir() / TABLE_FILE))
    table.model = "table"
    sx, sy = facts.table_size
    h = cfg.table_height
    table.find("geom", "top").size = [sx / 2, sy / 2, 0.02]
    table.find("geom", "top").pos = [0, 0, h - 0.02]
    for name, (px, py) in {"leg_pp": (1, 1), "leg_pn": (1, -1), "leg_np": (-1, 1), "leg_nn": (-1, -1)}.items():
        leg = table.find("geom", name)
        leg.size = [0.025, 0.025, (h - 0.04) / 2]
        leg.pos = [px * (sx / 2 - 0.03), py * (sy / 2 - 0.03), (h - 0.04) / 2]
    table.find("site", "top").pos = [0, 0, h]
    tbody = table.find("body", "table")
    cx, cy = facts.table_centre
    for k, (x, y, yaw) in enumerate(cfg.supply):
        tbody.add("site", name=f"supply_{k}", pos=[x - cx, y - cy, h], size=[0.01], rgba=[0.2, 0.8, 0.2, 0.6])
    for k, (x, y) in enumerate(cfg.staging_slots):
        tbody.add("site", name=f"staging_{k}", pos=[x - cx, y - cy, h], size=[0.01], rgba=[0.9, 0.5, 0.1, 0.8])
        tbody.add("geom", name=f"staging_mark_{k}", type="cylinder", size=[0.11, 0.0005], pos=[x - cx, y - cy, h + 0.0005],
                  contype=0, conaffinity=0, rgba=[0.9, 0.5, 0.1, 0.35], group=1)
    root.attach(table).pos = [cx, cy, 0.0]

    # tools, stacked by type at their supply spot
    tool_names = []
    tool_models = []
    for k, type_name in enumerate(facts.types):
        path = tool_file(type_name, s.path)
        for i in range(facts.per_type):
            tool = mjcf.from_path(str(path))
            tool.model = f"tool_{k}_{i}"
            frame = root.attach(tool)
            frame.add("freejoint")
            tool_names.append((tool.model, k, type_name))
            tool_models.append((tool.model, k, type_name, tool))

    # workers
    for i, (x, y, yaw) in enumerate(human_positions(facts, cfg)):
        human = mjcf.from_path(str(scenes_dir() / HUMAN_FILE))
        human.model = f"human_{i}"
        frame = root.attach(human)
        frame.pos = [x, y, 0.0]
        frame.quat = _quat_z(yaw)

    # the arm
    fetch = arm_spec.mjcf()
    fetch.model = "fetch"
    frame = root.attach(fetch)
    frame.pos = [cfg.fetch_position[0], cfg.fetch_position[1], 0.0]
    frame.quat = _quat_z(cfg.fetch_yaw)

    # weld constraints that may assist a grasp (inactive until both pads touch the tool)
    grip_body = fetch.find("site", arm_spec.frames["end_effector"]).parent
    for name, _, _, tool in tool_models:
        body = tool.worldbody.body[0]
        root.equality.add("weld", name=f"grasp_{name}", body1=grip_body, body2=body, active="false")

    # the mobile robots
    for i, (x, y) in enumerate(facts.starts):
        bot = mobile_spec.mjcf()
        bot.model = f"turtlebot_{i}"
        frame = root.attach(bot)
        frame.pos = [x, y, 0.0]
        frame.add("freejoint")

    return root, {"scenario": s, "config": cfg, "facts": facts, "mobile": mobile_spec, "arm": arm_spec, "tools": tool_names}


@dataclass
class Arena:
    """A compiled warehouse scene with its robot handles, tools and layout."""

    scenario: Scenario
    config: PhysicsConfig
    root: mjcf.RootElement
    model: mujoco.MjModel
    data: mujoco.MjData
    sim: Sim
    layout: WarehouseLayout
    turtlebots: list[MobileBase]
    fetch: Arm
    mobile_spec: robots.RobotSpec
    arm_spec: robots.RobotSpec
    wall_geoms: list[int]

    @property
    def tools(self) -> list[ToolInfo]:
        return self.layout.tools

    def reset(self, rng: np.random.Generator | None = None, jitter: float = 0.0, yaw_jitter: float = 0.0,
              start_yaws: list[float] | None = None, settle: float = 0.3) -> None:
        """Tools stacked at their supply spots, robots at their starts, the arm at home; then settle.

        ``jitter`` (m) and ``yaw_jitter`` (rad) perturb each tool within its slot, uniformly, with ``rng``.
        """
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        rng = rng or np.random.default_rng(0)
        lay = self.layout
        level: dict[int, float] = {}
        for tool in lay.tools:
            x, y, yaw = lay.supply[tool.type]
            if jitter:
                x += rng.uniform(-jitter, jitter)
                y += rng.uniform(-jitter, jitter)
            if yaw_jitter:
                yaw += rng.uniform(-yaw_jitter, yaw_jitter)
            # each tool pressed STACK_OVERLAP into what is under it, so its contacts act from the first step:
            # placed with 1 mm gaps, a stack fell as one column until its bottom tool landed, and each tool
            # above then hit the one under it harder (the top one of four after 4 cm at 20 ms steps, 13 mm
            # deep), tilting clamps (benchmarks/RESULTS.md, "sixth pass"); exactly touching, MuJoCo's box
            # tests may or may not report the contact
            z = lay.table_z + level.get(tool.type, 0.0) - STACK_OVERLAP
            level[tool.type] = level.get(tool.type, 0.0) + tool.height - STACK_OVERLAP
            adr = m.jnt_qposadr[tool.joint]
            d.qpos[adr : adr + 7] = [x, y, z, *_quat_z(yaw)]
        for i, bot in enumerate(self.turtlebots):
            sx, sy = lay.starts[i]
            yaw = start_yaws[i] if start_yaws is not None else math.pi
            a = bot.qadr
            d.qpos[a : a + 7] = [sx, sy, 0.0005, *_quat_z(yaw)]
        arm = self.fetch
        d.qpos[arm.qadr] = arm.params.home
        hold_servos(m, d, arm.actuators, arm.params.home)
        d.qpos[arm.gripper_qadr] = arm.params.gripper_open
        d.ctrl[arm.gripper_actuators] = arm.params.gripper_open
        m.eq_active0[:] = 0
        d.eq_active[:] = 0
        mujoco.mj_forward(m, d)
        from controllers.manipulation import gravity_for, gravity_hold

        gravity_for(arm, self.arm_spec.mjcf_path).forget()
        hold = gravity_hold(self.sim, arm, self.arm_spec.mjcf_path)
        for _ in range(max(1, round(settle / self.sim.control_dt))):
            hold()
            mujoco.mj_step(m, d, self.sim.substeps)
        d.time = 0.0
        self.sim.reset()

    def move_tool(self, tool: ToolInfo, x: float, y: float, z: float, yaw: float = 0.0) -> None:
        """Put a tool somewhere without contact forces (the scripted human's hand; log it)."""
        m, d = self.model, self.data
        adr = m.jnt_qposadr[tool.joint]
        d.qpos[adr : adr + 7] = [x, y, z, *_quat_z(yaw)]
        dadr = m.jnt_dofadr[tool.joint]
        d.qvel[dadr : dadr + 6] = 0.0
        mujoco.mj_forward(m, d)  # wakes the tool if it slept (its state changed)
        tree = m.body_treeid[tool.body]
        if -mujoco.mjMINAWAKE < d.tree_asleep[tree] < 0:
            # awake but still for long enough to sleep on the next step, where it was put (in the air, say):
            # it gets the full count of steps to fall and settle first
            d.tree_asleep[tree] = -mujoco.mjMINAWAKE

    def restock(self, tool: ToolInfo) -> None:
        """Put a tool back on top of its supply stack (e.g. after a human used it)."""
        x, y, yaw = self.layout.supply[tool.type]
        d = self.data
        top = self.layout.table_z
        for t in self.layout.tools:
            p = d.xpos[t.body]
            if t is not tool and t.type == tool.type and math.hypot(p[0] - x, p[1] - y) < 0.06:
                top = max(top, p[2] + t.height + 0.001)
        self.move_tool(tool, x, y, top + 0.0005, yaw)

    def welds(self) -> dict[int, int]:
        """Tool body id -> the (inactive) weld equality that may assist its grasp."""
        m = self.model
        return {int(m.eq_obj2id[i]): i for i in range(m.neq) if m.equality(i).name.startswith("grasp_")}

    def team(self, seed: int = 0, **options) -> WarehouseTeam:
        """The robots' warehouse macro-actions (controllers) in this arena."""
        f = self.scenario.fields
        fetch, bots = f.section("fetch"), f.section("turtlebots")
        kw = dict(
            search_ticks=fetch.integer("search_ticks"),
            pass_ticks=fetch.integer("pass_ticks"),
            wait_ticks=fetch.integer("wait_ticks"),
            go_tool_wait=bots.integer("go_tool_wait"),
            seed=seed,
        )
        kw.update(options)
        return WarehouseTeam(self.sim, self.layout, self.turtlebots, self.fetch, self.arm_spec.mjcf_path, self.welds(), **kw)

    def robot_contacts(self, bot: MobileBase, geoms: list[int]) -> bool:
        """Whether a robot touches any of ``geoms`` (e.g. the walls) now."""
        d = self.data
        n = d.ncon
        if not n:
            return False
        g1, g2 = d.contact.geom1[:n], d.contact.geom2[:n]
        mine = np.isin(g1, bot.geoms) & np.isin(g2, geoms) | np.isin(g2, bot.geoms) & np.isin(g1, geoms)
        return bool(mine.any())


def build(
    scenario: str | Scenario | Path,
    mobile: str | None = None,
    arm: str | None = None,
    reset: bool = True,
    skip_unreachable_contacts: bool = True,
    **overrides,
) -> Arena:
    """Compose, compile and bind a warehouse arena (robots chosen by registry name).

    ``overrides`` replace fields of the scenario's ``[physics]`` table for this arena.
    ``skip_unreachable_contacts`` excludes the world's walls against the arm links that provably
    cannot reach them (:mod:`twin.contact_filter`; the trajectories are the same bit for bit, faster).
    """
    root, info = compose(scenario, mobile, arm, **overrides)
    s, cfg, facts = info["scenario"], info["config"], info["facts"]
    xml = root.to_xml_string()
    try:
        spec = mujoco.MjSpec.from_string(xml, root.get_assets())
        # mobile robots may sleep while they stand still (actuated trees never would by default); their
        # handle wakes them when it commands a motion, contacts with awake bodies wake them too
        bots_frames = {f"turtlebot_{i}/" for i in range(len(facts.starts))}
        for body in spec.bodies:
            if body.name in bots_frames:
                body.sleep = mujoco.mjtSleepPolicy.mjSLEEP_ALLOWED
        if skip_unreachable_contacts:
            exclude_unreachable(spec, str(info["arm"].mjcf_path), "fetch/", cfg.fetch_position)
        model = spec.compile()
    except ValueError as exc:
        raise ScenarioFileError(f"{s.path}: the composed physics scene does not compile: {exc}") from exc
    data = mujoco.MjData(model)
    sim = Sim(model, data, cfg.control_period)
    mobile_spec, arm_spec = info["mobile"], info["arm"]
    bots = [mobile_spec.bind(model, data, f"turtlebot_{i}/", name=f"turtlebot_{i}") for i in range(len(facts.starts))]
    fetch = arm_spec.bind(model, data, "fetch/", name="fetch")
    # the arm may sleep while it holds still, as the mobile robots (~9 % of the physics in scripted
    # episodes); its handle wakes it when a set point changes
    model.tree_sleep_policy[fetch.tree] = mujoco.mjtSleepPolicy.mjSLEEP_ALLOWED
    tools = []
    for name, k, type_name in info["tools"]:
        frame = model.body(f"{name}/").id
        joint = [j for j in range(model.njnt) if model.jnt_bodyid[j] == frame][0]
        grasp = model.site(f"{name}/grasp").id
        body = int(model.site_bodyid[grasp])
        bodies = [b for b in range(model.nbody) if b == frame or model.body_parentid[b] == frame]
        geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] in bodies]
        tools.append(ToolInfo(name=name, type=k, type_name=type_name, body=body, joint=joint, grasp_site=grasp,
                              height=_tool_height(model, geoms), half_extent=_tool_half_extent(model, geoms),
                              geoms=geoms, bodies=bodies))
    wall_names = [n for n, _ in walls(facts, cfg)]
    wall_geoms = [model.geom(n).id for n in wall_names]
    grid = Map2D(
        facts.width,
        facts.height,
        boxes=[box for _, box in walls(facts, cfg)]
        + [(facts.table_centre[0] - facts.table_size[0] / 2, facts.table_centre[1] - facts.table_size[1] / 2,
            facts.table_centre[0] + facts.table_size[0] / 2, facts.table_centre[1] + facts.table_size[1] / 2)],
        discs=[(cfg.fetch_position[0], cfg.fetch_position[1], _base_radius(model, fetch))]
        + [(x, y, HUMAN_RADIUS) for x, y, _ in human_positions(facts, cfg)],
    )
    layout = WarehouseLayout(
        map=grid,
        workshops=list(facts.workshops),
        wait_spot=facts.wait_spot,
        table_spots=list(cfg.table_spots),
        starts=list(facts.starts),
        supply=list(cfg.supply),
        staging_slots=list(cfg.staging_slots),
        table_z=cfg.table_height,
        table_rect=(facts.table_centre[0] - facts.table_size[0] / 2, facts.table_centre[1] - facts.table_size[1] / 2,
                    facts.table_centre[0] + facts.table_size[0] / 2, facts.table_centre[1] + facts.table_size[1] / 2),
        tool_types=list(facts.types),
        tools=tools,
        tick_seconds=cfg.tick_seconds,
        humans=[(x, y) for x, y, _ in human_positions(facts, cfg)],
        table_geom=model.geom("table/top").id,
    )
    arena = Arena(s, cfg, root, model, data, sim, layout, bots, fetch, mobile_spec, arm_spec, wall_geoms)
    if reset:
        arena.reset()
    return arena


def _tool_height(model, geoms: list[int]) -> float:
    top = 0.0
    for g in geoms:
        if model.geom_contype[g] or model.geom_conaffinity[g]:
            if int(model.geom_type[g]) == int(mujoco.mjtGeom.mjGEOM_BOX):
                top = max(top, model.geom_pos[g][2] + model.geom_size[g][2])
    return float(top)


def _tool_half_extent(model, geoms: list[int]) -> float:
    """Radius of the tool's footprint about its origin (for basket margins)."""
    out = 0.0
    for g in geoms:
        if int(model.geom_type[g]) == int(mujoco.mjtGeom.mjGEOM_BOX):
            c = model.geom_pos[g][:2]
            s = model.geom_size[g][:2]
            out = max(out, math.hypot(abs(c[0]) + s[0], abs(c[1]) + s[1]))
    return float(out)


def _base_radius(model, arm: Arm) -> float:
    out = 0.0
    for g in range(model.ngeom):
        if model.geom_bodyid[g] == arm.base and (model.geom_contype[g] or model.geom_conaffinity[g]):
            if int(model.geom_type[g]) == int(mujoco.mjtGeom.mjGEOM_CYLINDER):
                out = max(out, math.hypot(*model.geom_pos[g][:2]) + model.geom_size[g][0])
    return out or 0.3


def hold_servos(model, data, actuators, q) -> None:
    """Set position servos to hold ``q``; a servo that filters its set point (``timeconst``) starts there too."""
    data.ctrl[actuators] = q
    for a, target in zip(actuators, q):
        if model.actuator_actadr[a] >= 0:
            data.act[model.actuator_actadr[a]] = target


def robot_scene(name: str, pose: tuple[float, float, float] = (0.0, 0.0, 0.0), control_period: float = 0.08,
                timestep: float = 0.02):
    """One registered robot alone on the arena's floor: (model, data, handle, sim).

    Mobile robots get a free joint; arms stand at ``pose`` and start at home.
    """
    spec = robots.get(name)
    root = mjcf.from_path(str(scenes_dir() / ARENA_FILE))
    root.model = f"{name}_scene"
    root.option.timestep = timestep
    robot = spec.mjcf()
    robot.model = name
    frame = root.attach(robot)
    frame.pos = [pose[0], pose[1], 0.0005 if spec.kind == "mobile" else 0.0]
    frame.quat = _quat_z(pose[2])
    if spec.kind == "mobile":
        frame.add("freejoint")
    model = mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
    data = mujoco.MjData(model)
    handle = spec.bind(model, data, f"{name}/", name=name)
    if spec.kind == "arm":
        data.qpos[handle.qadr] = spec.home
        hold_servos(model, data, handle.actuators, spec.home)
    mujoco.mj_forward(model, data)
    return model, data, handle, Sim(model, data, control_period)
