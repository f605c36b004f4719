"""Robot handles: a robot inside a compiled MuJoCo scene, seen by the controllers.

A handle resolves the names a robot's registration gives (bodies, joints,
actuators, sites, geoms; prefixed by the scene's attachment name, e.g.
``"turtlebot_0/"``) to ids and addresses once, and offers the few reads and
writes the controllers need.  Handles know MuJoCo only; they are built by
``twin.robots.RobotSpec.bind``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

_FULLY_AWAKE = -(1 + mujoco.mjMINAWAKE)  # MjData.tree_asleep of a moving tree; a still one counts up to sleep at 0


class HandleError(ValueError):
    """A name of a robot's registration is not in the compiled scene."""


def _id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    i = mujoco.mj_name2id(model, kind, name)
    if i < 0:
        raise HandleError(f"no {kind.name[5:].lower()} named {name!r} in the scene")
    return i


def index(addresses) -> slice | np.ndarray:
    """An index for a run of addresses: a slice when they are consecutive (read every tick, a slice
    costs a fraction of fancy indexing), else the array."""
    a = np.asarray(addresses, dtype=int)
    if a.size and np.array_equal(a, np.arange(a[0], a[0] + a.size)):
        return slice(int(a[0]), int(a[0]) + a.size)
    return a


def wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class MobileParams:
    wheel_radius: float
    track: float
    radius: float  # footprint radius about the base origin
    max_speed: float
    max_yaw_rate: float
    max_accel: float


class MobileBase:
    """A differential-drive base on a free joint, with a basket."""

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        *,
        name: str,
        prefix: str,
        base_body: str,
        basket_site: str,
        wheel_joints: tuple[str, str],
        wheel_actuators: tuple[str, str],
        params: MobileParams,
    ) -> None:
        self.model, self.data, self.name, self.prefix = model, data, name, prefix
        self.params = params
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, prefix + base_body) < 0 and prefix:
            base_body = ""  # fused into its attachment frame (compiler fusestatic): the frame is the base
        self.body = _id(model, mujoco.mjtObj.mjOBJ_BODY, prefix + base_body)
        root = self.body
        while model.body_parentid[root] != 0:
            root = model.body_parentid[root]
        self.root = root
        free = [j for j in range(model.njnt) if model.jnt_bodyid[j] == root and model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
        if not free:
            raise HandleError(f"robot {name!r}: its root body has no free joint (attach it with one)")
        self.qadr = int(model.jnt_qposadr[free[0]])
        self.dadr = int(model.jnt_dofadr[free[0]])
        self.tree = int(model.body_treeid[root])
        self.basket = _id(model, mujoco.mjtObj.mjOBJ_SITE, prefix + basket_site)
        self.basket_half = np.array(model.site_size[self.basket][:2], dtype=float)
        self._basket_half = tuple(self.basket_half.tolist())
        self._reach: dict[tuple[float, float], float] = {}  # in_basket_many's reach per (margin, height)
        self.wheels = [_id(model, mujoco.mjtObj.mjOBJ_JOINT, prefix + j) for j in wheel_joints]
        self.actuators = [_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, prefix + a) for a in wheel_actuators]
        self.wheel_limit = float(params.max_speed / params.wheel_radius)
        self.geoms = [g for g in range(model.ngeom) if self._in_tree(model.geom_bodyid[g])]
        self.bodies = [b for b in range(model.nbody) if self._in_tree(b)]
        # read and written every tick: the scene's arrays kept (MjData's buffers never move) and plain numbers
        self._qpos, self._qvel, self._ctrl, self._awake = data.qpos, data.qvel, data.ctrl, data.tree_awake
        self._site_xpos, self._site_xmat = data.site_xpos, data.site_xmat
        self._pose_slice, self._speed_slice = slice(self.qadr, self.qadr + 7), slice(self.dadr, self.dadr + 6)
        self._left, self._right = self.actuators
        self._track, self._wheel_radius = params.track, params.wheel_radius

    def _in_tree(self, body: int) -> bool:
        while body != 0:
            if body == self.root:
                return True
            body = self.model.body_parentid[body]
        return False

    # -- state -----------------------------------------------------------------------

    def pose(self) -> tuple[float, float, float]:
        # plain floats: the controllers call this every tick, where numpy scalars cost more than the maths
        x, y, _, w, qx, qy, qz = self._qpos[self._pose_slice].tolist()
        return x, y, math.atan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))

    def speed(self) -> tuple[float, float]:
        """Forward speed (m/s) and yaw rate (rad/s)."""
        vx, vy, _, _, _, wz = self._qvel[self._speed_slice].tolist()
        _, _, th = self.pose()
        return vx * math.cos(th) + vy * math.sin(th), wz

    def set_pose(self, x: float, y: float, yaw: float) -> None:
        a = self.qadr
        z = float(self.data.qpos[a + 2])
        self.data.qpos[a : a + 7] = [x, y, z, math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
        self.data.qvel[self.dadr : self.dadr + 6] = 0.0

    # -- commands --------------------------------------------------------------------

    def command(self, v: float, w: float) -> None:
        """Drive at forward speed v and yaw rate w (wheel speeds clipped together)."""
        left = (v - w * self._track / 2.0) / self._wheel_radius
        right = (v + w * self._track / 2.0) / self._wheel_radius
        top = max(abs(left), abs(right))
        if top > self.wheel_limit:
            left, right = left * self.wheel_limit / top, right * self.wheel_limit / top
        ctrl = self._ctrl
        ctrl[self._left] = left
        ctrl[self._right] = right
        if (left or right) and not self._awake[self.tree]:
            self._qvel[self.dadr] += 1e-6  # a sleeping robot (it may sleep while still) wakes to move

    def stop(self) -> None:
        """``command(0.0, 0.0)``: both wheels' set points zero, no wake (called every tick of a wait)."""
        ctrl = self._ctrl
        ctrl[self._left] = 0.0
        ctrl[self._right] = 0.0

    # -- the basket ------------------------------------------------------------------

    def basket_frame(self) -> tuple[np.ndarray, np.ndarray]:
        return self.data.site_xpos[self.basket].copy(), self.data.site_xmat[self.basket].reshape(3, 3).copy()

    def basket_xy(self) -> list[float]:
        """Where the basket is on the floor plan (x, y), in plain floats."""
        return self._site_xpos[self.basket, :2].tolist()

    def in_basket_many(self, points, margin: float = 0.0, height: float = 0.15) -> list[bool]:
        """:meth:`in_basket` for each of an (n, 3) array (or list) of world points.

        In plain Python: n is a handful of tools, checked every tick, and small numpy
        operations cost more than the arithmetic.
        """
        px, py, pz = self._site_xpos[self.basket].tolist()
        hx, hy = self._basket_half[0] - margin, self._basket_half[1] - margin
        reach = self._reach.get((margin, height))
        if reach is None:  # no point inside is farther from the site
            reach = self._reach[margin, height] = math.sqrt(hx * hx + hy * hy + max(height, 0.01) ** 2)
        out = []
        r = None
        for x, y, z in points.tolist() if isinstance(points, np.ndarray) else points:
            x, y, z = x - px, y - py, z - pz
            if abs(x) > reach or abs(y) > reach:  # most tools are nowhere near: skip the rotation
                out.append(False)
                continue
            if r is None:
                r = self._site_xmat[self.basket].tolist()  # row-major: local = R^T (p - pos)
            lz = x * r[2] + y * r[5] + z * r[8]
            out.append(abs(x * r[0] + y * r[3] + z * r[6]) <= hx and abs(x * r[1] + y * r[4] + z * r[7]) <= hy
                       and -0.01 <= lz <= height)
        return out

    def in_basket(self, point: np.ndarray, margin: float = 0.0, height: float = 0.15) -> bool:
        """Whether a world point lies over the basket floor (inside its walls, up to ``height``)."""
        px, py, _ = self._site_xpos[self.basket].tolist()
        hx, hy = self._basket_half[0] - margin, self._basket_half[1] - margin
        # no point inside is farther from the site than the box's half diagonal (+ 1 µm for rounding): a point
        # beyond it on either floor axis is out, without the rotation (this runs every tick of a pass)
        reach = math.sqrt(hx * hx + hy * hy + max(height, 0.01) ** 2) + 1e-6
        if abs(float(point[0]) - px) > reach or abs(float(point[1]) - py) > reach:
            return False
        pos, rot = self.basket_frame()
        local = rot.T @ (np.asarray(point, dtype=float) - pos)
        return bool(
            abs(local[0]) <= self.basket_half[0] - margin
            and abs(local[1]) <= self.basket_half[1] - margin
            and -0.01 <= local[2] <= height
        )


@dataclass(frozen=True)
class ArmParams:
    home: tuple[float, ...]
    max_velocity: tuple[float, ...]
    gripper_open: float
    gripper_closed: float
    posture_cost: tuple[float, ...] = ()  # IK posture-task cost per arm joint (empty: 1e-2 each)


class Arm:
    """A position-servoed arm (with torso / base yaw joints) and a two-pad gripper."""

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        *,
        name: str,
        prefix: str,
        base_body: str,
        end_effector: str,
        joints: tuple[str, ...],
        actuators: tuple[str, ...],
        gripper_joints: tuple[str, ...],
        gripper_actuators: tuple[str, ...],
        pads: tuple[str, str],
        clearance_geoms: tuple[str, ...],
        params: ArmParams,
    ) -> None:
        self.model, self.data, self.name, self.prefix = model, data, name, prefix
        self.params = params
        self.base = _id(model, mujoco.mjtObj.mjOBJ_BODY, prefix + base_body)
        self.ee = _id(model, mujoco.mjtObj.mjOBJ_SITE, prefix + end_effector)
        self.joint_names = tuple(joints)
        self.joints = [_id(model, mujoco.mjtObj.mjOBJ_JOINT, prefix + j) for j in joints]
        self.qadr = np.array([model.jnt_qposadr[j] for j in self.joints])
        self.dadr = np.array([model.jnt_dofadr[j] for j in self.joints])
        self.actuators = np.array([_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, prefix + a) for a in actuators])
        self.kp = np.array([model.actuator_gainprm[a][0] for a in self.actuators])
        self.gripper_joint_names = tuple(gripper_joints)
        self.gripper_joints = [_id(model, mujoco.mjtObj.mjOBJ_JOINT, prefix + j) for j in gripper_joints]
        self.gripper_qadr = np.array([model.jnt_qposadr[j] for j in self.gripper_joints])
        self.gripper_actuators = np.array([_id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, prefix + a) for a in gripper_actuators])
        self.pads = [_id(model, mujoco.mjtObj.mjOBJ_GEOM, prefix + p) for p in pads]
        self.clearance_geoms = tuple(clearance_geoms)
        self.ranges = np.array([model.jnt_range[j] if model.jnt_limited[j] else (-np.inf, np.inf) for j in self.joints])
        root = self.base
        while model.body_parentid[root] != 0:
            root = model.body_parentid[root]
        self.root = root
        self.tree = int(model.body_treeid[model.jnt_bodyid[self.joints[0]]])
        self._q_index, self._ctrl_index = index(self.qadr), index(self.actuators)
        self._grip_index = index(self.gripper_actuators)
        self._kp = self.kp.tolist()
        # the scene's arrays, kept: MjData's buffers never move, and each attribute read costs more than the write
        self._ctrl, self._qvel, self._asleep = data.ctrl, data.qvel, data.tree_asleep
        self._wake_dof = int(self.dadr[0])
        self._n_grip = len(self.gripper_actuators)
        joints, grip = self._ctrl_index, self._grip_index
        follows = isinstance(joints, slice) and isinstance(grip, slice) and joints.stop == grip.start
        self._joint_and_grip = slice(joints.start, grip.stop) if follows else None
        self._base_made_of: tuple | None = None  # base_pose's inputs when it was last worked out
        self._geom_body: list[int] | None = None  # model.geom_bodyid as plain ints, for pad_contacts

    def q(self) -> np.ndarray:
        return self.data.qpos[self._q_index].copy()

    def qd(self) -> np.ndarray:
        return self.data.qvel[self.dadr].copy()

    def gripper_q(self) -> np.ndarray:
        return self.data.qpos[self.gripper_qadr].copy()

    def base_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The pose of the frame the arm's joints hang from: the base body's pose with its joints at zero.

        Worked out again only when what it is made of changed (a standing arm's base never moves)."""
        m, d = self.model, self.data
        parent = m.body_parentid[self.base]
        made_of = (d.xpos[parent].tolist(), d.xmat[parent].tolist(), m.body_pos[self.base].tolist(),
                   m.body_quat[self.base].tolist())
        if made_of != self._base_made_of:
            p_rot = d.xmat[parent].reshape(3, 3)
            rel = np.zeros(9)
            mujoco.mju_quat2Mat(rel, m.body_quat[self.base])
            self._base_pose = (d.xpos[parent] + p_rot @ m.body_pos[self.base], p_rot @ rel.reshape(3, 3))
            self._base_made_of = made_of
        pos, rot = self._base_pose
        return pos.copy(), rot.copy()

    def ee_pose(self) -> tuple[np.ndarray, np.ndarray]:
        return self.ee_position(), self.ee_rotation()

    def ee_position(self) -> np.ndarray:
        return self.data.site_xpos[self.ee].copy()

    def ee_rotation(self) -> np.ndarray:
        return self.data.site_xmat[self.ee].reshape(3, 3).copy()

    def command(self, q_des, tau_ff=None) -> None:
        """Servo to q_des; a feed-forward torque is added through the servo's set point.

        In plain floats (a handful of joints, every tick, where numpy's per-call cost is most of the
        work): the same sums, q + tau / kp, element by element."""
        self._set(self._ctrl_index, self._set_points(q_des, tau_ff))

    def _set_points(self, q_des, tau_ff) -> list[float]:
        ctrl = q_des.tolist() if isinstance(q_des, np.ndarray) else list(q_des)  # a new list: the caller's stays
        if tau_ff is None:
            return ctrl
        tau = tau_ff.tolist() if isinstance(tau_ff, np.ndarray) else tau_ff
        return [q + t / k for q, t, k in zip(ctrl, tau, self._kp)]

    def grip(self, opening: float) -> None:
        self._set(self._grip_index, opening)

    def command_and_grip(self, q_des, tau_ff, opening: float) -> None:
        """:meth:`command` then :meth:`grip`, in one write when the gripper's actuators follow the joints'."""
        if self._joint_and_grip is None:
            self.command(q_des, tau_ff)
            self.grip(opening)
            return
        ctrl = self._set_points(q_des, tau_ff)
        n = len(ctrl)
        ctrl += [float(opening)] * self._n_grip
        if self._asleep[self.tree] > _FULLY_AWAKE:  # as _set, once for the joints and once for the gripper
            old = self._ctrl[self._joint_and_grip].tolist()
            self._wake_if_changed(old[:n], ctrl[:n])
            self._wake_if_changed(old[n:], ctrl[n:])
        self._ctrl[self._joint_and_grip] = ctrl

    def _set(self, actuators: slice | np.ndarray, ctrl) -> None:
        """Write set points; an arm that held still (the scene lets it sleep) is kept awake when they change."""
        if self._asleep[self.tree] > _FULLY_AWAKE:  # asleep, or still and counting down to sleep
            old = self._ctrl[actuators].tolist()
            if isinstance(ctrl, np.ndarray):
                new = ctrl.tolist()
            else:
                new = ctrl if isinstance(ctrl, list) else [float(ctrl)] * len(old)
            self._wake_if_changed(old, new)
        self._ctrl[actuators] = ctrl

    def _wake_if_changed(self, old: list[float], new: list[float]) -> None:
        """A set point changed (compared in plain floats: a handful, every tick): wake an asleep arm, and give an
        awake one that was about to sleep its full count again — MuJoCo decides sleep from the velocities, so an
        arm still on the step its set point changes would fall asleep with the new set point and never move."""
        if old == new or not any(abs(a - b) > 1e-9 for a, b in zip(old, new)):
            return
        if self._asleep[self.tree] >= 0:
            self._qvel[self._wake_dof] += 1e-6  # a velocity wakes a sleeping tree and its island
        else:
            self._asleep[self.tree] = _FULLY_AWAKE

    def pad_contacts(self, bodies: set[int]) -> tuple[bool, bool]:
        """Whether each pad touches a geom of one of ``bodies``."""
        d = self.data
        n = d.ncon
        if n == 0:
            return False, False
        if self._geom_body is None:
            self._geom_body = self.model.geom_bodyid.tolist()
        gb = self._geom_body
        touch = {pad: False for pad in self.pads}
        for g1, g2 in zip(d.contact.geom1[:n].tolist(), d.contact.geom2[:n].tolist()):  # plain ints: a few dozen
            if g1 in touch and gb[g2] in bodies:
                touch[g1] = True
            if g2 in touch and gb[g1] in bodies:
                touch[g2] = True
        return touch[self.pads[0]], touch[self.pads[1]]
