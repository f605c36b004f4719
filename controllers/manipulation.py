"""Manipulation: mink IK through grasp waypoints, gripper control, pinocchio gravity feed-forward.

* :class:`Gravity` — pinocchio model built from the robot's own MJCF
  (``pinocchio.buildModelFromMJCF``); ``g(q)`` is the arm's feed-forward,
  added through the position servos' set points (force ranges = efforts).
* :class:`ArmIK` — mink differential IK on the robot's own model placed where
  the robot stands, with the table top as an obstacle: a
  :class:`mink.FrameTask` on the end-effector site, a
  :class:`mink.PostureTask` toward the home posture, and configuration,
  velocity and collision-avoidance limits (daqp).
* :class:`Manipulator` — the controller.  Goals: :class:`Reach` (move the end
  effector to a pose), :class:`Home`, :class:`PickPlace` (pre-grasp, grasp,
  close until both pads touch the tool — then a weld holds it and the fingers
  stand just off it, so the pads make no contacts while it is carried —, lift, carry
  over the place, lower, check the release guard, release, retract, home).  A
  release guard that fails puts the tool back at the fallback place instead
  and ends ``failed``; so does an approach check that turns false while the
  tool is carried to the place or lowered (the robot below drove off), and so
  does a move that cannot be finished with the tool in the hand.  A missed
  grasp ends ``failed``.  An unreachable target ends ``failed`` when the IK
  cannot get the end effector there.

All poses are world poses.  End-effector convention (the robot registry's):
the site's x axis is the approach direction, its y axis the closing direction;
grasps are top-down (x pointing down) with a yaw about the vertical.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from operator import sub

import mujoco
import numpy as np

from controllers.handles import Arm, index, wrap
from controllers.protocol import Controller, Sim, Status

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover - a dependency
    pin = None

from mink.lie import _lie_ops_c as _lie  # mink's native SE(3) operations, which its FrameTask calls
from mink.limits.collision_avoidance_limit import compute_contact_normal_jacobian

# -- rotations -------------------------------------------------------------------------------


def top_down(yaw: float) -> np.ndarray:
    """Rotation of a top-down end effector: x = -z (approach down), y = closing axis at ``yaw + pi/2``."""
    c, s = math.cos(yaw), math.sin(yaw)
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
    return rz @ ry


def ee_yaw(rot: np.ndarray) -> float:
    """The yaw of a (roughly) top-down end effector: angle of its closing axis minus pi/2."""
    y = rot[:, 1]
    return math.atan2(y[1], y[0]) - math.pi / 2


def closest_yaw(options: list[float], current: float) -> float:
    return min(options, key=lambda a: abs(wrap(a - current)))


def _point(p) -> str:
    """A position for a message: (1.008, 3.063, 0.948), not numpy's (np.float64(1.008), ...)."""
    return "(" + ", ".join(f"{float(v):.3f}" for v in p) + ")"


def _norm(v: np.ndarray) -> float:
    """The length of a vector: np.linalg.norm's own sum (sqrt of v . v), without its per-call dispatch."""
    return math.sqrt(v.dot(v))


def _rot_error(a: np.ndarray, b: np.ndarray) -> float:
    c = ((a.T @ b).trace() - 1.0) / 2.0  # the method np.trace calls, without its wrapper
    return float(math.acos(max(-1.0, min(1.0, c))))


def _quat(rot: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, rot.reshape(-1))
    return q


class _Slerp:
    """Spherical interpolation from quaternion q0 to q1 (the shorter way), its angle worked out once per segment."""

    def __init__(self, q0: np.ndarray, q1: np.ndarray) -> None:
        d = float(np.dot(q0, q1))
        if d < 0:
            q1, d = -q1, -d
        self.q0, self.q1 = q0, q1
        self.dq = q1 - q0
        self.linear = d > 0.9995
        self.th = 0.0 if self.linear else math.acos(d)
        self.sin_th = 0.0 if self.linear else math.sin(self.th)
        self._pairs = list(zip(q0.tolist(), q1.tolist()))

    def __call__(self, t: float) -> np.ndarray | list[float]:
        if self.linear:
            q = self.q0 + t * self.dq
            return q / _norm(q)
        th = self.th
        a, b = math.sin((1 - t) * th), math.sin(t * th)
        return [(a * x + b * y) / self.sin_th for x, y in self._pairs]  # (a q0 + b q1) / sin(th), element by element


def _mat(q: np.ndarray) -> np.ndarray:
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, q)
    return m.reshape(3, 3)


# -- gravity compensation ----------------------------------------------------------------------


class Gravity:
    """Generalized gravity of the arm joints, from pinocchio on the robot's own MJCF."""

    def __init__(self, arm: Arm, mjcf_path) -> None:
        if pin is None:  # pragma: no cover
            raise ImportError("pinocchio (package 'pin') is required for the arm's feed-forward")
        self.model = pin.buildModelFromMJCF(str(mjcf_path))
        self.data = self.model.createData()
        m = arm.model
        names = [self.model.names[i] for i in range(1, self.model.njoints)]
        for n in names:
            if self.model.joints[self.model.getJointId(n)].nq != 1:
                raise ValueError(f"pinocchio model of {mjcf_path}: joint {n!r} is not a 1-DoF joint")
        self.qadr = np.array([m.joint(arm.prefix + n).qposadr[0] for n in names])
        self._q_index = index(self.qadr)
        order = {n: k for k, n in enumerate(names)}
        self.arm_index = np.array([order[j] for j in arm.joint_names])
        self._arm_rows = index(self.arm_index)
        self.arm = arm
        self._qpos = arm.data.qpos
        self._last_q: list[float] | None = None
        self._last_g: list[float] = []

    def q(self) -> np.ndarray:
        return self._qpos[self._q_index].copy()

    def forget(self) -> None:
        """Drop the cached posture (after a reset), so the same state always gives the same torques."""
        self._last_q = None

    def __call__(self, q: np.ndarray | None = None) -> np.ndarray:
        if q is not None:
            return pin.computeGeneralizedGravity(self.model, self.data, q)[self.arm_index].copy()
        return np.array(self.feed_forward())

    def feed_forward(self) -> list[float]:
        """The arm joints' gravity torques now, as plain floats (the servo adds them every tick).

        They change little between control ticks: recomputed when a joint moved by more than 2e-3."""
        q = self._qpos[self._q_index]
        now = q.tolist()
        last = self._last_q
        if last is None or max(map(abs, map(sub, now, last))) > 2e-3:
            self._last_q = now
            self._last_g = pin.computeGeneralizedGravity(self.model, self.data, q)[self._arm_rows].tolist()
        return self._last_g

    def forward_kinematics(self, q: np.ndarray | None = None, frame: str = "grip") -> tuple[np.ndarray, np.ndarray]:
        """Pose of a frame (in the robot's own base frame) by pinocchio."""
        q = self.q() if q is None else q
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        f = self.data.oMf[self.model.getFrameId(frame)]
        return f.translation.copy(), f.rotation.copy()


_gravity_cache: dict[tuple[int, str], Gravity] = {}


def gravity_for(arm: Arm, mjcf_path) -> Gravity:
    key = (id(arm), str(mjcf_path))
    if key not in _gravity_cache:
        _gravity_cache[key] = Gravity(arm, mjcf_path)
    return _gravity_cache[key]


def gravity_hold(sim: Sim, arm: Arm, mjcf_path) -> Callable[[], None]:
    """A callable that holds the arm at its home posture with gravity feed-forward."""
    grav = gravity_for(arm, mjcf_path)
    home = np.array(arm.params.home)

    def hold() -> None:
        arm.command(home, grav.feed_forward())

    return hold


# -- IK --------------------------------------------------------------------------------------------


class ArmIK:
    """mink differential IK on the robot alone, placed at its base pose, with box obstacles."""

    def __init__(
        self,
        arm: Arm,
        mjcf_path,
        obstacles: list[tuple[np.ndarray, np.ndarray]] = (),
        posture_cost: float | np.ndarray | None = None,
        collision_distance: float = 0.02,
    ) -> None:
        import daqp
        import mink
        from dm_control import mjcf

        self.mink, self._daqp = mink, daqp
        self.arm = arm
        if posture_cost is None:
            posture_cost = np.array(arm.params.posture_cost) if arm.params.posture_cost else 1e-2
        root = mjcf.RootElement(model="ik")
        robot = mjcf.from_path(str(mjcf_path))
        prefix = arm.prefix.rstrip("/")
        robot.model = prefix or "robot"
        base_pos, base_rot = arm.base_pose()
        frame = root.attach(robot)
        frame.pos = base_pos
        frame.quat = _quat(base_rot)
        obstacle_names = []
        for k, (pos, half) in enumerate(obstacles):
            name = f"obstacle_{k}"
            root.worldbody.add("geom", name=name, type="box", pos=pos, size=half, contype=1, conaffinity=3)
            obstacle_names.append(name)
        self.model = mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())
        self.prefix = (robot.model + "/") if robot.model else ""
        self.config = mink.Configuration(self.model)
        m = self.model
        self.qadr = np.array([m.joint(self.prefix + j).qposadr[0] for j in arm.joint_names])
        self.dadr = np.array([m.joint(self.prefix + j).dofadr[0] for j in arm.joint_names])
        gq = [m.joint(self.prefix + j).qposadr[0] for j in arm.gripper_joint_names]
        self.site = self.prefix + arm.model.site(arm.ee).name[len(arm.prefix):]
        self.frame_task = mink.FrameTask(self.site, "site", position_cost=1.0, orientation_cost=0.5, lm_damping=1e-3)
        cost = np.full(m.nv, 1e-2)
        cost[self.dadr] = posture_cost
        cost[[m.joint(self.prefix + j).dofadr[0] for j in arm.gripper_joint_names]] = 1.0
        self.posture = mink.PostureTask(m, cost=cost)
        q0 = self.model.qpos0.copy()
        q0[self.qadr] = arm.params.home
        q0[gq] = arm.params.gripper_open
        self.q_home = q0
        self.posture.set_target(q0)
        vel = {j_prefixed: v for j_prefixed, v in zip([self.prefix + j for j in arm.joint_names], arm.params.max_velocity)}
        self.limits = [mink.ConfigurationLimit(m), mink.VelocityLimit(m, vel)]
        self.collision_limit = None
        self.obstacle_top = max((float(pos[2] + half[2]) for pos, half in obstacles), default=-np.inf)
        if obstacle_names and arm.clearance_geoms:
            pairs = [([self.prefix + g for g in arm.clearance_geoms], obstacle_names)]
            self.collision_limit = mink.CollisionAvoidanceLimit(
                m, pairs, minimum_distance_from_collisions=0.01, collision_detection_distance=collision_distance)
        self.collision_zone = 0.3  # m above the obstacles' top: below it the collision limit is active
        self._site_id = m.site(self.site).id
        self._data = self.config.data
        self.targets_set = 0  # counts set_target calls: a caller may tell that the target is still the one it set
        self._q_index = index(self.qadr)
        self._qp_parts(m)
        self.config.update(q0)

    def _qp_parts(self, m: mujoco.MjModel) -> None:
        """The parts of :func:`mink.solve_ik`'s QP that do not change between steps, kept once.

        The posture Jacobian, the configuration and velocity limits' rows and the solver's bound
        vectors are constants; mink rebuilds them (and checks the limits, only to log) every step,
        which costs more than the solve."""
        for j in range(m.njnt):
            if int(m.jnt_type[j]) not in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
                raise ValueError(f"ArmIK: joint {m.joint(j).name!r} of the IK model is not a hinge or slide joint "
                                 "(the IK's QP assumes one coordinate per degree of freedom)")
        config_limit, velocity_limit = self.limits
        posture = self.posture
        frame_rows = self._frame_n = 6
        self._W = np.vstack([np.zeros((frame_rows, m.nv)), posture.cost[:, None] * np.eye(m.nv)])  # frame rows per step
        self._e = np.empty(frame_rows + m.nv)
        self._limit_index = config_limit.indices
        self._limit_rows = np.vstack([config_limit.projection_matrix, -config_limit.projection_matrix,
                                      velocity_limit.projection_matrix, -velocity_limit.projection_matrix])
        self._limit_h = np.empty(len(self._limit_rows))
        self._n_config = len(config_limit.indices)
        self._velocity_rows: dict[float, np.ndarray] = {}
        self._velocity_dt: float | None = None  # the step length the velocity rows of _limit_h were written for
        self._limited = index(self._limit_index)
        self._upper = config_limit.upper[self._limit_index]
        self._lower = config_limit.lower[self._limit_index]
        self._jac = np.empty((frame_rows, m.nv))  # the site Jacobian, rewritten whole by mj_jacSite
        self._jacp, self._jacr = self._jac[:3], self._jac[3:]
        # every step's intermediate results, written into kept arrays (the same operations, no allocations)
        self._jac_world, self._jac_task = np.empty((frame_rows, m.nv)), np.empty((frame_rows, m.nv))
        self._neg_jlog, self._err = np.empty((frame_rows, frame_rows)), np.empty(frame_rows)
        self._e_posture, self._dq = self._e[frame_rows:], np.empty(m.nv)
        self._W_frame, self._e_frame = self._W[:frame_rows], self._e[:frame_rows]
        self._site_xmat, self._site_xpos = self._data.site_xmat[self._site_id], self._data.site_xpos[self._site_id]
        self._H, self._c = np.empty((m.nv, m.nv)), np.empty(m.nv)
        self._H_diag = self._H.ravel()[:: m.nv + 1]  # a view on the diagonal
        k = self._n_config
        self._h_upper, self._h_lower = self._limit_h[:k], self._limit_h[k : 2 * k]
        self._target_rot = np.empty(9)
        self._ee_before = np.zeros(12)  # the end effector's position and rotation before the last step
        self._solver_bounds: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._collision_G: np.ndarray | None = None  # the limits' and the collision limit's rows, built at first use

    def _with_collision_rows(self, h_limits: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """The limits' rows followed by :class:`mink.CollisionAvoidanceLimit`'s (one per geom pair: zero, with an
        infinite bound, when the pair is farther apart than the detection distance), computed as mink does but
        into kept arrays.  With no pair that near, the limits' rows alone: rows with an infinite bound are never
        active in daqp, so the solution is the same (the state hashes tell)."""
        cl, m, d = self.collision_limit, self.model, self.config.data
        if self._collision_G is None:
            n = len(self._limit_rows)
            self._collision_G = np.zeros((n + cl.max_num_contacts, m.nv))
            self._collision_G[:n] = self._limit_rows
            self._collision_h = np.empty(n + cl.max_num_contacts)
            self._collision_scratch = (np.empty(6), np.empty(3), np.empty((3, m.nv)), np.empty((3, m.nv)))
            self._pair_boxes = [self._pair_box(g1, g2, cl.collision_detection_distance) for g1, g2 in cl.geom_id_pairs]
        fromto, normal, jac1, jac2 = self._collision_scratch
        distmax, min_dist = cl.collision_detection_distance, cl.minimum_distance_from_collisions
        xpos = d.geom_xpos
        near = []  # (pair index, bound, row) of the pairs within the detection distance
        for k, ((g1, g2), box) in enumerate(zip(cl.geom_id_pairs, self._pair_boxes)):
            if box is not None:  # the geom's bounding sphere is far from the box: MuJoCo would return distmax
                g, (cx, cy, cz), (hx, hy, hz), reach2 = box
                x, y, z = xpos[g].tolist()
                dx, dy, dz = max(abs(x - cx) - hx, 0.0), max(abs(y - cy) - hy, 0.0), max(abs(z - cz) - hz, 0.0)
                if dx * dx + dy * dy + dz * dz > reach2:
                    continue
            dist = mujoco.mj_geomDistance(m, d, g1, g2, distmax, fromto)
            if abs(dist - distmax) < 1e-12:
                continue
            row = compute_contact_normal_jacobian(m, d, g1, g2, fromto, normal, jac1, jac2)
            bound = (cl.gain * (dist - min_dist) / dt) + cl.bound_relaxation if dist > min_dist else cl.bound_relaxation
            near.append((k, bound, (-1.0 if dist >= 0 else 1.0) * row))
        if not near:
            return self._limit_rows, h_limits
        n = len(self._limit_rows)
        G, h = self._collision_G, self._collision_h
        rows, bounds = G[n:], h[n:]
        h[:n] = h_limits
        rows[:] = 0.0
        bounds[:] = np.inf
        for k, bound, row in near:
            bounds[k] = bound
            rows[k] = row
        return G, h

    def _pair_box(self, g1: int, g2: int, distmax: float) -> tuple | None:
        """For a pair of a geom and an obstacle box fixed in the world, axis-aligned: (the geom, the box's centre and
        half sizes, the squared distance from the box beyond which the geom's bounding sphere stays farther than
        ``distmax`` from it, with 1 cm to spare); else None (the pair is always measured)."""
        m = self.model
        for box, other in ((g1, g2), (g2, g1)):
            if (m.geom_bodyid[box] == 0 and m.geom_type[box] == mujoco.mjtGeom.mjGEOM_BOX
                    and np.array_equal(m.geom_quat[box], [1.0, 0.0, 0.0, 0.0])):
                reach = float(m.geom_rbound[other]) + distmax + 0.01
                return other, tuple(m.geom_pos[box].tolist()), tuple(m.geom_size[box].tolist()), reach * reach
        return None

    def _velocity_h(self, dt: float) -> np.ndarray:
        """The velocity limit's right-hand side for steps of dt (both signs)."""
        h = self._velocity_rows.get(dt)
        if h is None:
            h = self._velocity_rows[dt] = np.tile(dt * self.limits[1].limit, 2)
        return h

    def _bounds(self, rows: int) -> tuple[np.ndarray, np.ndarray]:
        """daqp's lower bounds and constraint kinds for ``rows`` one-sided inequalities (as qpsolvers passes them)."""
        b = self._solver_bounds.get(rows)
        if b is None:
            b = self._solver_bounds[rows] = (np.full(rows, -1e30), np.zeros(rows, dtype=np.intc))
        return b

    def reset(self, q_arm: np.ndarray) -> None:
        q = self.q_home.copy()
        q[self.qadr] = q_arm
        self.config.update(q)

    @property
    def q(self) -> np.ndarray:
        return self._data.qpos[self._q_index].copy()

    def ee(self) -> tuple[np.ndarray, np.ndarray]:
        T = self.config.get_transform_frame_to_world(self.site, "site")
        return T.translation().copy(), T.rotation().as_matrix().copy()

    def set_target(self, pos: np.ndarray, rot: np.ndarray) -> None:
        target = self.frame_task.transform_target_to_world
        if target is None or target is not getattr(self, "_target", None):  # ours is rewritten in place
            target = self._target = self.frame_task.transform_target_to_world = self.mink.SE3(wxyz_xyz=np.empty(7))
        wxyz_xyz = target.wxyz_xyz
        mujoco.mju_mat2Quat(wxyz_xyz[:4], np.ascontiguousarray(rot, dtype=float).reshape(-1))  # as mink.SO3.from_matrix
        wxyz_xyz[4:] = pos
        self.targets_set += 1

    def holds_target(self, count: int) -> bool:
        """Whether the target is still the one set by the ``count``-th :meth:`set_target` call."""
        return count == self.targets_set and self.frame_task.transform_target_to_world is self._target

    def settled(self, position: float, rotation: float) -> bool:
        """Whether the last :meth:`step` moved the end effector by less than ``position`` (m) and ``rotation``
        (rad): toward an unchanged target, the steps after it only turn the joints toward the home posture."""
        before, now = self._ee_before, self._site_xpos
        x, y, z = (now - before[:3]).tolist()
        if x * x + y * y + z * z > position * position:
            return False
        # the angle between the two rotations from the trace of their product: (trace - 1) / 2 = cos(angle)
        return (float(self._site_xmat.dot(before[3:])) - 1.0) / 2.0 >= math.cos(rotation)

    def set_target_quat(self, pos, quat: np.ndarray) -> None:
        """:meth:`set_target` with the rotation given as a quaternion: the same target as ``set_target(pos,
        _mat(quat))`` (the quaternion goes through its matrix, as there), into kept arrays."""
        rot = self._target_rot
        mujoco.mju_quat2Mat(rot, quat)
        self.set_target(pos, rot)

    def step(self, dt: float) -> np.ndarray:
        """One IK step of length dt toward the current target; returns the new arm joint positions."""
        collision = False
        if self.collision_limit is not None:
            target_z = self.frame_task.transform_target_to_world.wxyz_xyz.item(6)
            ee_z = self._data.site_xpos.item(self._site_id, 2)
            collision = min(ee_z, target_z) < self.obstacle_top + self.collision_zone  # far above the table no pair is close
        v = self._solve(dt, collision)
        m, d = self.model, self._data
        self._ee_before[:3], self._ee_before[3:] = self._site_xpos, self._site_xmat
        mujoco.mj_integratePos(m, d.qpos, v, dt)  # mink's Configuration.integrate_inplace, call for call
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        if m.neq > 0:
            mujoco.mj_makeConstraint(m, d)
        return d.qpos[self._q_index].copy()

    def _frame_rows(self) -> float:
        """:meth:`mink.FrameTask.compute_qp_residual` for the end-effector site, its weighted Jacobian and error
        written into the QP's first rows (``_W``, ``_e``); returns its damping term.  The same native calls in
        the same order, without its per-call frame-name lookups."""
        task = self.frame_task
        target = task.transform_target_to_world
        if target is None:
            raise self.mink.exceptions.TargetNotSet(type(task).__name__)
        m, d, site = self.model, self._data, self._site_id
        xmat = self._site_xmat
        frame = _lie.xmat_xpos_to_wxyz_xyz(xmat, self._site_xpos)
        mujoco.mj_jacSite(m, d, self._jacp, self._jacr, site)
        jac = np.matmul(_lie.se3_rotation_adjoint_from_xmat(xmat), self._jac, out=self._jac_world)
        target = target.wxyz_xyz
        error = _lie.se3_rminus(target, frame)
        jlog = np.negative(_lie.se3_jlog(_lie.se3_inverse_multiply(target, frame)), out=self._neg_jlog)
        jacobian = np.matmul(jlog, jac, out=self._jac_task)
        weighted_error = np.multiply(task.cost, np.multiply(-task.gain, error, out=self._err), out=self._e_frame)
        np.multiply(task.cost[:, None], jacobian, out=self._W_frame)
        return task.lm_damping * float(weighted_error @ weighted_error)

    def _solve(self, dt: float, collision: bool) -> np.ndarray:
        """The velocity :func:`mink.solve_ik` returns for the frame and posture tasks, the configuration and
        velocity limits (and the collision limit if ``collision``), daqp, damping 1e-3 — the same QP, bit for
        bit, with its constant parts kept (:meth:`_qp_parts`)."""
        posture = self.posture
        q = self._data.qpos
        mu_frame = self._frame_rows()
        W, e, e_posture, dq = self._W, self._e, self._e_posture, self._dq
        np.multiply(posture.cost, np.multiply(-posture.gain, np.subtract(q, posture.target_q, out=dq), out=dq),
                    out=e_posture)
        mu = 0.0 + mu_frame + posture.lm_damping * float(e_posture @ e_posture)
        H = np.matmul(W.T, W, out=self._H)
        c = np.negative(np.matmul(e, W, out=self._c), out=self._c)
        self._H_diag += 1e-3 + mu
        gain = self.limits[0].gain
        k, h = self._n_config, self._limit_h
        q_limited = q[self._limited]
        np.multiply(gain, np.subtract(self._upper, q_limited, out=self._h_upper), out=self._h_upper)
        np.multiply(gain, np.subtract(q_limited, self._lower, out=self._h_lower), out=self._h_lower)
        if dt != self._velocity_dt:
            h[2 * k :] = self._velocity_h(dt)
            self._velocity_dt = dt
        G = self._limit_rows
        if collision:
            G, h = self._with_collision_rows(h, dt)
        lower, sense = self._bounds(len(h))
        x, _, exitflag, _ = self._daqp.solve(H, c, G, h, lower, sense)
        if exitflag <= 0:
            raise self.mink.NoSolutionFound("daqp")
        return x / dt

    def solve(self, pos, rot, iterations: int = 60, dt: float = 0.1, tol: float = 2e-3) -> tuple[np.ndarray, bool]:
        """Iterate to a target from the current IK configuration (keeps it); whether it converged."""
        self.set_target(pos, rot)
        for _ in range(iterations):
            self.step(dt)
            p, r = self.ee()
            if np.linalg.norm(p - pos) < tol and _rot_error(r, rot) < 0.03:
                return self.q, True
        return self.q, False


# -- goals -----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Reach:
    """Move the end effector to a world pose (position, rotation) and stay."""

    position: tuple[float, float, float]
    rotation: np.ndarray | None = None  # default: top-down with yaw 0
    tolerance: float = 0.01


@dataclass(frozen=True)
class Home:
    """Return to the home posture."""


@dataclass(frozen=True)
class Place:
    """Where the tool goes: its frame's (x, y) on a surface at height ``z``; the end-effector yaw chooser."""

    x: float
    y: float
    z: float
    yaw: Callable[[float], object] | float | None = None  # EE yaw, or f(relative tool yaw) -> EE yaw(s) to choose from
    tolerance: float = 0.006  # m, how close the end effector must get (a basket needs less than a slot)


@dataclass(frozen=True)
class PickPlace:
    """Pick ``tool`` (a ToolInfo-like: body, bodies, grasp_site, height) and place it."""

    tool: object
    place: Place | Callable[[], Place]
    release_ok: Callable[[], bool] | None = None
    fallback: Place | None = None  # where to put the tool back when the guard says no
    # is there anything to place into?  Checked before carrying, then on every step until the release
    approach_ok: Callable[[], bool] | None = None
    carry_height: float = 1.1
    home_after: bool = False  # return to the home posture at the end (else stay above the place)
    speed: float = 1.0  # scale of the Cartesian speeds for this goal's moves


# -- the controller -------------------------------------------------------------------------------


class Manipulator(Controller):
    """mink IK + servo + gravity feed-forward + gripper, through waypoints."""

    linear_speed = 0.5  # m/s along a Cartesian segment
    angular_speed = 1.5  # rad/s
    min_segment = 0.3  # s
    settle = 1.0  # s allowed after a segment's nominal end
    settle_more = 2.0  # s more while the IK and the arm still close in on the segment's end (see _closing_in)
    closing_step = 0.005  # m
    tolerance = 0.006  # m, end-effector position at a waypoint
    approach = 0.08  # m above grasp and place poses
    retract = 0.15  # m up after a release
    guard_patience = 0.5  # s a refusing release guard is asked again before the tool is put back
    ik_period = 0.16  # s between IK steps (a whole number of control ticks; set points ramp in between)
    pad_clearance = 0.002  # m each finger stands off a tool the weld holds (no squeeze, no pad contacts)
    ik_settled_position = 0.0005  # m: settling on a segment's end pose, the IK stops after a step that moved the
    ik_settled_rotation = 0.005  # rad: end effector by less than these

    def __init__(
        self,
        sim: Sim,
        arm: Arm,
        mjcf_path,
        obstacles: list[tuple[np.ndarray, np.ndarray]] = (),
        welds: dict[int, int] | None = None,
        reach: float | None = None,
        ik: ArmIK | None = None,
    ) -> None:
        super().__init__(sim)
        self.arm = arm
        self.ik_every = max(1, round(self.ik_period / sim.control_dt))
        self.gravity = gravity_for(arm, mjcf_path)
        # the IK model is reset at every start: one built for this arm and obstacles may be reused (it is slow to build)
        self.ik = ik or ArmIK(arm, mjcf_path, obstacles)
        self.welds = dict(welds or {})  # tool body -> weld equality id
        self.weld_body = int(arm.model.site_bodyid[arm.ee])
        self.reach = reach
        # the servo's set point and the IK's latest output, in plain floats (the servo ramps them every tick)
        self.q_des = [float(v) for v in arm.params.home]
        self.q_next = list(self.q_des)
        self.grip_cmd = arm.params.gripper_open
        self.held: object | None = None
        self._weld: int | None = None
        self.log: list[str] = []
        self.ik_steps = 0
        # the gravity feed-forward the servo adds, refreshed at the IK's rate (the set point's ramp is no finer)
        self._feed_forward: list[float] | None = None
        self._feed_forward_age = 0
        # each phase kind's step, by the name the waypoints carry ("move" -> _phase_move), looked up once
        self._phase_steps = {name[len("_phase_"):]: getattr(self, name) for name in dir(self) if name.startswith("_phase_")}

    # -- life cycle ---------------------------------------------------------------------------

    def _start(self, goal) -> Status | None:
        self.phases: list[tuple] = []
        self.outcome = Status.SUCCEEDED
        self.q_des = self.arm.q().tolist()
        self.q_next = list(self.q_des)
        self._feed_forward = None  # refreshed on the first tick, then on the ticks after each IK step
        self.ik.reset(self.q_des)
        pos, rot = self.arm.ee_pose()
        self.ref = (pos, _quat(rot))
        self.segment = None
        self.log = []
        self.speed = goal.speed if isinstance(goal, PickPlace) else 1.0
        self.watching = False  # approach_ok is watched from the carry to the place until the release
        self.putting_back = False
        if isinstance(goal, Home):
            self.phases = [("home",)]
        elif isinstance(goal, Reach):
            rot = goal.rotation if goal.rotation is not None else top_down(0.0)
            if not self._reachable(np.asarray(goal.position)):
                return self.fail(f"target {tuple(round(v, 3) for v in goal.position)} is out of the arm's reach")
            self.phases = [("move", np.asarray(goal.position, float), rot, goal.tolerance, "reach")]
        elif isinstance(goal, PickPlace):
            self.goal = goal
            self.phases = [("pick",)]
        else:
            raise TypeError(f"unknown manipulation goal {goal!r}")
        return None

    def _step(self) -> Status:
        self._servo()
        if self.watching and not self.goal.approach_ok():
            self._put_back("nothing to release into any more")
        while self.phases:
            phase = self.phases[0]
            result = self._phase_steps[phase[0]](*phase[1:])
            if result is None:  # still running
                return Status.RUNNING
            self.phases.pop(0)
            if isinstance(result, Status):  # the phase ended the controller
                return result
        return self.outcome

    def _stop(self) -> None:
        if self.status is not Status.SUCCEEDED and self.held is not None:
            # cut short (timed out, cancelled) with a tool in the hand: let go rather than carry it into the next task
            self.log.append(f"stopped holding {getattr(self.held, 'name', self.held)}: released it where it is")
            self._detach()
            self.held = None
            self.grip_cmd = self.arm.params.gripper_open
        self._servo(hold=True)

    def _hold(self) -> None:
        self._servo(hold=True)

    def hold(self) -> None:
        """Keep the arm where it is (set point and gripper), with gravity feed-forward."""
        self._servo(hold=True)

    def sync(self) -> None:
        """Take the arm's measured posture as the set point (e.g. after a reset)."""
        self.q_des = self.arm.q().tolist()
        self.q_next = list(self.q_des)
        self.grip_cmd = float(self.arm.data.ctrl[self.arm.gripper_actuators[0]])
        self._feed_forward = None

    # -- servo -------------------------------------------------------------------------------

    def _servo(self, hold: bool = False) -> None:
        """Ramp the set point toward the IK's latest output and add gravity feed-forward.

        The feed-forward is worked out every ``ik_every`` calls, as often as the IK steps: between IK steps the
        arm follows one straight ramp, along which g(q) changes by a fraction of the servos' error."""
        if not hold:
            left = self.ik_every - (self.ticks - 1) % self.ik_every  # ticks to the next IK step
            self.q_des = [a + (b - a) / left for a, b in zip(self.q_des, self.q_next)]
        if self._feed_forward is None or self._feed_forward_age >= self.ik_every:
            self._feed_forward = self.gravity.feed_forward()
            self._feed_forward_age = 0
        self._feed_forward_age += 1
        self.arm.command_and_grip(self.q_des, self._feed_forward, self.grip_cmd)

    # -- phases --------------------------------------------------------------------------------

    def _begin_segment(self, pos: np.ndarray, rot: np.ndarray, speed_scale: float = 1.0) -> None:
        p0, q0 = self.ref
        q1 = _quat(rot)
        pos = np.asarray(pos, float)
        base, _ = self.arm.base_pose()
        c0, c1 = self._cyl(p0, base), self._cyl(pos, base)
        arc = abs(wrap(c1[1] - c0[1])) * max(c0[0], c1[0])
        dist = max(float(np.linalg.norm(pos - p0)), math.hypot(arc, c1[0] - c0[0], c1[2] - c0[2]))
        ang = _rot_error(_mat(q0), rot)
        duration = max(self.min_segment, dist / (self.linear_speed * speed_scale * self.speed),
                       ang / (self.angular_speed * self.speed))
        # the reference's fixed parts in plain floats: it is worked out on every IK tick
        dc = (float(c1[0] - c0[0]), float(wrap(c1[1] - c0[1])), float(c1[2] - c0[2]))
        self.segment = {"p0": p0, "q0": q0, "p1": pos, "q1": q1, "r1": _mat(q1), "slerp": _Slerp(q0, q1), "T": duration,
                        "t": 0.0, "c0": tuple(c0.tolist()), "dc": dc, "base": (float(base[0]), float(base[1])),
                        "p0_dp": list(zip(p0.tolist(), (pos - p0).tolist())), "polar": arc > 0.05}

    @staticmethod
    def _cyl(p: np.ndarray, base: np.ndarray) -> np.ndarray:
        """(radius, azimuth, height) of a point about the arm's vertical base axis."""
        d = p - base
        return np.array([math.hypot(d[0], d[1]), math.atan2(d[1], d[0]), p[2]])

    def _reference(self, seg: dict, s: float) -> list[float]:
        """The end-effector reference at progress s: around the base (polar) for sweeps, else straight."""
        if not seg["polar"]:
            return [a + s * b for a, b in seg["p0_dp"]]  # p0 + s (p1 - p0), element by element
        (r0, phi0, z0), (dr, dphi, dz), (bx, by) = seg["c0"], seg["dc"], seg["base"]
        r = r0 + s * dr
        phi = phi0 + s * dphi
        return [bx + r * math.cos(phi), by + r * math.sin(phi), z0 + s * dz]

    def _phase_move(self, pos, rot, tol, what, speed_scale: float = 1.0):
        if self.segment is None:
            if not self._reachable(pos):
                return self._abort(f"{what}: target {_point(pos)} is out of the arm's reach")
            self._begin_segment(pos, rot, speed_scale)
        seg = self.segment
        dt = self.sim.control_dt
        seg["t"] += dt
        if self.ticks % self.ik_every == 0:  # an IK tick
            t = min(1.0, (seg["t"] + dt * self.ik_every) / seg["T"])
            # past the segment's end the reference is its end pose: set once (most IK ticks settle there)
            settling = t == 1.0 and self.ik.holds_target(seg.get("end_target", -1))
            if not settling:
                s = 10 * t**3 - 15 * t**4 + 6 * t**5
                self.ik.set_target_quat(self._reference(seg, s), seg["slerp"](s))
                if t == 1.0:
                    seg["end_target"] = self.ik.targets_set
            # settling, the IK stops once a step hardly moved its end effector: the steps after it would only turn
            # the joints toward the home posture (the posture task) while the hand stays (benchmarks/RESULTS.md,
            # "Controllers' cost per tick, second pass")
            if not (settling and self.ik.settled(self.ik_settled_position, self.ik_settled_rotation)):
                self.q_next = self.ik.step(dt * self.ik_every).tolist()
                self.ik_steps += 1
        if seg["t"] < seg["T"]:
            return None
        p_ee = self.arm.ee_position()
        err = _norm(p_ee - seg["p1"])
        prev = seg.get("prev_ee", p_ee)
        seg["prev_ee"] = p_ee
        # arrived: at the waypoint, turned, and still (checked in this order: each only when the last holds)
        if (err < tol and (tol >= 0.02 or _norm(p_ee - prev) / self.sim.control_dt < 0.03)
                and _rot_error(self.arm.ee_rotation(), seg["r1"]) < 0.05):
            self.ref = (seg["p1"], seg["q1"])
            self.segment = None
            return True
        if seg["t"] > seg["T"] + self.settle:
            p_ik, _ = self.ik.ee()
            ik_err = float(np.linalg.norm(p_ik - seg["p1"]))
            if (ik_err > tol or err > 3 * tol) and self._closing_in(seg, max(ik_err, err)):
                return None
            r_ee = self.arm.ee_rotation()
            self.segment = None
            self.ref = (p_ee, _quat(r_ee))
            if ik_err > tol:
                return self._abort(f"{what}: the IK cannot reach {_point(seg['p1'])} (IK error {ik_err * 1000:.0f} mm)")
            if err > 3 * tol:
                return self._abort(f"{what}: the arm did not get to {_point(seg['p1'])} "
                                   f"(error {err * 1000:.0f} mm)")
            return True  # close enough after settling
        return None

    def _closing_in(self, seg: dict, error: float) -> bool:
        """Whether a segment whose settling time is up still gets time: the IK and the arm close in on its end.

        A long sweep can outrun slow joints (the Fetch's base yaw turns at 0.6 rad/s; a sweep past the
        shoulder's limit turns the wrist a whole turn): the IK, then the arm, lag the reference and are
        still getting nearer when the settling time ends.  The segment goes on while ``error`` (the larger
        of the two) falls by ``closing_step`` every two IK ticks, for at most ``settle_more``."""
        last_t, last_err = seg.setdefault("closing", (seg["t"], error))
        if error < last_err - self.closing_step:
            seg["closing"] = (seg["t"], error)
            last_t = seg["t"]
        return (seg["t"] - last_t <= 2 * self.ik_every * self.sim.control_dt
                and seg["t"] <= seg["T"] + self.settle + self.settle_more)

    def _phase_home(self):
        if self.segment is None:
            self.segment = {"q0": np.array(self.q_des), "q1": np.array(self.arm.params.home, float), "t": 0.0}
            dq = np.abs(self.segment["q1"] - self.segment["q0"])
            self.segment["T"] = max(self.min_segment, float(np.max(dq / np.array(self.arm.params.max_velocity))) * 1.6)
        seg = self.segment
        seg["t"] += self.sim.control_dt
        t = min(1.0, seg["t"] / seg["T"])
        s = 10 * t**3 - 15 * t**4 + 6 * t**5
        self.q_next = (seg["q0"] + s * (seg["q1"] - seg["q0"])).tolist()
        self.q_des = list(self.q_next)
        if seg["t"] >= seg["T"]:
            self.segment = None
            self.ik.reset(self.q_next)
            pos, rot = self.ik.ee()
            self.ref = (pos, _quat(rot))
            return True
        return None

    def _phase_wait(self, seconds: float):
        if self.segment is None:
            self.segment = {"t": 0.0}
        self.segment["t"] += self.sim.control_dt
        if self.segment["t"] >= seconds:
            self.segment = None
            return True
        return None

    def _phase_grip(self, opening: float, seconds: float):
        self.grip_cmd = opening
        return self._phase_wait(seconds)

    def _phase_close(self, tool):
        """Close until both pads touch the tool and the fingers stopped; then weld-assist."""
        arm = self.arm
        self.grip_cmd = arm.params.gripper_closed
        if self.segment is None:
            self.segment = {"t": 0.0, "touch": 0}
        seg = self.segment
        seg["t"] += self.sim.control_dt
        a, b = arm.pad_contacts(set(tool.bodies))
        fingers = np.abs(arm.data.qvel[[arm.model.jnt_dofadr[j] for j in arm.gripper_joints]])
        if a and b:
            seg["touch"] += 1
        else:
            seg["touch"] = 0
        if seg["touch"] >= 3 and float(fingers.max()) < 0.05:
            self.segment = None
            self.held = tool
            self._attach(tool)
            if self._weld is not None:
                # the weld holds the tool from here: the fingers stop squeezing and stand just off it, so the
                # pads make no contacts while it is carried (they were ~20 % of a step on warehouse-d;
                # benchmarks/RESULTS.md, "Physics twin speed, fourth pass")
                self.grip_cmd = min(arm.params.gripper_open, float(max(arm.gripper_q())) + self.pad_clearance)
            self.log.append(f"grasped {getattr(tool, 'name', tool)} (both pads touch)")
            return True
        if seg["t"] > 1.2:
            self.segment = None
            self.grip_cmd = arm.params.gripper_open
            return self._abort(f"grasp missed: pads touching {a}/{b}")
        return None

    def _phase_release(self):
        self._detach()
        self.held = None
        return True

    def _phase_pick(self):
        """Expand a PickPlace into waypoints (computed from the tool's pose now)."""
        goal: PickPlace = self.goal
        tool = goal.tool
        m, d = self.arm.model, self.arm.data
        gpos = d.site_xpos[tool.grasp_site].copy()
        grot = d.site_xmat[tool.grasp_site].reshape(3, 3)
        closing = math.atan2(grot[1, 1], grot[0, 1])  # angle of the grasp site's y axis
        p_now, r_now = self.arm.ee_pose()
        # either way closes the same; take the one the wrist reaches turning least relative to the arm, which
        # sweeps around its base on the way (a half turn would outrun the wrist: the IK trades height for it)
        base, _ = self.arm.base_pose()
        sweep = wrap(self._cyl(gpos, base)[1] - self._cyl(p_now, base)[1])
        yaw = closest_yaw([closing - math.pi / 2, closing + math.pi / 2], ee_yaw(r_now) + sweep)
        rot = top_down(yaw)
        above = gpos + np.array([0.0, 0.0, self.approach])
        carry = np.array([gpos[0], gpos[1], max(goal.carry_height, gpos[2] + self.approach)])
        self.phases[1:1] = [
            ("grip", self.arm.params.gripper_open, 0.0),
            *self._transit(above, rot, goal.carry_height, "pre-grasp"),
            ("move", gpos, rot, self.tolerance, "grasp", 0.4),
            ("close", tool),
            ("move", carry, rot, 0.02, "lift", 0.8),
            ("place",),
        ]
        return True

    def _phase_place(self, place: Place | None = None, failing: bool = False):
        """Carry the held tool over its place, lower it, check the guard, release, retract, home."""
        goal: PickPlace = self.goal
        tool = self.held
        if tool is None:
            return self._abort("place: no tool in the gripper")
        if place is None:
            if goal.approach_ok is not None and goal.fallback is not None:
                if not goal.approach_ok():
                    self.log.append("nothing to place into: putting the tool back")
                    self.outcome = Status.FAILED
                    self.reason = "nothing to release into at the place: the tool was put back"
                    self.putting_back = True
                    self.phases[1:1] = [("place", goal.fallback, True)]
                    return True
                self.watching = True
            place = goal.place() if callable(goal.place) else goal.place
        d = self.arm.data
        p_ee, r_ee = self.arm.ee_pose()
        t_pos = d.xpos[tool.body].copy()
        t_rot = d.xmat[tool.body].reshape(3, 3)
        # the tool in the hand: its origin and yaw relative to the end effector
        rel = r_ee.T @ (t_pos - p_ee)
        rel_yaw = wrap(math.atan2(t_rot[1, 0], t_rot[0, 0]) - ee_yaw(r_ee))
        now = ee_yaw(r_ee)
        if place.yaw is None:
            options = [now]
        elif callable(place.yaw):
            options = list(np.atleast_1d(place.yaw(rel_yaw)))
        else:  # a yaw or its opposite: the gripper closes the same way
            options = [float(place.yaw), float(place.yaw) + math.pi]
        target_tool = np.array([place.x, place.y, place.z + 0.005])
        base, _ = self.arm.base_pose()

        def cost(y: float) -> float:
            if not callable(place.yaw):  # the same place either way: turn the wrist least
                return abs(wrap(y - now))
            # several ways (a tool in a basket, any of four): keep the end effector as far from the base as the place
            # itself (the grasp offset sideways), neither stretching the arm nor folding it against the base
            t = target_tool - top_down(y) @ rel
            r_ee = float(np.hypot(*(t[:2] - base[:2])))
            r_place = float(np.hypot(*(target_tool[:2] - base[:2])))
            return round(abs(r_ee - r_place), 2) + 0.01 * abs(wrap(y - now))

        yaw = min(options, key=cost)
        rot = top_down(yaw)
        ee_target = target_tool - rot @ rel
        above = ee_target + np.array([0.0, 0.0, self.approach])
        carry = np.array([ee_target[0], ee_target[1], max(goal.carry_height, above[2])])
        self.phases[1:1] = [
            *self._transit(above, rot, goal.carry_height, "over the place", lowered_next=True),
            ("move", ee_target, rot, max(self.tolerance, place.tolerance), "lower", 0.4),
            ("guard", failing),
        ]
        return True

    def _phase_guard(self, failing: bool):
        goal: PickPlace = self.goal
        if not failing and goal.release_ok is not None and not goal.release_ok():
            if self.segment is None:
                self.segment = {"t": 0.0}
            self.segment["t"] += self.sim.control_dt
            if self.segment["t"] < self.guard_patience:  # e.g. the robot below is still settling: look again
                return None
            self.segment = None
            if goal.fallback is None:
                return self._abort("release refused and no place to put the tool back", keep_tool=True)
            self._put_back("release refused (nothing to release into)")
            return None
        self.segment = None
        self.watching = False
        p_ee, r_ee = self.arm.ee_pose()
        self.phases[1:1] = [
            ("release",),
            ("grip", self.arm.params.gripper_open, 0.25),
            ("move", p_ee + np.array([0.0, 0.0, self.retract]), r_ee, 0.03, "retract", 1.5),
            *([("home",)] if self.goal.home_after else []),
        ]
        return True

    # -- helpers ----------------------------------------------------------------------------------

    def _transit(self, target: np.ndarray, rot: np.ndarray, carry_height: float, what: str,
                 lowered_next: bool = False) -> list[tuple]:
        """Waypoints to ``target``: up to the carry height, across (around the base), down.

        ``lowered_next``: a precise move down follows, so a long way down ends at ``target`` itself, loosely."""
        p_now, _ = self.arm.ee_pose()
        if self.segment is None and self.phases and self.phases[0][0] == "move":
            p_now = self.phases[0][1]
        out = []
        far = math.dist(p_now[:2], target[:2]) > 0.03
        if far and p_now[2] < carry_height - 0.03:
            out.append(("move", np.array([p_now[0], p_now[1], carry_height]), rot, 0.03, what + " (up)", 1.5))
        if far:
            out.append(("move", np.array([target[0], target[1], max(carry_height, target[2])]), rot, 0.02, what + " (across)"))
        if target[2] < carry_height - 0.25:
            if lowered_next:
                return out + [("move", target, rot, 0.02, what + " (down)", 1.5)]
            out.append(("move", target + np.array([0.0, 0.0, 0.1]), rot, 0.02, what + " (down)", 1.5))
        out.append(("move", target, rot, 0.01, what))
        return out

    def _reachable(self, pos: np.ndarray) -> bool:
        if self.reach is None:
            return True
        base, _ = self.arm.base_pose()
        return float(np.linalg.norm(np.asarray(pos)[:2] - base[:2])) <= self.reach

    def _put_back(self, why: str) -> None:
        """Give up the place with the tool in the hand: lift, carry it back to the fallback place, end ``failed``."""
        self.log.append(why + ": putting the tool back")
        self.outcome = Status.FAILED
        self.reason = why + ": the tool was put back"
        self.watching = False
        self.putting_back = True
        p_ee, r_ee = self.arm.ee_pose()
        self.segment = None
        self.ref = (p_ee, _quat(r_ee))
        self.phases[:] = [
            ("move", p_ee + np.array([0.0, 0.0, self.approach]), r_ee, 0.02, "lift back"),
            ("place", self.goal.fallback, True),
        ]

    def _abort(self, reason: str, keep_tool: bool = False) -> Status | bool:
        """Fail: open (unless holding over nothing), retract up and home, then end ``failed``.

        Holding a tool that has a fallback place, it is put back there instead of dropped."""
        self.log.append(reason)
        if self.outcome is Status.FAILED and self.reason.startswith("recovering"):
            self.segment = None
            return Status.FAILED  # the recovery failed too: stop where we are
        goal = self.goal
        if (self.held is not None and not keep_tool and not self.putting_back and isinstance(goal, PickPlace)
                and goal.fallback is not None):
            self._put_back(reason)
            return None
        self.reason = reason
        self.outcome = Status.FAILED
        if self.held is not None and keep_tool:
            return Status.FAILED
        if self.held is not None:
            self._detach()
            self.held = None
        p_ee, r_ee = self.arm.ee_pose()
        self.phases[1:] = [
            ("grip", self.arm.params.gripper_open, 0.2),
            ("recover", reason),
            ("move", p_ee + np.array([0.0, 0.0, 0.06]), r_ee, 0.03, "retreat"),
            ("home",),
            ("finish", reason),
        ]
        self.segment = None
        return True

    def _phase_recover(self, reason: str):
        self.reason = "recovering after: " + reason
        return True

    def _phase_finish(self, reason: str):
        self.reason = reason
        return True

    def _attach(self, tool) -> None:
        eq = self.welds.get(tool.body)
        if eq is None:
            return
        m, d = self.arm.model, self.arm.data
        b1, b2 = self.weld_body, tool.body
        # relative pose of the tool in the gripper body's frame, now
        r1 = d.xmat[b1].reshape(3, 3)
        rel_pos = r1.T @ (d.xpos[b2] - d.xpos[b1])
        rel_rot = r1.T @ d.xmat[b2].reshape(3, 3)
        m.eq_data[eq][0:3] = 0.0
        m.eq_data[eq][3:6] = rel_pos
        m.eq_data[eq][6:10] = _quat(rel_rot)
        m.eq_data[eq][10] = 1.0
        d.eq_active[eq] = 1
        self._weld = eq

    def _detach(self) -> None:
        if self._weld is not None:
            self.arm.data.eq_active[self._weld] = 0
            self._weld = None
