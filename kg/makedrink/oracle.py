"""Upper bound and a naive baseline of object-centred skill transfer on the make-drink tasks.

For every test template, a prior *solves* it when the prior's ground-truth sequence,
transferred to the test's objects (:mod:`kg.transfer`), equals the test's ground truth. The
**oracle bound** is the fraction of tests some prior solves: the best accuracy any
template-selection agent can reach. The **category baseline** picks, among the priors of the
test's task type, the first whose beverage has the test beverage's category (the first prior
of the type when none has): it shows that the category alone misleads (``coffee_c`` is a tea
bag, ``milk_e`` a soda can).

Example:
    >>> from kg.makedrink import load_catalogue
    >>> result = oracle_bound(load_catalogue())
    >>> result.bound, round(result.category_baseline, 3)
    (1.0, 0.444)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from kg.makedrink.model import Catalogue, Template
from kg.makedrink.rules import ground_truth
from kg.store.base import ActionStep
from kg.transfer import object_mapping, sequence_matches, substitute_steps, transfer_names


@dataclass(frozen=True)
class TestOutcome:
    """What the priors can do for one test template.

    Attributes:
        template: The test template, e.g. ``Pour_Coffee_e``.
        task_type: Its task type.
        solvers: The priors whose transfer gives the ground truth, in catalogue order.
        best: The prior an ideal agent picks: the first solver of the same task type, else the
            first solver, else ``None``.
        category_choice: The prior the category baseline picks.
        category_correct: Whether that prior solves the test.
    """

    __test__ = False  # not a pytest class

    template: str
    task_type: str
    solvers: tuple[str, ...]
    best: str | None
    category_choice: str | None
    category_correct: bool


@dataclass(frozen=True)
class OracleResult:
    """The oracle bound and the category baseline over a catalogue's tests.

    Attributes:
        bound: Fraction of tests some prior solves.
        per_task_type: The bound per task type.
        category_baseline: Accuracy of the category baseline.
        category_per_task_type: Its accuracy per task type.
        outcomes: Per test, in catalogue order.
    """

    bound: float
    per_task_type: Mapping[str, float]
    category_baseline: float
    category_per_task_type: Mapping[str, float]
    outcomes: tuple[TestOutcome, ...]

    @property
    def best_prior(self) -> dict[str, str | None]:
        """Each test template's best prior."""
        return {o.template: o.best for o in self.outcomes}


def transferred(catalogue: Catalogue, prior: Template, test: Template) -> list[ActionStep] | None:
    """The prior's ground truth transferred to the test's beverages (``None``: counts differ)."""
    if len(prior.beverages) != len(test.beverages):
        return None
    mapping = object_mapping(
        [f"{b}.o" for b in prior.beverages], [f"{b}.o" for b in test.beverages]
    )
    return substitute_steps(
        ground_truth(catalogue, prior), mapping, transfer_names(prior.name, test.name)
    )


def solves(catalogue: Catalogue, prior: Template, test: Template) -> bool:
    """Whether transferring ``prior`` to ``test`` gives the test's ground truth."""
    steps = transferred(catalogue, prior, test)
    return steps is not None and sequence_matches(steps, ground_truth(catalogue, test))


def category_choice(catalogue: Catalogue, test: Template) -> Template | None:
    """The category baseline's prior for a test (``None`` if its task type has no prior)."""
    priors = catalogue.priors(test.task_type)
    category = catalogue.beverages[test.beverages[0]].category
    same = [p for p in priors if catalogue.beverages[p.beverages[0]].category == category]
    return (same or priors or [None])[0]


def _fraction(flags: list[bool]) -> float:
    return sum(flags) / len(flags) if flags else 0.0


def oracle_bound(catalogue: Catalogue) -> OracleResult:
    """Compute the oracle bound and the category baseline (see the module docstring)."""
    priors = catalogue.priors()
    outcomes = []
    for test in catalogue.tests():
        solvers = tuple(p.key for p in priors if solves(catalogue, p, test))
        same_type = [k for k in solvers if catalogue.templates[k].task_type == test.task_type]
        choice = category_choice(catalogue, test)
        outcomes.append(
            TestOutcome(
                template=test.key,
                task_type=test.task_type,
                solvers=solvers,
                best=(same_type or list(solvers) or [None])[0],
                category_choice=choice.key if choice else None,
                category_correct=choice is not None and choice.key in solvers,
            )
        )
    types = list(dict.fromkeys(o.task_type for o in outcomes))
    return OracleResult(
        bound=_fraction([bool(o.solvers) for o in outcomes]),
        per_task_type={
            t: _fraction([bool(o.solvers) for o in outcomes if o.task_type == t]) for t in types
        },
        category_baseline=_fraction([o.category_correct for o in outcomes]),
        category_per_task_type={
            t: _fraction([o.category_correct for o in outcomes if o.task_type == t]) for t in types
        },
        outcomes=tuple(outcomes),
    )


def category_baseline(catalogue: Catalogue) -> float:
    """Accuracy of choosing the same-category prior of the test's task type."""
    return oracle_bound(catalogue).category_baseline
