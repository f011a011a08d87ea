"""Template-selection environments: choose the prior whose transfer solves a new task.

One episode is one task (paper, section 6.2): the agent sees the task's knowledge-graph
neighbourhood, picks one of the prior templates, the environment transfers the prior's action
sequence to the task's objects (:func:`kg.transfer.transfer`), executes it and ends the episode.
One class, registered four times (:mod:`skillkg_env`): the variants differ only in the task
type they sample, given by the registration's ``kwargs`` as Gymnasium does for its own
variants.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from kg.errors import StoreError
from kg.makedrink.model import Template
from kg.makedrink.rules import ground_truth
from kg.store.base import ActionStep
from kg.transfer import sequence_matches, transfer
from skillkg_env.envs.common import choose_task, episode_parameters, log_episode
from skillkg_env.envs.render import EpisodeFrames
from skillkg_env.execution import ExecutionResult, ExecutorContext, SymbolicModel, make_executor
from skillkg_env.observation import KGObserver, KGView, SceneLayout
from skillkg_env.options import (
    OptionError,
    parse_options,
    resolve_catalogue,
    resolve_kb,
    task_pool,
)
from skillkg_env.rewards import TEMPLATE_WEIGHTS, template_terms, total

#: The id of the variant over every task type (the class's default).
ALL_TASKS_ID = "SkillKG/AllTasks-v0"


class TemplateSelectionEnv(gym.Env):
    """Choose a prior template for a make-drink task; the transferred sequence is executed.

    ## Description
    The robot gets a new task (e.g. ``Pour_Coffee_e``: pour coffee e into the cup) and the
    knowledge base of section 6.2 of the paper: ontology, the prior templates with their action
    sequences and the test tasks' nodes only (never their sequences). It picks one prior; the
    prior's sequence is transferred to the task's objects and executed from the task's initial
    state. Object labels and positions are given (four fixed areas, no perception).

    Four registered variants, by the task type they sample (with the packaged catalogue):

    ========================== ============== ===================================================
    id                         ``task_type``  tasks (``split="test"`` / ``"train"`` / ``"all"``)
    ========================== ============== ===================================================
    ``SkillKG/Pour-v0``        ``Pour_Drink`` 9 / 3 / 12: put a beverage into the cup
    ``SkillKG/Stir-v0``        ``Stir_Drink`` 9 / 3 / 12: mix the drink already in the cup (the
                                              beverage poured, hot water added for a dry one)
    ``SkillKG/MakeDrink-v0``   ``Make_Drink`` 9 / 3 / 12: beverage into the cup, hot water, mix
    ``SkillKG/AllTasks-v0``    ``None``       27 / 9 / 36: the paper's skill-transfer benchmark
    ========================== ============== ===================================================

    ## Action Space
    ``Discrete(n_priors)`` (9 with the packaged catalogue): the index of a prior template in
    catalogue order (``env.unwrapped.candidate_names``). Every id offers all priors, whatever
    the task type.

    ## Observation Space
    The task's ``k_hops`` neighbourhood plus the candidate priors (see
    :mod:`skillkg_env.observation`). ``obs_mode="dict"`` (default; SB3 ``MultiInputPolicy``):
    ``node_features [max_nodes, F]`` float32 (F = 15 + n_priors = 24), ``node_mask
    [max_nodes]``, ``node_id [max_nodes]`` (entity index in the KB's sorted names, -1:
    padding or new), ``edge_index [2, max_edges]`` (head, tail), ``edge_type [max_edges]``
    (relation id), ``edge_mask [max_edges]``, ``task_index [1]`` (always 0), ``task_type
    [n_task_types]`` one-hot, ``candidate_index [n_priors]`` (node of each prior, -1 if
    absent), ``candidate_mask [n_priors]``, ``object_index [n_objects]``, ``object_positions
    [n_objects, 2]`` (m), ``object_mask [n_objects]``, ``area_positions [n_areas, 2]`` (m);
    object slots are cup, kettle, spoon, then the task's beverage(s) (4 slots, 4 areas with
    the packaged catalogue). ``obs_mode="graph"``: a ``spaces.Graph`` instance with the same
    node features and relation-id edges. ``info["node_names"]`` names the nodes.

    ## Rewards
    The sum of ``info["reward_terms"]``: ``execution_success`` (weight 1.0) and
    ``sequence_correct`` (weight 0.0); change them with ``reward_weights``.

    ## Success Conditions
    Execution succeeds when every transferred step's preconditions hold in turn and the task
    type's goal holds at the end (symbolic execution: the knowledge's pre- and postconditions;
    physics execution: the MuJoCo state). ``info["is_success"]``. The goals: Pour_Drink, the
    cup contains the beverage and the hand is empty; Stir_Drink, the cup's content is mixed and
    the hand is empty; Make_Drink, the cup contains the beverage and water, its content is mixed
    and the hand is empty.

    ## Randomizations
    The task, drawn uniformly from the split's tasks of the variant's task type with
    ``np_random`` (or fixed with ``reset(options={"task": "Pour_Coffee_e"})``). Symbolic
    execution is deterministic. Physics execution draws a trial seed from ``np_random`` at
    each step: object poses within their areas, small mass and friction changes, noise on the
    given object positions (:class:`skillkg_env.sim.world.Randomization`); the same reset seed
    and action give the same simulation.

    ## Episode End
    Terminated after the one step (``terminated=True``); never truncated.

    ## Arguments
    Set by the registration: ``task_type`` (the task type sampled, ``None``: all) and
    ``env_id`` (the id named in errors). Given to ``gymnasium.make``:
    ``split`` (``"test"`` default: the test templates; ``"train"``: the priors, for which the
    right answer includes the task's own template, which is among the candidates; ``"all"``),
    ``obs_mode``, ``execution`` (``"symbolic"`` default, or ``"physics"``: MuJoCo), ``kb``,
    ``catalogue``, ``log_instances``, ``observe_instances``, ``render_mode`` (``None``,
    ``"rgb_array"``), ``k_hops`` (2), ``max_nodes`` (128), ``max_edges`` (512),
    ``reward_weights``; see :mod:`skillkg_env.options`.

    ## Version History
    * v0: initial version (symbolic and physics execution; the four variants one class
      registered with ``kwargs``).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(
        self, task_type: str | None = None, env_id: str = ALL_TASKS_ID, **kwargs: Any
    ) -> None:
        if not isinstance(env_id, str):
            raise OptionError(f"env_id must be the environment's id (a str), got {env_id!r}")
        if task_type is not None and not isinstance(task_type, str):
            raise OptionError(f"{env_id}: task_type must be a task type name or None")
        self.env_id, self.task_type = env_id, task_type
        self.options = options = parse_options(env_id, kwargs, TEMPLATE_WEIGHTS)
        self.render_mode = options.render_mode
        self.catalogue = resolve_catalogue(options.catalogue)
        self.tasks = task_pool(self.catalogue, options.split, task_type, env_id)
        self.candidates: tuple[Template, ...] = tuple(self.catalogue.priors())
        if not self.candidates:
            raise OptionError(f"{self.env_id}: catalogue {self.catalogue.path} has no prior")
        self._owns_kb = isinstance(options.kb, str)  # opened from an address: closed here
        self.kb = resolve_kb(options.kb, self.catalogue, self.tasks, self.env_id)
        self.layout = SceneLayout.from_catalogue(self.catalogue)
        self.model = SymbolicModel(self.catalogue)
        self.observer = KGObserver(
            self.kb,
            self.catalogue,
            self.layout,
            [c.name for c in self.candidates],
            options.k_hops,
            options.max_nodes,
            options.max_edges,
            instances=options.observe_instances,
        )
        context = ExecutorContext(self.catalogue, self.kb, self.render_mode)
        self.executor = make_executor(options.execution, context)
        self.frames = EpisodeFrames(self.env_id, self.catalogue, self.layout, self.executor)
        self.action_space = spaces.Discrete(len(self.candidates))
        self.observation_space = (
            self.observer.graph_space()
            if options.obs_mode == "graph"
            else spaces.Dict(self.observer.dict_spaces())
        )
        self._views: dict[str, KGView] = {}
        self._truths: dict[str, tuple[list[ActionStep], list[str]]] = {}
        self._transfers: dict[tuple[str, str], tuple[list[ActionStep], list[str], str | None]] = {}
        self._task: Template | None = None
        self._state = None
        self._outcome: bool | None = None
        self._done = True
        self._seed: int | None = None
        self._trial_seed = 0
        self._episode = -1

    @property
    def candidate_names(self) -> tuple[str, ...]:
        """The prior template chosen by each action, in action order."""
        return tuple(c.key for c in self.candidates)

    @property
    def task_names(self) -> tuple[str, ...]:
        """The tasks this environment samples."""
        return tuple(t.key for t in self.tasks)

    def correct_actions(self, task: str) -> tuple[int, ...]:
        """The actions whose prior transfers to ``task``'s ground-truth sequence, in order.

        The oracle of the benchmarks' bounds and of tests (it reads the ground truth, so an
        agent must not call it); nothing is executed.

        Raises:
            KeyError: If the catalogue has no template ``task``.
        """
        template = self.catalogue.template(task)
        truth, _ = self._truth(template)
        correct = []
        for action, prior in enumerate(self.candidates):
            predicted, _, failure = self._transfer(prior, template)
            if failure is None and sequence_matches(predicted, truth):
                correct.append(action)
        return tuple(correct)

    # ------------------------------------------------------------------ API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Start an episode on a new task (see the class docstring)."""
        super().reset(seed=seed)
        if seed is not None:
            self._seed, self._episode = seed, 0
        else:
            self._episode += 1
        task = choose_task(options, self.tasks, self.np_random, self.env_id, self.options.split)
        self._task, self._done, self._outcome = task, False, None
        self._state = self.model.initial_state(task)
        self._trial_seed = int(self.np_random.integers(2**31))
        begin = getattr(self.executor, "begin", None)
        if self.render_mode is not None and begin is not None:
            begin(task.name, seed=self._trial_seed)  # the first frame shows the trial's world
        view = self._view(task)
        info = {
            "task": task.key,
            "task_type": task.task_type,
            "objects": self._positions(task),
            "node_names": view.nodes,
            "dropped_nodes": view.dropped_nodes,
            "dropped_edges": view.dropped_edges,
        }
        return self._observation(view), info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """Transfer the chosen prior to the task, execute it and end the episode."""
        if self._task is None:
            raise RuntimeError(f"{self.env_id}: call reset() before step()")
        if self._done:
            raise RuntimeError(f"{self.env_id}: the episode is over (one step); call reset()")
        prior = self.candidates[self._action_index(action)]
        task = self._task
        seed = self._trial_seed
        predicted, described, failure = self._transfer(prior, task)
        truth, truth_described = self._truth(task)
        correct = failure is None and sequence_matches(predicted, truth)
        if failure is None:
            result = self.executor.execute(task.name, predicted, seed=seed)
        else:
            result = ExecutionResult(False, failure, (), 0.0, 0.0)
        terms = template_terms(result.success, correct, self.options.reward_weights)
        view = self._view(task)
        info: dict[str, Any] = {
            "task": task.key,
            "task_type": task.task_type,
            "chosen_template": prior.key,
            "predicted_sequence": list(described),
            "ground_truth_sequence": list(truth_described),
            "sequence_correct": correct,
            "execution_success": result.success,
            "is_success": result.success,
            "failure_reason": result.failure_reason,
            "step_outcomes": [o.as_dict() for o in result.steps],
            "goal_checks": [c.as_dict() for c in result.checks],
            "decided_by": list(result.decided_by),
            "execution_success_measured": result.success_measured,
            "sim_time_s": result.sim_time_s,
            "reward_terms": terms,
        }
        if self.options.log_instances:
            params = episode_parameters(task, self._seed, self._episode, self._positions(task))
            record = log_episode(
                self.kb, prior.name, params, result, correct, self.options.execution
            )
            info["instance"] = record.name
            if self.observer.instances:  # the new instance is part of the neighbourhood
                self._views.clear()
                view = self._view(task)
        if result.final_state is not None:
            self._state = result.final_state
        self._outcome, self._done = result.success, True
        return self._observation(view), total(terms), True, False, info

    def render(self) -> np.ndarray | None:
        """An RGB picture of the state (``render_mode="rgb_array"``), else ``None``."""
        task = self._task or self.tasks[0]
        state = self._state or self.model.initial_state(task)
        return self.frames.frame(self.render_mode, task, state, self._outcome)

    def close(self) -> None:
        """Release the executor (and the knowledge base, if opened from an address)."""
        self.executor.close()
        if self._owns_kb:
            self.kb.close()

    def refresh(self) -> None:
        """Forget the cached observations and transfers.

        The environment caches each task's observed neighbourhood and each (prior, task)
        transfer (logging an instance changes neither, unless ``observe_instances=True``, when
        the environment refreshes the view itself). Call this after changing the knowledge
        base from outside the environment.
        """
        self._views.clear()
        self._transfers.clear()

    # -------------------------------------------------------------- helpers
    def _action_index(self, action: Any) -> int:
        if isinstance(action, np.ndarray) and action.size == 1:
            action = action.reshape(()).item()
        n = len(self.candidates)
        if isinstance(action, (bool, np.bool_)) or not isinstance(action, (int, np.integer)):
            raise ValueError(
                f"{self.env_id}: the action must be an integer in 0..{n - 1} (a prior's index), "
                f"got {action!r}"
            )
        if not 0 <= action < n:
            choices = ", ".join(f"{i}={c.key}" for i, c in enumerate(self.candidates))
            raise ValueError(
                f"{self.env_id}: action {int(action)} is out of range for Discrete({n}); "
                f"use 0..{n - 1}: {choices}"
            )
        return int(action)

    def _view(self, task: Template) -> KGView:
        view = self._views.get(task.key)
        if view is None:
            view = self._views[task.key] = self.observer.view(task, self.model.initial_state(task))
        return view

    def _truth(self, task: Template) -> tuple[list[ActionStep], list[str]]:
        if task.key not in self._truths:
            steps = ground_truth(self.catalogue, task)
            self._truths[task.key] = (steps, [s.describe() for s in steps])
        return self._truths[task.key]

    def _transfer(
        self, prior: Template, task: Template
    ) -> tuple[list[ActionStep], list[str], str | None]:
        key = (prior.key, task.key)
        if key not in self._transfers:
            try:
                steps = transfer(self.kb, prior.name, task.name)
            except StoreError as error:
                self._transfers[key] = ([], [], f"transfer_failed: {error}")
            else:
                self._transfers[key] = (steps, [s.describe() for s in steps], None)
        return self._transfers[key]

    def _observation(self, view: KGView) -> Any:
        if self.options.obs_mode == "graph":
            return KGObserver.graph(view)
        return self.observer.arrays(view)

    def _positions(self, task: Template) -> dict[str, list[float]]:
        state = self.model.initial_state(task)
        placed = {o: self.layout.locate(state, o) for o in self.layout.objects(task) if o}
        return {name: list(xy) for name, xy in placed.items() if xy is not None}
