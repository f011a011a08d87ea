"""RL baselines (Stable-Baselines3) on the template and primitive environments.

* :mod:`~benchmarks.rl.baselines`: the driver and the ``skillkg bench rl`` command;
* :mod:`~benchmarks.rl.primitives`: PPO (masked, unmasked) on the primitive environment;
* :mod:`~benchmarks.rl.common`: evaluation over the execution backends;
* :mod:`~benchmarks.rl.report`, :mod:`~benchmarks.rl.plots`: the Markdown tables, the curves.
"""

#: The template-selection environment the RL agents are trained and tested on.
TEMPLATE_ENV = "SkillKG/AllTasks-v0"
#: The primitive-level environment (one primitive per step).
PRIMITIVE_ENV = "SkillKG/MakeDrinkPrimitives-v0"
