"""Contacts an arena never needs to test: the world's walls against arm links that cannot reach them.

MuJoCo pairs the world body (the floor and every wall) with each movable body on every step and
walks both bounding-volume trees, whatever the distance.  The arm stands still on the floor (its
base only yaws), so most of its links can never come near a wall: for those the pair is excluded
(``<exclude>``), which skips that walk and changes nothing else — the contacts, their order and
so the whole trajectory stay bit for bit the same (``benchmarks/twin_state_hash.py``).

A link is excluded only when it is proved: :func:`reach` bounds each arm body's horizontal
distance from the vertical axis through the arm's root over *every* joint configuration (the
triangle inequality along the kinematic chain, exact through the vertical hinges of base and
torso), and every world geom is either unable to touch the link's geoms by their collision bits
(the floor) or a box farther from that axis than the bound plus both contact margins.
"""

from __future__ import annotations

import math
from functools import cache

import mujoco
import numpy as np

_EPS = 1e-9


def _is_z_rotation(quat) -> bool:
    return abs(quat[1]) < _EPS and abs(quat[2]) < _EPS


def _horizontal(v) -> float:
    return math.hypot(v[0], v[1])


def _quat_mat(quat) -> np.ndarray:
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat, dtype=float))
    return mat.reshape(3, 3)


def reach(model: mujoco.MjModel) -> dict[str, float]:
    """Body name -> bound on the horizontal distance of its collidable geoms from the root's vertical axis.

    ``model`` is a robot compiled alone (its root a child of the world at the origin).  Bodies whose
    reach is unbounded (under a free joint) or that have no collidable geom are left out.

    Along the chain a body is *upright* while its frame differs from the root's only by a rotation
    about the vertical: then its origin is known exactly in the frame of the last vertical hinge
    (``offset``), and that hinge's pivot lies within ``slack`` of the axis.  The first hinge about
    another axis makes the orientation unknown: from there on each offset counts with its full length.
    """
    upright = [True] * model.nbody
    offset = [np.zeros(3) for _ in range(model.nbody)]  # the origin relative to the last pivot (upright bodies)
    rot = [np.eye(3) for _ in range(model.nbody)]  # the frame relative to the last pivot's frame (upright bodies)
    slack = [0.0] * model.nbody  # upright: the pivot's distance from the axis; else the origin's
    bounded = [True] * model.nbody
    out: dict[str, float] = {}
    for b in range(1, model.nbody):
        p = int(model.body_parentid[b])
        t = np.array(model.body_pos[b])
        bounded[b] = bounded[p]
        if upright[p] and _is_z_rotation(model.body_quat[b]):
            offset[b] = offset[p] + rot[p] @ t
            rot[b] = rot[p] @ _quat_mat(model.body_quat[b])
            slack[b] = slack[p]
        elif upright[p]:
            upright[b] = False
            slack[b] = slack[p] + _horizontal(offset[p] + rot[p] @ t)
        else:
            upright[b] = False
            slack[b] = slack[p] + float(np.linalg.norm(t))
        for j in range(model.body_jntadr[b], model.body_jntadr[b] + model.body_jntnum[b]):
            kind = int(model.jnt_type[j])
            pivot = np.array(model.jnt_pos[j])
            if kind == mujoco.mjtJoint.mjJNT_FREE:
                bounded[b] = False
            elif kind == mujoco.mjtJoint.mjJNT_SLIDE:
                travel = float(max(abs(model.jnt_range[j][0]), abs(model.jnt_range[j][1])))
                if not model.jnt_limited[j]:
                    bounded[b] = False
                elif not (upright[b] and _horizontal(rot[b] @ model.jnt_axis[j]) < _EPS):
                    slack[b] += travel  # a vertical slide leaves horizontal distances as they are
            elif upright[b] and kind == mujoco.mjtJoint.mjJNT_HINGE and _horizontal(rot[b] @ model.jnt_axis[j]) < _EPS:
                at = offset[b] + rot[b] @ pivot  # a vertical hinge: a new pivot, the frame turns about it
                slack[b] += _horizontal(at)
                offset[b] = -(rot[b] @ pivot)
            else:  # a hinge about another axis, or a ball: the orientation is no longer known
                if upright[b]:
                    slack[b] += _horizontal(offset[b] + rot[b] @ pivot) + float(np.linalg.norm(pivot))
                    upright[b] = False
                else:
                    slack[b] += 2.0 * float(np.linalg.norm(pivot))
        if not bounded[b]:
            continue
        extents = []
        for g in range(model.body_geomadr[b], model.body_geomadr[b] + model.body_geomnum[b]):
            if not (model.geom_contype[g] or model.geom_conaffinity[g]):
                continue
            if model.geom_rbound[g] <= 0:  # a plane
                extents = None
                break
            centre = offset[b] + rot[b] @ model.geom_pos[g] if upright[b] else None
            near = _horizontal(centre) if upright[b] else float(np.linalg.norm(model.geom_pos[g]))
            extents.append(slack[b] + near + float(model.geom_rbound[g]))
        if extents:
            out[model.body(b).name] = max(extents)
    return out


@cache
def _arm_model(path: str) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(path)


def _bits_allow(contype: int, conaffinity: int, other_contype, other_conaffinity) -> bool:
    return bool((contype & other_conaffinity) or (other_contype & conaffinity))


def _box_distance(geom, x: float, y: float) -> float | None:
    """Horizontal distance from the vertical line through (x, y) to a world box; None if it is turned off the vertical."""
    quat = [float(q) for q in geom.quat]
    if not _is_z_rotation(quat):
        return None
    yaw = 2.0 * math.atan2(quat[3], quat[0])
    dx, dy = x - float(geom.pos[0]), y - float(geom.pos[1])
    u, v = dx * math.cos(yaw) + dy * math.sin(yaw), -dx * math.sin(yaw) + dy * math.cos(yaw)
    return math.hypot(max(abs(u) - float(geom.size[0]), 0.0), max(abs(v) - float(geom.size[1]), 0.0))


def unreachable_by_world(spec: mujoco.MjSpec, arm_path: str, prefix: str, base_xy: tuple[float, float]) -> list[str]:
    """Names (``prefix`` + body) of the arm's bodies that no geom of ``spec``'s world body can touch.

    ``arm_path`` is the arm's MJCF, attached at ``base_xy`` on the floor turned about the vertical only.
    """
    arm = _arm_model(arm_path)
    bounds = reach(arm)
    world = []
    for geom in spec.worldbody.geoms:
        if geom.type == mujoco.mjtGeom.mjGEOM_BOX:
            distance = _box_distance(geom, *base_xy)
        else:
            distance = None
        world.append((int(geom.contype), int(geom.conaffinity), float(geom.margin), distance))
    out = []
    for name, bound in bounds.items():
        b = arm.body(name).id
        geoms = [g for g in range(arm.body_geomadr[b], arm.body_geomadr[b] + arm.body_geomnum[b])
                 if arm.geom_contype[g] or arm.geom_conaffinity[g]]
        margin = max(float(arm.geom_margin[g]) for g in geoms)
        safe = True
        for contype, conaffinity, world_margin, distance in world:
            if not any(_bits_allow(contype, conaffinity, int(arm.geom_contype[g]), int(arm.geom_conaffinity[g])) for g in geoms):
                continue
            if distance is None or distance <= bound + margin + world_margin:
                safe = False
                break
        if safe:
            out.append(prefix + name)
    return out


def exclude_unreachable(spec: mujoco.MjSpec, arm_path: str, prefix: str, base_xy: tuple[float, float]) -> list[str]:
    """Add a world ``<exclude>`` to ``spec`` for every arm body that cannot reach a world geom; their names."""
    names = unreachable_by_world(spec, arm_path, prefix, base_xy)
    for name in names:
        pair = spec.add_exclude()
        pair.bodyname1, pair.bodyname2 = "world", name
    return names
