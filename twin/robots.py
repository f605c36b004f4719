"""The robot registry (SPEC §8): robots by name, each an MJCF file plus a small registration.

A robot is two files in ``scenes/robots/``: its MJCF model and a TOML
registration naming the frames, joints and actuators the controllers need and
the controllers that drive it (``twin/ROBOTS.md`` explains how to add one).
Scenarios choose robots by name (``mobile = "turtlebot3_waffle_pi"``).

Two kinds exist:

* ``mobile`` — a differential-drive base with a basket.  Wheel radius, track
  and footprint radius are read from the MJCF (so the registration cannot
  disagree with the model); the root body has no joint (the scene composer
  attaches it with a free joint); wheel actuators must be velocity servos.
* ``arm`` — a stationary manipulator: the joints the IK may move with one
  position servo each (force-limited), a two-pad gripper, an end-effector site
  whose x axis is the approach direction and y axis the closing direction.

Every registration is checked when it is loaded: a missing field, an MJCF that
does not compile, or a name that is not in the model raises
:class:`RobotModelError` naming the file and the problem; an unknown robot name
raises :class:`UnknownRobotError` with the known names.
"""

from __future__ import annotations

import difflib
import math
import tomllib
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from twin.scenario import Fields, ScenarioFileError

KINDS = ("mobile", "arm")
# An arm's collision bit (scenes/objects: a tool's shaped geoms touch only geoms with this contype bit,
# its hull the world): every collision geom of an arm has it and accepts no bit (conaffinity 0), or it
# would touch the hull, which encloses the shape (and itself).
ARM_CONTYPE_BIT = 2
CONTROLLERS = {
    "mobile": ("diff_drive", "navigation"),
    "arm": ("manipulation",),
}
# controller name -> the class that implements it (module:attribute), see controllers/
CONTROLLER_CLASSES = {
    "diff_drive": "controllers.diff_drive:DiffDriveTracker",
    "navigation": "controllers.navigation:Navigator",
    "manipulation": "controllers.manipulation:Manipulator",
}


def controller_class(name: str):
    """The controller class registered under ``name`` (e.g. ``"navigation"``)."""
    import importlib

    if name not in CONTROLLER_CLASSES:
        raise RobotError(f"unknown controller {name!r} (known: {', '.join(sorted(CONTROLLER_CLASSES))})")
    module, attr = CONTROLLER_CLASSES[name].split(":")
    return getattr(importlib.import_module(module), attr)


class RobotError(ValueError):
    """Base class of robot registry errors."""


class RobotModelError(RobotError):
    """A robot's registration or MJCF file is malformed."""


class UnknownRobotError(RobotError, KeyError):
    """No robot is registered under that name."""

    def __str__(self) -> str:
        return str(self.args[0])


def robot_dir() -> Path:
    return Path(str(resources.files("scenes"))) / "robots"


@dataclass(frozen=True)
class RobotSpec:
    """One registered robot: its files, names and the numbers read from its model."""

    name: str
    kind: str
    path: Path  # the registration file
    mjcf_path: Path
    description: str
    controllers: tuple[str, ...]
    frames: dict[str, str]
    # mobile
    wheel_joints: tuple[str, ...] = ()
    wheel_actuators: tuple[str, ...] = ()
    max_speed: float = 0.0
    max_yaw_rate: float = 0.0
    max_accel: float = 0.0
    wheel_radius: float = 0.0
    track: float = 0.0
    radius: float = 0.0
    basket_half: tuple[float, float] = (0.0, 0.0)
    basket_height: float = 0.0
    # arm
    arm_joints: tuple[str, ...] = ()
    arm_actuators: tuple[str, ...] = ()
    max_velocity: tuple[float, ...] = ()
    home: tuple[float, ...] = ()
    clearance_geoms: tuple[str, ...] = ()
    gripper_joints: tuple[str, ...] = ()
    gripper_actuators: tuple[str, ...] = ()
    pads: tuple[str, ...] = ()
    gripper_open: float = 0.0
    gripper_closed: float = 0.0
    posture_cost: tuple[float, ...] = ()
    efforts: tuple[float, ...] = ()
    extra: dict[str, Any] = field(default_factory=dict)

    def mjcf(self):
        """A fresh ``dm_control.mjcf`` model of the robot, ready to attach."""
        import os

        os.environ.setdefault("MUJOCO_GL", "egl")  # dm_control imports a renderer; no display is needed
        from dm_control import mjcf

        return mjcf.from_path(str(self.mjcf_path))

    def compile(self) -> mujoco.MjModel:
        return mujoco.MjModel.from_xml_path(str(self.mjcf_path))

    def bind(self, model: mujoco.MjModel, data: mujoco.MjData, prefix: str = "", name: str | None = None):
        """The controllers' handle of this robot inside a compiled scene (names prefixed)."""
        from controllers.handles import Arm, ArmParams, MobileBase, MobileParams

        name = name or self.name
        if self.kind == "mobile":
            return MobileBase(
                model,
                data,
                name=name,
                prefix=prefix,
                base_body=self.frames["base"],
                basket_site=self.frames["basket"],
                wheel_joints=self.wheel_joints,
                wheel_actuators=self.wheel_actuators,
                params=MobileParams(
                    wheel_radius=self.wheel_radius,
                    track=self.track,
                    radius=self.radius,
                    max_speed=self.max_speed,
                    max_yaw_rate=self.max_yaw_rate,
                    max_accel=self.max_accel,
                ),
            )
        return Arm(
            model,
            data,
            name=name,
            prefix=prefix,
            base_body=self.frames["base"],
            end_effector=self.frames["end_effector"],
            joints=self.arm_joints,
            actuators=self.arm_actuators,
            gripper_joints=self.gripper_joints,
            gripper_actuators=self.gripper_actuators,
            pads=tuple(self.pads),
            clearance_geoms=self.clearance_geoms,
            params=ArmParams(
                home=self.home,
                max_velocity=self.max_velocity,
                gripper_open=self.gripper_open,
                gripper_closed=self.gripper_closed,
                posture_cost=self.posture_cost,
            ),
        )


# -- loading and checking ---------------------------------------------------------------


def load(path: str | Path) -> RobotSpec:
    """Read and check one registration file (and the MJCF it names)."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise RobotModelError(f"{path}: cannot read robot registration: {exc}") from exc
    try:
        return _parse(Fields(data, path), path)
    except ScenarioFileError as exc:
        raise RobotModelError(str(exc)) from exc


def _parse(f: Fields, path: Path) -> RobotSpec:
    name = f.get("name", str)
    kind = f.choice("kind", KINDS)
    mjcf_path = (path.parent / f.get("mjcf", str)).resolve()
    controllers = tuple(f.get("controllers", list))
    for c in controllers:
        if c not in CONTROLLERS[kind]:
            raise RobotModelError(
                f"{path}: field 'controllers' names {c!r}, not a controller for a {kind} robot "
                f"(known: {list(CONTROLLERS[kind])})"
            )
    if not mjcf_path.is_file():
        raise RobotModelError(f"{path}: field 'mjcf': no MJCF file {mjcf_path}")
    try:
        model = mujoco.MjModel.from_xml_path(str(mjcf_path))
    except ValueError as exc:
        raise RobotModelError(f"robot {name!r}: MJCF file {mjcf_path} does not compile: {exc}") from exc
    check = _Checker(model, mjcf_path, name)
    frames = f.section("frames")
    base = frames.get("base", str)
    check.body(base, "frames.base")
    roots = [b for b in range(1, model.nbody) if model.body_parentid[b] == 0]
    if len(roots) != 1:
        raise RobotModelError(f"robot {name!r}: {mjcf_path} must have exactly one root body, has {len(roots)}")
    common = dict(name=name, kind=kind, path=path, mjcf_path=mjcf_path, description=f.get("description", str, ""),
                  controllers=controllers)
    if kind == "mobile":
        return _mobile(f, frames, check, model, roots[0], common)
    return _arm(f, frames, check, model, common)


def _mobile(f: Fields, frames: Fields, check: "_Checker", model, root: int, common: dict) -> RobotSpec:
    name = common["name"]
    basket = frames.get("basket", str)
    check.site(basket, "frames.basket", box=True)
    if model.body_jntnum[root] != 0:
        raise RobotModelError(
            f"robot {name!r}: the root body of {check.path} must have no joint (the scene composer adds the free joint)"
        )
    wheels = f.section("wheels")
    joints = tuple(wheels.get("joints", list))
    actuators = tuple(wheels.get("actuators", list))
    if len(joints) != 2 or len(actuators) != 2:
        raise RobotModelError(f"{f.path}: fields 'wheels.joints' and 'wheels.actuators' must name two (left, right)")
    jids = [check.joint(j, "wheels.joints", (mujoco.mjtJoint.mjJNT_HINGE,)) for j in joints]
    for a, j in zip(actuators, jids):
        aid = check.actuator(a, "wheels.actuators", j)
        if not (model.actuator_biastype[aid] == mujoco.mjtBias.mjBIAS_AFFINE and model.actuator_biasprm[aid][1] == 0
                and model.actuator_biasprm[aid][2] < 0):
            raise RobotModelError(f"robot {name!r}: actuator {a!r} in {check.path} must be a velocity servo")
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    base_id = check.body(frames.get("base", str), "frames.base")
    bpos, brot = data.xpos[base_id], data.xmat[base_id].reshape(3, 3)
    anchors, radii = [], []
    for j in jids:
        body = model.jnt_bodyid[j]
        axis = brot.T @ (data.xmat[body].reshape(3, 3) @ model.jnt_axis[j])
        if abs(abs(axis[1]) - 1.0) > 1e-6:
            raise RobotModelError(f"robot {name!r}: wheel joint {model.joint(j).name!r} must turn about the base's y axis")
        anchors.append(brot.T @ (data.xanchor[j] - bpos))
        geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == body and _collides(model, g)]
        if not geoms or int(model.geom_type[geoms[0]]) not in (int(mujoco.mjtGeom.mjGEOM_CYLINDER), int(mujoco.mjtGeom.mjGEOM_SPHERE)):
            raise RobotModelError(f"robot {name!r}: wheel {model.joint(j).name!r} needs a cylinder or sphere collision geom")
        radii.append(float(model.geom_size[geoms[0]][0]))
    if abs(radii[0] - radii[1]) > 1e-9:
        raise RobotModelError(f"robot {name!r}: the two wheels have different radii {radii}")
    if not anchors[0][1] > anchors[1][1]:
        raise RobotModelError(f"robot {name!r}: the first wheel in 'wheels.joints' must be the left one (+y)")
    track = float(anchors[0][1] - anchors[1][1])
    radius = _footprint(model, data, base_id)
    drive = f.section("drive")
    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, basket)
    return RobotSpec(
        **common,
        frames={"base": frames.get("base", str), "basket": basket},
        wheel_joints=joints,
        wheel_actuators=actuators,
        max_speed=_positive(drive, "max_speed"),
        max_yaw_rate=_positive(drive, "max_yaw_rate"),
        max_accel=_positive(drive, "max_accel"),
        wheel_radius=radii[0],
        track=track,
        radius=radius,
        basket_half=(float(model.site_size[sid][0]), float(model.site_size[sid][1])),
        basket_height=float(data.site_xpos[sid][2] - bpos[2]),
    )


def _arm(f: Fields, frames: Fields, check: "_Checker", model, common: dict) -> RobotSpec:
    name = common["name"]
    ee = frames.get("end_effector", str)
    check.site(ee, "frames.end_effector")
    arm = f.section("arm")
    joints = tuple(arm.get("joints", list))
    actuators = tuple(arm.get("actuators", list))
    if not joints or len(joints) != len(actuators):
        raise RobotModelError(f"{f.path}: fields 'arm.joints' and 'arm.actuators' must be non-empty and of equal length")
    kinds = (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)
    jids = [check.joint(j, "arm.joints", kinds) for j in joints]
    efforts = []
    for a, j in zip(actuators, jids):
        aid = check.actuator(a, "arm.actuators", j)
        _check_position_servo(model, aid, name, check.path)
        efforts.append(float(model.actuator_forcerange[aid][1]))
    home = arm.numbers("home", len(joints))
    for k, (q, j) in enumerate(zip(home, jids)):
        if model.jnt_limited[j] and not model.jnt_range[j][0] - 1e-9 <= q <= model.jnt_range[j][1] + 1e-9:
            raise RobotModelError(f"{f.path}: field 'arm.home'[{k}] = {q} is outside the range of {joints[k]!r}")
    vmax = arm.numbers("max_velocity", len(joints))
    if any(v <= 0 for v in vmax):
        raise RobotModelError(f"{f.path}: field 'arm.max_velocity' must be positive")
    posture_cost = tuple(arm.numbers("posture_cost", len(joints), [1e-2] * len(joints)))
    if any(c < 0 for c in posture_cost):
        raise RobotModelError(f"{f.path}: field 'arm.posture_cost' must not be negative")
    clearance = tuple(arm.get("clearance_geoms", list, []))
    for g in clearance:
        check.geom(g, "arm.clearance_geoms")
    grip = f.section("gripper")
    gj = tuple(grip.get("joints", list))
    ga = tuple(grip.get("actuators", list))
    pads = tuple(grip.get("pads", list))
    if len(pads) != 2:
        raise RobotModelError(f"{f.path}: field 'gripper.pads' must name the two finger-pad geoms")
    if not gj or len(gj) != len(ga):
        raise RobotModelError(f"{f.path}: fields 'gripper.joints' and 'gripper.actuators' must be of equal length")
    for a, j in zip(ga, gj):
        aid = check.actuator(a, "gripper.actuators", check.joint(j, "gripper.joints", kinds))
        _check_position_servo(model, aid, name, check.path)
    for p in pads:
        check.geom(p, "gripper.pads")
    for g in range(model.ngeom):
        if _collides(model, g) and (not model.geom_contype[g] & ARM_CONTYPE_BIT or model.geom_conaffinity[g]):
            raise RobotModelError(
                f"robot {name!r}: collision geom {model.geom(g).name or g!r} in {check.path} must have contype bit "
                f"{ARM_CONTYPE_BIT} and conaffinity 0 (has {model.geom_contype[g]} / {model.geom_conaffinity[g]}): a tool's "
                f"shape touches only geoms with that bit, its hull, which encloses the shape, what accepts theirs")
    return RobotSpec(
        **common,
        frames={"base": frames.get("base", str), "end_effector": ee},
        arm_joints=joints,
        arm_actuators=actuators,
        max_velocity=tuple(vmax),
        home=tuple(home),
        posture_cost=posture_cost,
        clearance_geoms=clearance,
        gripper_joints=gj,
        gripper_actuators=ga,
        pads=pads,
        gripper_open=grip.number("open"),
        gripper_closed=grip.number("closed"),
        efforts=tuple(efforts),
    )


def _check_position_servo(model, aid: int, name: str, path: Path) -> None:
    kp = model.actuator_gainprm[aid][0]
    if not (model.actuator_biastype[aid] == mujoco.mjtBias.mjBIAS_AFFINE and kp > 0
            and abs(model.actuator_biasprm[aid][1] + kp) < 1e-9):
        raise RobotModelError(f"robot {name!r}: actuator {model.actuator(aid).name!r} in {path} must be a position servo")
    if not model.actuator_forcelimited[aid]:
        raise RobotModelError(
            f"robot {name!r}: actuator {model.actuator(aid).name!r} in {path} must have a force range (the joint's effort)"
        )


def _positive(f: Fields, name: str) -> float:
    v = f.number(name)
    if v <= 0:
        raise RobotModelError(f"{f.path}: field '{name}' must be positive, got {v}")
    return v


def _collides(model, g: int) -> bool:
    return bool(model.geom_contype[g] or model.geom_conaffinity[g])


def _footprint(model, data, base: int) -> float:
    """Radius about the base origin (in the floor plane) that covers every collision geom."""
    bpos, brot = data.xpos[base], data.xmat[base].reshape(3, 3)
    out = 0.0
    for g in range(model.ngeom):
        if not _collides(model, g):
            continue
        centre = brot.T @ (data.geom_xpos[g] - bpos)
        rot = brot.T @ data.geom_xmat[g].reshape(3, 3)
        size = model.geom_size[g]
        t = int(model.geom_type[g])
        CYL, CAP, SPH, BOX = (int(mujoco.mjtGeom.mjGEOM_CYLINDER), int(mujoco.mjtGeom.mjGEOM_CAPSULE),
                              int(mujoco.mjtGeom.mjGEOM_SPHERE), int(mujoco.mjtGeom.mjGEOM_BOX))
        if t in (CYL, CAP) and abs(rot[2, 2]) > 1 - 1e-6:
            r = math.hypot(centre[0], centre[1]) + size[0]
        elif t == SPH:
            r = math.hypot(centre[0], centre[1]) + size[0]
        else:
            if t == BOX:
                half = size
            elif t in (CYL, CAP):
                half = np.array([size[0], size[0], size[1] + (size[0] if t == CAP else 0)])
            else:
                half = np.full(3, model.geom_rbound[g])
            corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
            pts = centre + corners @ rot.T
            r = float(np.max(np.hypot(pts[:, 0], pts[:, 1])))
        out = max(out, r)
    return float(out)


class _Checker:
    def __init__(self, model, path: Path, robot: str) -> None:
        self.model, self.path, self.robot = model, path, robot

    def _find(self, kind, name: str, what: str, field_name: str) -> int:
        i = mujoco.mj_name2id(self.model, kind, name)
        if i < 0:
            raise RobotModelError(
                f"robot {self.robot!r}: {what} {name!r} (registration field '{field_name}') is not in {self.path}"
            )
        return i

    def body(self, name: str, field_name: str) -> int:
        return self._find(mujoco.mjtObj.mjOBJ_BODY, name, "body", field_name)

    def geom(self, name: str, field_name: str) -> int:
        return self._find(mujoco.mjtObj.mjOBJ_GEOM, name, "geom", field_name)

    def site(self, name: str, field_name: str, box: bool = False) -> int:
        i = self._find(mujoco.mjtObj.mjOBJ_SITE, name, "site", field_name)
        if box and self.model.site_type[i] != mujoco.mjtGeom.mjGEOM_BOX:
            raise RobotModelError(f"robot {self.robot!r}: site {name!r} in {self.path} must be a box (its size = inner half extents)")
        return i

    def joint(self, name: str, field_name: str, kinds) -> int:
        i = self._find(mujoco.mjtObj.mjOBJ_JOINT, name, "joint", field_name)
        if int(self.model.jnt_type[i]) not in [int(k) for k in kinds]:
            raise RobotModelError(f"robot {self.robot!r}: joint {name!r} in {self.path} has the wrong type for '{field_name}'")
        return i

    def actuator(self, name: str, field_name: str, joint: int) -> int:
        i = self._find(mujoco.mjtObj.mjOBJ_ACTUATOR, name, "actuator", field_name)
        if self.model.actuator_trntype[i] != mujoco.mjtTrn.mjTRN_JOINT or self.model.actuator_trnid[i][0] != joint:
            raise RobotModelError(
                f"robot {self.robot!r}: actuator {name!r} in {self.path} does not drive joint {self.model.joint(joint).name!r}"
            )
        return i


# -- the registry --------------------------------------------------------------------------

_extra: dict[str, RobotSpec] = {}


@cache
def _builtin() -> dict[str, RobotSpec]:
    out: dict[str, RobotSpec] = {}
    for path in sorted(robot_dir().glob("*.toml")):
        spec = load(path)
        if spec.name in out:
            raise RobotModelError(f"{path}: robot name {spec.name!r} is already registered by {out[spec.name].path}")
        out[spec.name] = spec
    return out


def names(kind: str | None = None) -> list[str]:
    """The registered robot names (optionally of one kind)."""
    specs = {**_builtin(), **_extra}
    return sorted(n for n, s in specs.items() if kind is None or s.kind == kind)


def get(name: str, kind: str | None = None) -> RobotSpec:
    """The robot registered as ``name``; with ``kind``, it must be of that kind."""
    specs = {**_builtin(), **_extra}
    if name not in specs:
        close = difflib.get_close_matches(name, list(specs), n=3)
        hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
        raise UnknownRobotError(f"unknown robot {name!r}{hint} (registered: {', '.join(sorted(specs))})")
    spec = specs[name]
    if kind is not None and spec.kind != kind:
        raise RobotError(f"robot {name!r} is a {spec.kind} robot, not a {kind} robot (those: {', '.join(names(kind))})")
    return spec


def register(path: str | Path, replace: bool = False) -> RobotSpec:
    """Register a robot from a registration file outside ``scenes/robots`` (checked like the built-in ones)."""
    spec = load(path)
    if not replace and spec.name in {**_builtin(), **_extra}:
        raise RobotModelError(f"{path}: robot name {spec.name!r} is already registered")
    _extra[spec.name] = spec
    return spec


def unregister(name: str) -> None:
    _extra.pop(name, None)
