"""Selection of the embedding agents' choice weights by leave-one-out on the prior templates.

:class:`agents.embedding.EmbeddingAgent` scores a prior for a new task by a weighted sum of
distances (task type, objects' relation-path neighbourhoods up to ``object_hops``, task nodes).
The weights are model selection, and the test templates must never be used for it. They are
chosen here on the knowledge base alone, by leave-one-out over its *prior templates* (the
templates that own an action sequence):

1. each prior ``p`` in turn (every template with a sequence, sub-task templates included,
   :func:`prior_templates`) plays a new task: the agent chooses among the candidate priors
   a new task gets (the top-level templates, :func:`candidate_priors`) less ``p``'s family
   (``p``, the templates it contains and those containing it, :func:`family`: they hold
   ``p``'s own sequence), seeing of ``p`` only what a new task carries, its task type and
   its objects (:func:`held_out_edges`: edges to its actions, sub-tasks and skill hidden);
2. the choice is correct when transferring the chosen prior to ``p``
   (:func:`kg.transfer.transfer`) reproduces ``p``'s own action sequence
   (:func:`kg.transfer.sequence_matches` against ``kb.action_sequence(p)``);
3. every setting of :func:`choice_grid` gets its leave-one-out accuracy; the best one is
   selected. Ties go to the earliest setting of the grid: the default first, then the
   simpler ones (fewer distance terms, shorter object paths).

The selection is deterministic: given the embeddings (fixed by the agent's seed), the same
knowledge base always selects the same weights.

On the make-drink knowledge base no top-level prior reproduces another, so only held-out
sub-task templates (which have objects but no task type) can be chosen correctly:
:attr:`ChoiceSelection.reachable` counts them, and the selection mostly informs the object
term. Ties (including all-zero tables) keep the default.

Residual, documented limitation: the embeddings are trained once on the whole knowledge base,
the held-out prior's sequence included, so its objects' own vectors have seen its actions
(retraining per fold would remove that but costs a training per prior). For the same reason the
task nodes' own-embedding term (``node_weight``) is not in the grid: a prior's node vector is
trained on its sequence edges, a new task's node has two edges, so leave-one-out would
validate a term that carries the answer for priors and noise for new tasks. It stays 0.

Example:
    >>> [w.as_dict() for w in choice_grid()][0]
    {'type_weight': 1.0, 'object_weight': 1.0, 'object_hops': 2, 'node_weight': 0.0}
    >>> len(choice_grid())
    13
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field

from kg.errors import StoreError
from kg.schema import Layer, layer_of
from kg.store import KnowledgeBase
from kg.transfer import sequence_matches, transfer

__all__ = [
    "DEFAULT_WEIGHTS",
    "METHOD",
    "ChoiceSelection",
    "ChoiceWeights",
    "ValidationRow",
    "candidate_priors",
    "choice_grid",
    "family",
    "held_out_edges",
    "leave_one_out",
    "prior_templates",
]

#: How the weights are selected, in words (for reports).
METHOD = (
    "leave-one-out on the knowledge base's prior templates (sub-task templates included): "
    "each plays a new task (seen by its task type and objects only) and chooses among the "
    "top-level priors other than itself and its containing/contained templates; a choice is "
    "correct when transferring it reproduces the held-out prior's own action sequence; ties "
    "keep the default; the test templates are not used"
)

#: The relations a new task carries: its task type and its objects.
NEW_TASK_RELATIONS: frozenset[str] = frozenset({"instanceof", "object"})

#: Layers of the tails a held-out prior hides: its actions and the skill its sequence shows.
HIDDEN_LAYERS: frozenset[Layer] = frozenset({Layer.ACTION, Layer.SKILL})


@dataclass(frozen=True)
class ChoiceWeights:
    """The weights of the embedding agents' prior-choice distance.

    Attributes:
        type_weight: Weight of the task-type (non-object neighbourhood) distance.
        object_weight: Weight of the objects' relation-path neighbourhood distance.
        object_hops: Longest relation path of the objects' neighbourhoods.
        node_weight: Weight of the distance between the task nodes' own embeddings.
    """

    type_weight: float = 1.0
    object_weight: float = 1.0
    object_hops: int = 2
    node_weight: float = 0.0

    def as_dict(self) -> dict[str, float | int]:
        """The weights as a plain dictionary (JSON-ready)."""
        return asdict(self)

    def complexity(self) -> tuple[int, int]:
        """``(active distance terms, object path length in use)``: smaller is simpler."""
        terms = sum(w > 0 for w in (self.type_weight, self.object_weight, self.node_weight))
        return terms, self.object_hops if self.object_weight > 0 else 0


#: The hand-set weights the agents used before selection (and still use unfitted).
DEFAULT_WEIGHTS = ChoiceWeights()


def choice_grid() -> tuple[ChoiceWeights, ...]:
    """The settings tried: the default first, then the others from the simplest.

    Only the ratio of ``type_weight`` to ``object_weight`` changes a choice, so the larger of
    the two is 1: type only; objects only; both at 1:1, 1:0.5 and 0.5:1; object paths of 0,
    1 and 2 hops wherever the object term is on. ``node_weight`` stays 0 (see the module
    docstring).

    Returns:
        13 distinct settings, ``DEFAULT_WEIGHTS`` first.
    """
    pairs = [(1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.5), (0.5, 1.0)]
    grid = {
        ChoiceWeights(t, o, hops if o > 0 else 0)
        for t, o in pairs
        for hops in (0, 1, 2)
    }  # fmt: skip
    others = sorted(grid - {DEFAULT_WEIGHTS}, key=lambda w: (*w.complexity(), -w.type_weight))
    return (DEFAULT_WEIGHTS, *others)


def prior_templates(kb: KnowledgeBase) -> list[str]:
    """The knowledge base's prior templates: task entities that own an action sequence, sorted.

    Sub-task templates (``Make_Coffee_a__Pour_Coffee_a.t``, the steps of a composite prior)
    own a sequence too and are included: they are the only priors some others can be
    transferred from.
    """
    return [
        entity.name
        for entity in kb.entities(Layer.TASK)
        if kb.neighbours(entity.name, "start")
    ]  # fmt: skip


def _contained(kb: KnowledgeBase, template: str) -> list[str]:
    """The task templates ``template`` contains (its sub-tasks)."""
    return [t for t in kb.neighbours(template, "contain") if layer_of(t) is Layer.TASK]


def candidate_priors(kb: KnowledgeBase) -> list[str]:
    """The top-level prior templates (contained in no other), sorted.

    These are what a new task chooses among (on make-drink: the catalogue's nine priors).
    """
    templates = prior_templates(kb)
    inner = {sub for t in templates for sub in _contained(kb, t)}
    return [t for t in templates if t not in inner]


def family(kb: KnowledgeBase, template: str) -> set[str]:
    """``template``, the templates it contains and those containing it (transitively)."""
    templates = prior_templates(kb)
    down = {t: set(_contained(kb, t)) for t in templates}
    up: dict[str, set[str]] = {}
    for parent, subs in down.items():
        for sub in subs:
            up.setdefault(sub, set()).add(parent)
    out = {template}
    for links in (down, up):
        frontier = [template]
        while frontier:
            for nxt in links.get(frontier.pop(), ()):
                if nxt not in out:
                    out.add(nxt)
                    frontier.append(nxt)
    return out


def held_out_edges(kb: KnowledgeBase, prior: str) -> list[tuple[str, str]]:
    """The out-edges of a prior that a new task would also have (its type and objects).

    Only ``instanceof`` and ``object`` edges are kept, and of those not the ones to an action
    or skill: the edges to its actions and sub-tasks (``contain``, ``start``, ``end``) and to
    the skill its sequence demonstrates (``instanceof`` a ``.s`` skill) describe the very
    sequence leave-one-out must predict.
    """
    return [
        (rel, tail)
        for rel, tail in kb.out_edges(prior)
        if rel in NEW_TASK_RELATIONS and layer_of(tail) not in HIDDEN_LAYERS
    ]


@dataclass(frozen=True)
class ValidationRow:
    """The leave-one-out result of one setting.

    Attributes:
        weights: The setting.
        correct: Priors whose chosen prior reproduces their sequence.
        total: Priors held out.
        choices: Held-out prior -> the prior chosen for it.
    """

    weights: ChoiceWeights
    correct: int
    total: int
    choices: dict[str, str] = field(default_factory=dict)

    @property
    def accuracy(self) -> float:
        """Share of the held-out priors chosen correctly (0 when none was held out)."""
        return self.correct / self.total if self.total else 0.0

    def as_dict(self) -> dict[str, object]:
        """JSON-ready form."""
        return {
            **self.weights.as_dict(),
            "correct": self.correct,
            "total": self.total,
            "accuracy": self.accuracy,
            "choices": dict(self.choices),
        }


@dataclass(frozen=True)
class ChoiceSelection:
    """The selected weights and the leave-one-out table they were selected by.

    Attributes:
        selected: The setting with the best leave-one-out accuracy (ties: earliest in grid).
        rows: One row per setting, in grid order.
        priors: The priors held out in turn.
        candidates: The candidate priors (each held-out prior's family left out).
        reachable: Held-out priors that some candidate reproduces (the best possible
            ``correct``).
    """

    selected: ChoiceWeights
    rows: tuple[ValidationRow, ...]
    priors: tuple[str, ...]
    candidates: tuple[str, ...] = ()
    reachable: int = 0

    @property
    def accuracy(self) -> float:
        """Leave-one-out accuracy of the selected setting."""
        return next(r.accuracy for r in self.rows if r.weights == self.selected)

    def as_dict(self) -> dict[str, object]:
        """JSON-ready form (for benchmark reports)."""
        return {
            "method": METHOD,
            "selected": self.selected.as_dict(),
            "selected_accuracy": self.accuracy,
            "priors": list(self.priors),
            "candidates": list(self.candidates),
            "reachable": self.reachable,
            "table": [row.as_dict() for row in self.rows],
        }


#: ``(held-out prior, candidate priors, weights) -> one score per candidate`` (higher: better).
Scorer = Callable[[str, Sequence[str], ChoiceWeights], list[float]]


def _best(candidates: Sequence[str], scores: Sequence[float]) -> str:
    """The best-scoring candidate; ties go to the first (as :meth:`agents.base.Agent.choose`)."""
    best = max(range(len(candidates)), key=lambda i: (scores[i], -i))
    return candidates[best]


def leave_one_out(
    kb: KnowledgeBase,
    scorer: Scorer,
    priors: Sequence[str] | None = None,
    grid: Sequence[ChoiceWeights] | None = None,
    candidates: Sequence[str] | None = None,
) -> ChoiceSelection:
    """Select the choice weights by leave-one-out accuracy on the prior templates.

    Args:
        kb: The knowledge base (it holds the priors' action sequences).
        scorer: Scores the candidates for a held-out prior under given weights; it must look
            at the held-out prior as a new task (:func:`held_out_edges`).
        priors: The priors to hold out in turn (default :func:`prior_templates`).
        grid: The settings to try, in tie-break order (default :func:`choice_grid`).
        candidates: The priors to choose among (default :func:`candidate_priors`); each
            held-out prior's :func:`family` is left out of them.

    Returns:
        The selection. A held-out prior left without candidates is skipped; with none left
        nothing is validated and the first setting of the grid is kept (``total`` 0).

    Raises:
        ValueError: If the grid is empty.
    """
    priors = tuple(prior_templates(kb) if priors is None else priors)
    pool = tuple(candidate_priors(kb) if candidates is None else candidates)
    grid = tuple(choice_grid() if grid is None else grid)
    if not grid:
        raise ValueError("the grid of choice weights is empty")
    options = {p: [c for c in pool if c not in family(kb, p)] for p in priors}
    options = {p: cands for p, cands in options.items() if cands}
    truth = {p: kb.action_sequence(p) for p in options}
    judged: dict[tuple[str, str], bool] = {}

    def reproduces(chosen: str, held_out: str) -> bool:
        key = (chosen, held_out)
        if key not in judged:
            try:
                judged[key] = sequence_matches(transfer(kb, chosen, held_out), truth[held_out])
            except StoreError:  # e.g. the object counts differ: the transfer fails
                judged[key] = False
        return judged[key]

    reachable = sum(any(reproduces(c, p) for c in cands) for p, cands in options.items())
    rows = []
    for weights in grid:
        choices = {}
        for held_out, cands in options.items():
            choices[held_out] = _best(cands, scorer(held_out, cands, weights))
        correct = sum(reproduces(chosen, p) for p, chosen in choices.items())
        rows.append(ValidationRow(weights, correct, len(choices), choices))
    best = max(range(len(rows)), key=lambda i: (rows[i].correct, -i))
    return ChoiceSelection(rows[best].weights, tuple(rows), tuple(options), pool, reachable)
