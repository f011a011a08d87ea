"""Gymnasium environments of SkillKG-Gym.

Importing this package registers the environments, and does nothing else:

================================== =================================================== ========
id                                 task                                                steps
================================== =================================================== ========
``SkillKG/Pour-v0``                choose a prior for a Pour_Drink task                1
``SkillKG/Stir-v0``                choose a prior for a Stir_Drink task                1
``SkillKG/MakeDrink-v0``           choose a prior for a Make_Drink task                1
``SkillKG/AllTasks-v0``            choose a prior for any task (the 27-test benchmark) 1
``SkillKG/MakeDrinkPrimitives-v0`` make the drink one action primitive at a time       <= 50
================================== =================================================== ========

Example:
    >>> import gymnasium as gym
    >>> import skillkg_env  # noqa: F401 - registers the ids
    >>> env = gym.make("SkillKG/AllTasks-v0", split="test")
    >>> obs, info = env.reset(seed=0)
    >>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    >>> terminated
    True

The four template-selection ids are one class,
:class:`~skillkg_env.envs.template_env.TemplateSelectionEnv`, registered with the task type it
samples in ``kwargs``. Keyword arguments are documented in :mod:`skillkg_env.options`, the
classes' docstrings hold the Gymnasium sections (Description, Action/Observation Space, ...).
"""

from gymnasium.envs.registration import register

register(
    id="SkillKG/Pour-v0",
    entry_point="skillkg_env.envs.template_env:TemplateSelectionEnv",
    kwargs={"task_type": "Pour_Drink", "env_id": "SkillKG/Pour-v0"},
)
register(
    id="SkillKG/Stir-v0",
    entry_point="skillkg_env.envs.template_env:TemplateSelectionEnv",
    kwargs={"task_type": "Stir_Drink", "env_id": "SkillKG/Stir-v0"},
)
register(
    id="SkillKG/MakeDrink-v0",
    entry_point="skillkg_env.envs.template_env:TemplateSelectionEnv",
    kwargs={"task_type": "Make_Drink", "env_id": "SkillKG/MakeDrink-v0"},
)
register(
    id="SkillKG/AllTasks-v0",
    entry_point="skillkg_env.envs.template_env:TemplateSelectionEnv",
    kwargs={"task_type": None, "env_id": "SkillKG/AllTasks-v0"},
)
register(
    id="SkillKG/MakeDrinkPrimitives-v0",
    entry_point="skillkg_env.envs.primitive_env:MakeDrinkPrimitivesEnv",
    max_episode_steps=50,
)
