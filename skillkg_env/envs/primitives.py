"""The primitive-level action grid and state encoding of ``SkillKG/MakeDrinkPrimitives-v0``.

An action is ``(primitive, object, target)``: the primitive (catalogue order: pick, place,
pour, scoop, stir, dip, swirl), the object slot it handles (cup, kettle, spoon, then the
task's beverage(s)) and the complement target (the areas, then the object slots). The
complement relation follows from the primitive: its only one, or, where it has several
(``place``: ``on`` / ``in``), the first whose affordance conditions on the target hold
(``on`` an area, ``in`` the cup). The subject is the catalogue's agent (``ur5.i``).

The flat mask of valid actions has one entry per combination, at index
``(primitive * n_objects + object) * n_targets + target`` (``numpy.ravel_multi_index``): 1
where the step's preconditions hold in the current state.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from gymnasium import spaces

from kg.makedrink.model import ActionSpec, Catalogue, Template
from kg.makedrink.predicates import Literal, State, holds
from kg.schema import template_action_name
from kg.store.base import ActionStep
from kg.transfer import hashed_identifier
from skillkg_env.execution import SymbolicModel
from skillkg_env.observation import SceneLayout

#: Remembered masks before the memory is cleared (each 224 bytes with the packaged catalogue).
_MASK_CACHE = 4096


@dataclass(frozen=True)
class TaskGrid:
    """Every action combination of one task, bound to entities and split into checks.

    Attributes:
        task: The task.
        objects: The entity in each object slot (``None``: unused slot).
        targets: The entity of each target (areas, then object slots).
        steps: One step per flat index (``None``: a slot without an object).
        static_ok: Whether the combination passes its static checks (affordances, complement).
        dynamic: The remaining (state-dependent) preconditions of each combination.
        bindings: The role bindings of each combination.
    """

    task: Template
    objects: tuple[str | None, ...]
    targets: tuple[str | None, ...]
    steps: tuple[ActionStep | None, ...]
    static_ok: np.ndarray
    dynamic: tuple[tuple[Literal, ...], ...]
    bindings: tuple[dict[str, str], ...]


class PrimitiveGrid:
    """Builds the action grid and the state arrays for a catalogue.

    Args:
        catalogue: The make-drink knowledge.
        layout: Its scene layout.
        model: The symbolic model (initial states, step resolution).
        agent: The subject of every step.
    """

    def __init__(
        self, catalogue: Catalogue, layout: SceneLayout, model: SymbolicModel, agent: str
    ) -> None:
        self.layout, self.model, self.agent = layout, model, agent
        self.primitives: tuple[ActionSpec, ...] = tuple(catalogue.actions.values())
        self.affordances = tuple(catalogue.affordances)
        self.nvec = np.array(
            [len(self.primitives), layout.n_objects, len(layout.areas) + layout.n_objects],
            np.int64,
        )
        self._grids: dict[str, TaskGrid] = {}
        self._masks: dict[tuple, np.ndarray] = {}

    @property
    def size(self) -> int:
        """The number of action combinations."""
        return int(np.prod(self.nvec))

    def step_for(self, task: Template, p: int, o: int, t: int) -> ActionStep | None:
        """The step of action ``(p, o, t)`` for a task (``None``: empty object or target slot)."""
        grid = self.grid(task)
        return grid.steps[int(np.ravel_multi_index((p, o, t), self.nvec))]

    def grid(self, task: Template) -> TaskGrid:
        """The task's bound action grid (cached)."""
        found = self._grids.get(task.key)
        if found is None:
            found = self._grids[task.key] = self._build(task)
        return found

    def _relation(self, action: ActionSpec, target: str, state: State) -> str:
        for relation in action.complements:
            pre, _ = action.conditions(relation)
            static = [
                lit
                for lit in pre
                if lit.predicate == "affords" and lit.args and lit.args[0] == "?complement"
            ]
            if all(holds(lit, state, {"?complement": target}) for lit in static):
                return relation
        return action.complements[0]

    def _build(self, task: Template) -> TaskGrid:
        objects = self.layout.objects(task)
        targets = (*self.layout.areas, *objects)
        state = self.model.initial_state(task)
        steps, static_ok, dynamic, bindings = [], [], [], []
        for p, action in enumerate(self.primitives):
            for o, obj in enumerate(objects):
                for t, target in enumerate(targets):
                    if obj is None or target is None:
                        steps.append(None)
                        static_ok.append(False)
                        dynamic.append(())
                        bindings.append({})
                        continue
                    relation = self._relation(action, target, state)
                    name = template_action_name(
                        action.name, hashed_identifier("primitive", task.key, p, o, t)
                    )
                    step = ActionStep(name, action.name, self.agent, obj, ((relation, target),))
                    resolved = self.model.resolve(step)
                    bound = dict(resolved.bindings)
                    static = [lit for lit in resolved.pre if lit.predicate == "affords"]
                    ok = resolved.reason is None and all(holds(x, state, bound) for x in static)
                    steps.append(step)
                    static_ok.append(ok)
                    dynamic.append(tuple(x for x in resolved.pre if x.predicate != "affords"))
                    bindings.append(bound)
        return TaskGrid(
            task,
            objects,
            targets,
            tuple(steps),
            np.array(static_ok, bool),
            tuple(dynamic),
            tuple(bindings),
        )

    def mask(self, task: Template, state: State) -> np.ndarray:
        """The flat mask of actions whose preconditions hold in ``state`` (``int8``, a copy).

        Masks are remembered per (task, state): episodes revisit the same few states.
        """
        key = (task.key, state.facts)
        mask = self._masks.get(key)
        if mask is None:
            grid = self.grid(task)
            mask = np.zeros(self.size, np.int8)
            for i in np.flatnonzero(grid.static_ok):
                bound = grid.bindings[i]
                if all(holds(lit, state, bound) for lit in grid.dynamic[i]):
                    mask[i] = 1
            if len(self._masks) >= _MASK_CACHE:
                self._masks.clear()
            self._masks[key] = mask
        return mask.copy()

    def encode(self, task: Template, step: ActionStep) -> tuple[int, int, int] | None:
        """The action that gives ``step`` for ``task`` (``None`` if the grid cannot express it)."""
        grid = self.grid(task)
        for i, candidate in enumerate(grid.steps):
            if candidate is not None and candidate.signature == step.signature:
                return tuple(int(v) for v in np.unravel_index(i, self.nvec))
        return None

    # ------------------------------------------------------------ state arrays
    def state_spaces(self) -> dict[str, spaces.Space]:
        """The spaces of the state part of the observation."""
        o, t = int(self.nvec[1]), int(self.nvec[2])
        s = len(self.layout.substances) + self.layout.n_beverages
        return {
            "at": spaces.MultiBinary((o, t)),
            "holding": spaces.MultiBinary(o),
            "contains": spaces.MultiBinary((o, s)),
            "mixed": spaces.MultiBinary(o),
            "affordances": spaces.MultiBinary((o, len(self.affordances))),
        }

    def state_arrays(self, task: Template, state: State) -> dict[str, np.ndarray]:
        """Encode a state as the arrays of :meth:`state_spaces`.

        ``at[object, target]``, ``holding[object]``, ``contains[object, substance]``
        (substances: water, then the beverage slots), ``mixed[object]`` and the objects' static
        ``affordances[object, affordance]``.
        """
        grid = self.grid(task)
        obj = {name: i for i, name in enumerate(grid.objects) if name is not None}
        tgt = {name: i for i, name in enumerate(grid.targets) if name is not None}
        beverages = grid.objects[len(self.layout.tools) :]
        substances: Sequence[str | None] = (*self.layout.substances, *beverages)
        sub = {name: i for i, name in enumerate(substances) if name is not None}
        arrays = {k: np.zeros(v.shape, np.int8) for k, v in self.state_spaces().items()}
        for fact in state.facts:
            kind, args = fact[0], fact[1:]
            if kind == "at" and args[0] in obj and args[1] in tgt:
                arrays["at"][obj[args[0]], tgt[args[1]]] = 1
            elif kind == "holding" and args[0] in obj:
                arrays["holding"][obj[args[0]]] = 1
            elif kind == "contains" and args[0] in obj and args[1] in sub:
                arrays["contains"][obj[args[0]], sub[args[1]]] = 1
            elif kind == "mixed" and args[0] in obj:
                arrays["mixed"][obj[args[0]]] = 1
        for name, i in obj.items():
            for a, affordance in enumerate(self.affordances):
                if affordance in state.affordances.get(name, ()):
                    arrays["affordances"][i, a] = 1
        return arrays
