"""The Gymnasium environment classes of SkillKG-Gym (registered in :mod:`skillkg_env`).

* :mod:`~skillkg_env.envs.template_env`: template selection, one class registered as
  ``SkillKG/Pour-v0``, ``SkillKG/Stir-v0``, ``SkillKG/MakeDrink-v0`` and
  ``SkillKG/AllTasks-v0`` (the task type it samples in the registration's ``kwargs``).
* :mod:`~skillkg_env.envs.primitive_env`: primitive-level control
  (``SkillKG/MakeDrinkPrimitives-v0``).
* :mod:`~skillkg_env.envs.common` (reset options, instance logging) and
  :mod:`~skillkg_env.envs.render` (the symbolic picture) serve both.

Nothing is imported here, so that ``gymnasium.make`` loads only the module it needs.
"""
