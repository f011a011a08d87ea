"""The welds of the simulation's two abstractions: the grasp weld and the scoop's pins.

Both are declared inactive when the scene is composed and engaged by the robot at the current
relative pose of their two bodies (:func:`engage_weld`), so nothing jumps:

* **Grasp weld** ``<object>_grasp_weld`` (one per object, gripper base -> object; declared by
  :func:`add_grasp_weld`): :func:`engage_grasp_weld` locks the object to the gripper once the
  closed fingers touch it with both pads (see :class:`skillkg_env.sim.motion.robot.Robot`);
  :func:`release_grasp_weld` frees it.
* **Pin weld** ``<spoon>_pin_<particle>`` (spoon -> each stock particle; declared by
  :func:`skillkg_env.sim.world.models.add_pin_welds`): the scoop pins a spoonful to the bowl
  (:mod:`skillkg_env.sim.primitives.scoop`); :func:`release_pins` lets it fall.

The relative pose is written into ``model.eq_data`` (so it is per model, not per data).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import mujoco
import numpy as np
from dm_control import mjcf

from skillkg_env.sim.naming import PIN_WELD, grasp_weld_name

GRASP_WELD_SOLREF = "0.01 1"  # time constant s, damping ratio of an engaged grasp weld
PIN_SOLREF = "0.02 1"  # time constant s, damping ratio of a pin weld (soft: no jolt)


def add_grasp_weld(
    root: mjcf.RootElement, name: str, gripper_base: mjcf.Element, frame: mjcf.Element
) -> None:
    """Declare object ``name``'s inactive grasp weld from the gripper base to its frame."""
    root.equality.add(
        "weld",
        name=grasp_weld_name(name),
        body1=gripper_base,
        body2=frame,
        active=False,
        solref=GRASP_WELD_SOLREF,
    )


def engage_weld(model: mujoco.MjModel, data: mujoco.MjData, weld: int) -> None:
    """Activate weld ``weld`` at the current relative pose of its two bodies."""
    b1, b2 = model.eq_obj1id[weld], model.eq_obj2id[weld]
    r1 = data.xmat[b1].reshape(3, 3)
    rel_quat, neg = np.empty(4), np.empty(4)
    mujoco.mju_negQuat(neg, data.xquat[b1])
    mujoco.mju_mulQuat(rel_quat, neg, data.xquat[b2])
    eq = model.eq_data[weld]
    eq[0:3] = 0.0  # anchor: body2's origin
    eq[3:6] = r1.T @ (data.xpos[b2] - data.xpos[b1])  # the anchor in body1's frame
    eq[6:10] = rel_quat  # body2's orientation relative to body1
    eq[10] = 1.0  # torque scale
    eq[11] = 0.0  # an explicit relative pose (mj_setConst must not recompute it)
    data.eq_active[weld] = 1


def grasp_weld_id(model: mujoco.MjModel, name: str) -> int:
    """Id of the (initially inactive) weld that can hold object ``name`` in the gripper."""
    weld = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, grasp_weld_name(name))
    if weld < 0:
        raise KeyError(f"no grasp weld for an object named {name!r} in the scene")
    return weld


def engage_grasp_weld(model: mujoco.MjModel, data: mujoco.MjData, name: str) -> None:
    """Weld object ``name`` to the gripper base at their current relative pose.

    The grasp abstraction: call it once the gripper has physically closed on the object;
    the weld then carries the object (and whatever rests in it) rigidly with the gripper.
    """
    engage_weld(model, data, grasp_weld_id(model, name))


def release_grasp_weld(model: mujoco.MjModel, data: mujoco.MjData, name: str) -> None:
    """Deactivate the grasp weld of object ``name``."""
    data.eq_active[grasp_weld_id(model, name)] = 0


def welded(model: mujoco.MjModel, data: mujoco.MjData, names: Iterable[str]) -> list[str]:
    """Which of the objects ``names`` are welded to the gripper now, in the given order."""
    return [n for n in names if data.eq_active[grasp_weld_id(model, n)]]


def pin_weld_ids(model: mujoco.MjModel, spoon: str) -> dict[int, int]:
    """Particle body id -> id of its pin weld to ``spoon`` (stock particles only)."""
    prefix = f"{spoon}{PIN_WELD}"
    out = {}
    for weld in range(model.neq):
        if model.equality(weld).name.startswith(prefix):
            out[int(model.eq_obj2id[weld])] = weld
    return out


def release_pins(model: mujoco.MjModel, data: mujoco.MjData, spoon: str) -> int:
    """Release every pin of ``spoon``; returns how many were engaged."""
    count = 0
    for weld in pin_weld_ids(model, spoon).values():
        count += int(data.eq_active[weld])
        data.eq_active[weld] = 0
    return count


# ---------------------------------------------------------------------------- grasp limit
PAD_COMPLIANCE = 0.001  # m, how far the rubber pads give: a face point this close touches
PATCH_GRID = (22, 32)  # sample points across each pad face (its width, its height): 1 mm apart
# m, spacing of the depths sampled across the pad's face, from as deep as the pad has sunk into
# the object (MuJoCo's soft contacts let it: deeper the lighter the object) to PAD_COMPLIANCE
# beyond it: 0.25 mm, a sixth of the thinnest wall (a sachet's 1.5 mm foil)
DEPTH_STEP = 0.00025
EQUALITY_ROW = int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)  # efc_type of an equality's rows
MIN_PATCH_AREA = 4e-5  # m^2 (40 mm^2), the least contact patch of a pad that engages a grasp


@dataclass(frozen=True)
class Patch:
    """Where one pad touches an object: its real contact patch, in the pad face's plane.

    Attributes:
        area: Patch area, m^2.
        twist_radius: Mean distance of the patch from its centroid, m (torsional friction).
        half_width: Half extent of the patch across the pad (pad x), m.
        half_height: Half extent along the pad's height (pad z), m.
    """

    area: float
    twist_radius: float
    half_width: float
    half_height: float


def _inside_geom(model: mujoco.MjModel, data: mujoco.MjData, geom: int, points: np.ndarray):
    """Which world ``points`` lie inside geom ``geom`` (boxes, cylinders, capsules, spheres)."""
    local = (points - data.geom_xpos[geom]) @ data.geom_xmat[geom].reshape(3, 3)
    size = model.geom_size[geom]
    kind = model.geom_type[geom]
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        return np.all(np.abs(local) <= size, axis=1)
    if kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        return (np.hypot(local[:, 0], local[:, 1]) <= size[0]) & (np.abs(local[:, 2]) <= size[1])
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        z = np.clip(local[:, 2], -size[1], size[1])
        return np.hypot(np.hypot(local[:, 0], local[:, 1]), local[:, 2] - z) <= size[0]
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        return np.linalg.norm(local, axis=1) <= size[0]
    centre, half = model.geom_aabb[geom, :3], model.geom_aabb[geom, 3:]
    return np.all(np.abs(local - centre) <= half, axis=1)


def contact_patch(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    pad: int,
    body: int,
    toward: np.ndarray,
) -> Patch:
    """The contact patch of pad geom ``pad`` on the object whose root body is ``body``.

    The pad's face toward ``toward`` (a point between the pads) is sampled on a
    :data:`PATCH_GRID`; a sample touches when, at its place on the face, pushed up to
    :data:`PAD_COMPLIANCE` into the object, or drawn back into the pad as deep as the pad has
    sunk into the object (its contacts' deepest penetration: the face may then lie past a
    thin wall), it lies inside one of the object's geoms.
    """
    rotation = data.geom_xmat[pad].reshape(3, 3)
    centre, half = data.geom_xpos[pad], model.geom_size[pad]
    side = 1.0 if np.dot(toward - centre, rotation[:, 1]) >= 0 else -1.0
    nu, nv = PATCH_GRID
    u = (np.arange(nu) + 0.5) / nu * 2 * half[0] - half[0]
    v = (np.arange(nv) + 0.5) / nv * 2 * half[2] - half[2]
    uu, vv = np.meshgrid(u, v, indexing="ij")
    geoms = [
        g
        for g in range(model.ngeom)
        if model.body_rootid[model.geom_bodyid[g]] == body
        and (model.geom_contype[g] or model.geom_conaffinity[g])
    ]
    touching = np.zeros(uu.size, dtype=bool)
    contacts = pad_contacts(model, data, pad, body)
    sunk = float(np.clip(-np.min(data.contact.dist[contacts], initial=0.0), 0.0, 2 * half[1]))
    steps = math.ceil((sunk + PAD_COMPLIANCE) / DEPTH_STEP) + 1
    for depth in np.linspace(-sunk, PAD_COMPLIANCE, steps):  # thin walls included
        face = np.stack([uu.ravel(), np.full(uu.size, side * (half[1] + depth)), vv.ravel()])
        points = centre + (rotation @ face).T
        for g in geoms:
            touching |= _inside_geom(model, data, g, points)
    if not touching.any():
        return Patch(0.0, 0.0, 0.0, 0.0)
    cell = (2 * half[0] / nu) * (2 * half[2] / nv)
    plane = np.stack([uu.ravel(), vv.ravel()], axis=1)[touching]
    radius = float(np.linalg.norm(plane - plane.mean(axis=0), axis=1).mean())
    extent = (plane.max(axis=0) - plane.min(axis=0)) / 2 + np.array([half[0] / nu, half[2] / nv])
    return Patch(float(touching.sum() * cell), radius, float(extent[0]), float(extent[1]))


@dataclass(frozen=True)
class GraspLimit:
    """What a grasp can hold by friction, from its pads' normal forces and contact patches.

    The grasp weld holds the object rigidly; this is what the pads could hold instead
    (soft-finger model: Coulomb friction over each pad's patch). In the tcp frame (y: the
    fingers' closing axis, z: the approach):

    * ``force``: the load along the pads' faces (x, z), friction of both pads:
      mu (N_left + N_right);
    * ``twist``: the torque about the closing axis, torsional friction over the patches:
      mu (N_left r_left + N_right r_right), r a patch's mean distance from its centroid;
    * ``tilt_x``, ``tilt_z``: the torque about a face axis: the couple of opposite friction
      forces on the two pads a grip ``width`` apart, mu min(N) width, plus each pad's normal
      force shifting across its patch (its half extent across that axis).

    :meth:`load` is the grasp's utilisation of these: the load's components over their
    limits, combined as an ellipsoid (a limit surface); above 1 the object slips.
    """

    friction: float
    normal: tuple[float, float]
    patches: tuple[Patch, Patch]
    width: float

    @property
    def force(self) -> float:
        """Largest load along the pad faces, N."""
        return self.friction * sum(self.normal)

    @property
    def twist(self) -> float:
        """Largest torque about the closing axis, N m."""
        pairs = zip(self.normal, self.patches, strict=True)
        return self.friction * sum(n * p.twist_radius for n, p in pairs)

    def tilt(self, axis: int) -> float:
        """Largest torque about the tcp's x (``axis`` 0) or z (2) axis, N m."""
        couple = self.friction * min(self.normal) * self.width
        shift = sum(
            n * (p.half_height if axis == 0 else p.half_width)
            for n, p in zip(self.normal, self.patches, strict=True)
        )
        return couple + shift

    def load(self, force: np.ndarray, torque: np.ndarray) -> float:
        """The utilisation of the grasp by a wrench (tcp frame: N, N m about the tcp)."""
        parts = (
            math.hypot(force[0], force[2]) / max(self.force, 1e-9),
            abs(torque[1]) / max(self.twist, 1e-9),
            abs(torque[0]) / max(self.tilt(0), 1e-9),
            abs(torque[2]) / max(self.tilt(2), 1e-9),
        )
        return math.sqrt(sum(p * p for p in parts))


def pad_contacts(
    model: mujoco.MjModel, data: mujoco.MjData, pad: int | np.ndarray, body: int
) -> np.ndarray:
    """Indices of the contacts between pad geom(s) ``pad`` and the object rooted at ``body``."""
    n = data.ncon
    contact = data.contact
    g1, g2 = contact.geom1[:n], contact.geom2[:n]
    pads = np.atleast_1d(pad)
    on1 = (g1[:, None] == pads).any(axis=1)
    on2 = (g2[:, None] == pads).any(axis=1)
    other = np.where(on1, g2, np.where(on2, g1, -1))
    valid = other >= 0
    hits = np.zeros(n, dtype=bool)
    hits[valid] = model.body_rootid[model.geom_bodyid[other[valid]]] == body
    return np.flatnonzero(hits)


def normal_force(model: mujoco.MjModel, data: mujoco.MjData, contacts: np.ndarray) -> float:
    """Sum of the normal forces of ``contacts``, N."""
    out = np.zeros(6)
    total = 0.0
    for i in contacts:
        mujoco.mj_contactForce(model, data, int(i), out)
        total += float(out[0])
    return total


def _contact_rows(
    model: mujoco.MjModel, data: mujoco.MjData, contacts: np.ndarray
) -> list[tuple[int, int]]:
    """(first row, row count) in ``efc_*`` of each of ``contacts`` (contiguous rows a contact).

    A contact of dimension ``dim`` has ``2 (dim - 1)`` rows with pyramidal friction cones,
    ``dim`` with elliptic ones (1 when frictionless); an excluded one (address -1) none.
    """
    contact = data.contact
    address = contact.efc_address[contacts].astype(int)
    dim = contact.dim[contacts].astype(int)
    pyramidal = model.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
    rows = np.where(dim == 1, 1, 2 * (dim - 1) if pyramidal else dim)
    return [(a, n) for a, n in zip(address.tolist(), rows.tolist(), strict=True) if a >= 0]


def grasp_wrench(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    weld: int,
    body: int,
    contacts: np.ndarray,
    tcp_pos: np.ndarray,
    tcp_rot: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The wrench the grasp (its weld and the pads' ``contacts``) applies to the object.

    Read from the constraint forces of the last step: the weld's and the contacts' rows of
    ``efc_force`` mapped to the object's free joint. Returned in the tcp frame: force (N) and
    torque about the tcp (N m).
    """
    force = np.zeros(data.nefc)
    # the enum as an int: numpy compares an array with a pybind11 enum element by element in Python
    weld_rows = (data.efc_type == EQUALITY_ROW) & (data.efc_id == weld)
    force[weld_rows] = data.efc_force[weld_rows]
    for row, count in _contact_rows(model, data, contacts):
        force[row : row + count] = data.efc_force[row : row + count]
    generalised = np.zeros(model.nv)
    mujoco.mj_mulJacTVec(model, data, generalised, force)
    adr = model.jnt_dofadr[model.body_jntadr[body]]
    world_force = generalised[adr : adr + 3]
    rotation = data.xmat[body].reshape(3, 3)
    torque = rotation @ generalised[adr + 3 : adr + 6]  # about the body's origin
    arm = data.xpos[body] - tcp_pos
    torque = torque + np.array(
        [
            arm[1] * world_force[2] - arm[2] * world_force[1],
            arm[2] * world_force[0] - arm[0] * world_force[2],
            arm[0] * world_force[1] - arm[1] * world_force[0],
        ]
    )
    return tcp_rot.T @ world_force, tcp_rot.T @ torque
