"""What a grasp can hold, and how much of it a held object's load takes.

:func:`measure_grasp` reads, once the fingers have closed, each pad's normal force on the
object (its contacts' forces), the contact friction and each pad's real contact patch
(:func:`~skillkg_env.sim.world.welds.contact_patch`) into a
:class:`~skillkg_env.sim.world.welds.GraspLimit`; :func:`grasp_load` reads the wrench the
grasp (its weld and its pads' contacts) transmits now and returns the limit's utilisation.
"""

from __future__ import annotations

import numpy as np

from skillkg_env.sim.world.build import World
from skillkg_env.sim.world.welds import (
    GraspLimit,
    contact_patch,
    grasp_weld_id,
    grasp_wrench,
    normal_force,
    pad_contacts,
)


def measure_grasp(world: World, pads: np.ndarray, name: str) -> GraspLimit:
    """What the closed pads (geom ids ``pads``: left, right) can hold of object ``name``."""
    model, data = world.model, world.data
    body = world.body(name)
    tcp_pos, tcp_rot = world.index.tcp_pose(data)
    patches = [contact_patch(model, data, p, body, tcp_pos) for p in pads]
    contacts = [pad_contacts(model, data, p, body) for p in pads]
    normals = [normal_force(model, data, c) for c in contacts]
    every = np.concatenate(contacts)
    friction = float(np.mean(data.contact.friction[every, 0])) if every.size else 0.0
    centres = data.geom_xpos[pads]
    half = model.geom_size[pads[0], 1]
    width = max(0.0, float(abs((centres[0] - centres[1]) @ tcp_rot[:, 1])) - 2 * half)
    return GraspLimit(friction, (normals[0], normals[1]), (patches[0], patches[1]), width)


def grasp_load(world: World, pads: np.ndarray, name: str, limit: GraspLimit) -> float:
    """The utilisation of ``limit`` by the load on held object ``name`` now (1: at the limit)."""
    model, data = world.model, world.data
    body = world.body(name)
    contacts = pad_contacts(model, data, pads, body)
    tcp_pos, tcp_rot = world.index.tcp_pose(data)
    weld = grasp_weld_id(model, name)
    force, torque = grasp_wrench(model, data, weld, body, contacts, tcp_pos, tcp_rot)
    return limit.load(force, torque)
