"""Which contacts a motion may make, and the robot's check for the ones it may not.

A motion names the objects it may touch (:class:`Allowed`); :class:`ContactGuard` finds, in the
current contacts, one between the robot (or the object it holds) and anything else that the
motion does not allow: a ``collision``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from skillkg_env.sim.world.build import World


@dataclass(frozen=True)
class Allowed:
    """Which contacts a motion may make.

    Any other contact between the arm (or the held object) and another object, the table
    included, is a ``collision``.

    Attributes:
        touch: Object names the arm and the held object may touch.
        held_touch: Further object names (or ``"table"``) only the held object may touch.
    """

    touch: tuple[str, ...] = ()
    held_touch: tuple[str, ...] = ()


#: A motion that may touch nothing.
NOTHING = Allowed()


class ContactGuard:
    """Finds the contacts of the robot and its held object that a motion does not allow.

    Args:
        world: The world (its model's bodies are mapped to the objects once).
    """

    def __init__(self, world: World) -> None:
        model = world.model
        self.model = model
        self._robot_body = np.zeros(model.nbody, dtype=bool)
        self._robot_body[list(world.index.body_ids)] = True
        self._object_of_body = np.full(model.nbody, "", dtype=object)
        for name in world.objects:
            root = world.body(name)
            for body in range(model.nbody):
                if model.body_rootid[body] == root:
                    self._object_of_body[body] = name
        self._object_of_body[model.body("table").id] = "table"
        # The same as integers (-1: no object) for the vectorised check.
        self._object_names = [*world.objects, "table"]
        number = {name: i for i, name in enumerate(self._object_names)}
        self._object_id = np.array([number.get(n, -1) for n in self._object_of_body])

    def forbidden(
        self, data: mujoco.MjData, allowed: Allowed, held: str | None
    ) -> tuple[str, str] | None:
        """The first contact the motion may not make: (mover, object), or None.

        Each contact is read both ways round, as (mover, other): it is forbidden when the
        mover is the robot or the held object and the other is an object (or the table) that
        is neither held, nor part of the robot, nor allowed.
        """
        n = data.ncon
        if n == 0:
            return None
        bodies = self.model.geom_bodyid
        b1 = bodies[data.contact.geom1[:n]]
        b2 = bodies[data.contact.geom2[:n]]
        movers = np.stack([b1, b2], axis=1).ravel()  # contact by contact, both ways round
        others = np.stack([b2, b1], axis=1).ravel()
        names = self._object_names
        touch = np.array([name in allowed.touch for name in names] + [False])
        held_touch = np.array([name in allowed.held_touch for name in names] + [False])
        held_id = names.index(held) if held is not None else -2
        other_id, mover_id = self._object_id[others], self._object_id[movers]
        is_held = mover_id == held_id
        forbidden = (
            (other_id >= 0)
            & (self._robot_body[movers] | is_held)
            & (other_id != held_id)
            & ~self._robot_body[others]
            & ~touch[other_id]
            & ~(is_held & held_touch[other_id])
        )
        if not forbidden.any():
            return None
        k = int(np.argmax(forbidden))
        mover = str(self._object_of_body[movers[k]]) or "robot"
        return (mover, str(self._object_of_body[others[k]]))
