"""Primitive-level environment: make the drink one action primitive at a time (for RL)."""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from kg.makedrink.model import Template
from kg.makedrink.rules import ground_truth
from skillkg_env.envs.common import choose_task
from skillkg_env.envs.primitives import PrimitiveGrid
from skillkg_env.envs.render import EpisodeFrames
from skillkg_env.execution import (
    ExecutorContext,
    StepwiseExecutor,
    SymbolicModel,
    make_executor,
)
from skillkg_env.observation import KGObserver, KGView, SceneLayout
from skillkg_env.options import (
    ARGUMENTS,
    OptionError,
    parse_options,
    resolve_catalogue,
    resolve_kb,
    task_pool,
)
from skillkg_env.rewards import PRIMITIVE_WEIGHTS, primitive_terms, total


class MakeDrinkPrimitivesEnv(gym.Env):
    """Make a drink by choosing one action primitive (with its arguments) per step.

    ## Description
    The robot gets a make-drink task (pour, stir or make a drink) in the scene of the paper's
    section 6.2 and acts with the knowledge's seven primitives (pick, place, pour, scoop,
    stir, dip, swirl). Each step is executed against the primitive's pre- and postconditions
    (symbolic execution: a step whose preconditions fail changes nothing) or in MuJoCo
    (``execution="physics"``: the step runs in the world built at reset; a failed step leaves
    the world as physics left it).

    ## Action Space
    ``MultiDiscrete([n_primitives, n_objects, n_targets])`` (``[7, 4, 8]`` with the packaged
    catalogue): primitive, object slot (cup, kettle, spoon, the task's beverage) and
    complement target (the four areas, then the object slots); the complement relation follows
    from the primitive (see :mod:`skillkg_env.envs.primitives`). ``info["action_mask"]`` is a
    flat ``int8`` mask of the valid combinations, index ``(p * n_objects + o) * n_targets +
    t``; ``info["expert_actions"]`` (at reset) is the ground-truth sequence as actions.

    ## Observation Space
    ``obs_mode="dict"``: the keys of :class:`~skillkg_env.envs.template_env.TemplateSelectionEnv`
    (the task's KG neighbourhood with the priors, object positions at the start) plus the
    state: ``at [n_objects, n_targets]``, ``holding [n_objects]``, ``contains [n_objects,
    n_substances]`` (water, then the beverage slots), ``mixed [n_objects]`` and the static
    ``affordances [n_objects, n_affordances]``, all ``MultiBinary``. ``obs_mode="graph"``: the
    same state keys with the KG as ``spaces.Graph`` under ``"graph"``.

    ## Rewards
    The sum of ``info["reward_terms"]``: ``goal_reached`` (+1.0 on the step the goal first
    holds), ``invalid_action`` (-0.1 for a step whose preconditions fail), ``step`` (-0.01 every
    step); change them with ``reward_weights``.

    ## Success Conditions
    The task type's goal holds (e.g. Make_Drink: the cup contains the beverage and water, the
    content is mixed, the hand is empty). ``info["is_success"]``.

    ## Randomizations
    The task, drawn uniformly from the split with ``np_random`` (or
    ``reset(options={"task": "Make_Tea_b"})``); with physics execution, the world's
    randomisation (object poses, masses, frictions, position noise) from a seed drawn from
    ``np_random`` at reset.

    ## Episode End
    Terminated when the goal holds; truncated by the registration's time limit
    (``max_episode_steps=50``).

    ## Arguments
    As the template-selection envs (:mod:`skillkg_env.options`) with ``split="all"`` as the
    default (the 36 tasks); ``log_instances`` must stay ``False`` (an episode of primitives
    is not an execution of a stored template).

    ## Version History
    * v0: initial version (symbolic and physics execution).
    """

    ENV_ID: ClassVar[str] = "SkillKG/MakeDrinkPrimitives-v0"
    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, **kwargs: Any) -> None:
        self.options = options = parse_options(
            self.ENV_ID, kwargs, PRIMITIVE_WEIGHTS, defaults={"split": "all"}, allowed=ARGUMENTS
        )
        if options.log_instances:
            raise OptionError(
                f"{self.ENV_ID}: log_instances=True is not supported: a primitive episode does "
                "not execute a stored template; use a template-selection env to log instances"
            )
        self.render_mode = options.render_mode
        self.catalogue = catalogue = resolve_catalogue(options.catalogue)
        self.tasks = task_pool(catalogue, options.split, None, self.ENV_ID)
        self._owns_kb = isinstance(options.kb, str)  # opened from an address: closed here
        self.kb = resolve_kb(options.kb, catalogue, self.tasks, self.ENV_ID)
        self.layout = SceneLayout.from_catalogue(catalogue)
        self.model = SymbolicModel(catalogue)
        agent = catalogue.placeholders.get("agent")
        if agent is None:
            raise OptionError(f"{self.ENV_ID}: catalogue {catalogue.path} names no {{agent}}")
        self.grid = PrimitiveGrid(catalogue, self.layout, self.model, agent)
        priors = [p.name for p in catalogue.priors()]
        self.observer = KGObserver(
            self.kb,
            catalogue,
            self.layout,
            priors,
            options.k_hops,
            options.max_nodes,
            options.max_edges,
            instances=options.observe_instances,
        )
        executor = make_executor(
            options.execution, ExecutorContext(catalogue, self.kb, self.render_mode)
        )
        if not isinstance(executor, StepwiseExecutor):
            raise OptionError(
                f"{self.ENV_ID}: the {options.execution!r} executor cannot run one step at a "
                "time (it lacks begin(task, seed) and step(step))"
            )
        self.executor = executor
        self.frames = EpisodeFrames(self.ENV_ID, self.catalogue, self.layout, self.executor)
        self.action_space = spaces.MultiDiscrete(self.grid.nvec)
        state_spaces = self.grid.state_spaces()
        kg_spaces = (
            {"graph": self.observer.graph_space()}
            if options.obs_mode == "graph"
            else self.observer.dict_spaces()
        )
        self.observation_space = spaces.Dict({**kg_spaces, **state_spaces})
        self._views: dict[str, KGView] = {}
        self._task: Template | None = None
        self._state = None
        self._done = True
        self._steps = 0

    @property
    def task_names(self) -> tuple[str, ...]:
        """The tasks this environment samples."""
        return tuple(t.key for t in self.tasks)

    # ------------------------------------------------------------------ API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """Start an episode on a task in its initial state."""
        super().reset(seed=seed)
        task = choose_task(options, self.tasks, self.np_random, self.ENV_ID, self.options.split)
        self._task, self._done, self._steps = task, False, 0
        self._state = self.model.initial_state(task)
        self.executor.begin(task.name, seed=int(self.np_random.integers(2**31)))
        expert = [self.grid.encode(task, s) for s in ground_truth(self.catalogue, task)]
        info = {
            "task": task.key,
            "task_type": task.task_type,
            "action_mask": self.grid.mask(task, self._state),
            "expert_actions": [list(a) for a in expert if a is not None],
            "goal_unmet": list(self.model.unmet_goal(task, self._state)),
        }
        return self._observation(), info

    def step(self, action: Any) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        """Execute one primitive; an invalid one is penalised and changes nothing."""
        if self._task is None:
            raise RuntimeError(f"{self.ENV_ID}: call reset() before step()")
        if self._done:
            raise RuntimeError(f"{self.ENV_ID}: the goal was reached; call reset()")
        p, o, t = self._check_action(action)
        task = self._task
        step = self.grid.step_for(task, p, o, t)
        if step is None:
            reason = f"empty_slot: object slot {o} or target {t} holds nothing in {task.key}"
            described = f"action {[p, o, t]}"
        else:
            described = step.describe()
            reason = self.model.check(step, self._state)
            if reason is None:
                outcome = self.executor.step(step)
                reason = outcome.failure_reason if not outcome.success else None
                if reason is None:
                    self._state = self.model.apply(step, self._state)
        self._steps += 1
        unmet = self.model.unmet_goal(task, self._state)
        reached = not unmet
        terms = primitive_terms(reached, reason is not None, self.options.reward_weights)
        self._done = reached
        info = {
            "task": task.key,
            "task_type": task.task_type,
            "action": described,
            "valid": reason is None,
            "failure_reason": reason,
            "action_mask": self.grid.mask(task, self._state),
            "goal_unmet": list(unmet),
            "is_success": reached,
            "reward_terms": terms,
        }
        return self._observation(), total(terms), reached, False, info

    def action_mask(self) -> np.ndarray:
        """The flat mask of valid actions in the current state (see the class docstring)."""
        if self._task is None:
            raise RuntimeError(f"{self.ENV_ID}: call reset() first")
        return self.grid.mask(self._task, self._state)

    def render(self) -> np.ndarray | None:
        """An RGB picture of the state (``render_mode="rgb_array"``), else ``None``."""
        task = self._task or self.tasks[0]
        state = self._state or self.model.initial_state(task)
        return self.frames.frame(
            self.render_mode, task, state, True if self._done and self._task else None
        )

    def close(self) -> None:
        """Release the executor (and the knowledge base, if opened from an address)."""
        self.executor.close()
        if self._owns_kb:
            self.kb.close()

    # -------------------------------------------------------------- helpers
    def _check_action(self, action: Any) -> tuple[int, int, int]:
        nvec = self.grid.nvec
        array = np.asarray(action)
        if array.shape != (3,) or not np.issubdtype(array.dtype, np.integer):
            raise ValueError(
                f"{self.ENV_ID}: the action must be 3 integers (primitive, object, target) for "
                f"MultiDiscrete({nvec.tolist()}), got {action!r}"
            )
        if np.any(array < 0) or np.any(array >= nvec):
            names = ", ".join(f"{i}={a.key}" for i, a in enumerate(self.grid.primitives))
            raise ValueError(
                f"{self.ENV_ID}: action {array.tolist()} is out of range for "
                f"MultiDiscrete({nvec.tolist()}); primitives: {names}; objects 0..{nvec[1] - 1}, "
                f"targets 0..{nvec[2] - 1}"
            )
        return int(array[0]), int(array[1]), int(array[2])

    def _observation(self) -> dict[str, Any]:
        task = self._task
        view = self._views.get(task.key)
        if view is None:
            view = self._views[task.key] = self.observer.view(task, self.model.initial_state(task))
        kg = (
            {"graph": KGObserver.graph(view)}
            if self.options.obs_mode == "graph"
            else self.observer.arrays(view)
        )
        return {**kg, **self.grid.state_arrays(task, self._state)}
