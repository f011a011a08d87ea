"""A task's physical world: the scene, its objects and particles, built from the catalogue.

Physics, task and factory kept apart in dm_control's way:

* :mod:`~skillkg_env.sim.world.objects`: the container, tool and packaging models (MJCF
  factories).
* :mod:`~skillkg_env.sim.world.cavities`: their fillable volumes, and which points lie in
  them.
* :mod:`~skillkg_env.sim.world.particles`: particle sets standing in for liquids and powders.
* :mod:`~skillkg_env.sim.world.scene`: the platform, the robot and the objects at the four
  areas (:func:`build_scene`).
* :mod:`~skillkg_env.sim.world.welds`: the grasp weld and the scoop's pins.
* :mod:`~skillkg_env.sim.world.layout`: from the catalogue to the simulation (which objects,
  where, holding which particles).
* :mod:`~skillkg_env.sim.world.models`: the MJCF pieces a world adds (particles, stock plugs,
  pin welds, the tea bag).
* :mod:`~skillkg_env.sim.world.randomization`: per-trial randomisation.
* :mod:`~skillkg_env.sim.world.build`: :class:`World` and :func:`build_world`.
* :mod:`~skillkg_env.sim.world.queries`: questions about the state (particles in containers,
  what is held, what stands).
"""

from skillkg_env.sim.world.build import World, build_world
from skillkg_env.sim.world.randomization import NOMINAL, Randomization

__all__ = ["NOMINAL", "Randomization", "World", "build_world"]
