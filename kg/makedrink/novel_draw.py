"""Drawing the new beverages of a novel-object catalogue (used by :mod:`kg.makedrink.novel`).

A :class:`Draft` is a beverage with every attribute drawn and its test templates found; the
level then decides which attribute edges the graph leaves out and how the beverage is
labelled and described (:func:`finish`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from kg.makedrink.model import Beverage, Catalogue, Template
from kg.makedrink.physical import draw_size, package_mass, rounded_mass
from kg.makedrink.rules import NoRuleError, ground_truth, plan_for, template_name
from kg.makedrink.vocabulary import Vocabulary
from kg.store.base import ActionStep, signatures
from kg.transfer import object_mapping, substitute_steps, transfer_names

RGBA = tuple[float, float, float, float]
_PROBE_COLOUR: RGBA = (0.0, 0.0, 0.0, 1.0)  # of the stand-in beverages that score a decoy


@dataclass(frozen=True)
class Draft:
    """A new beverage before the level's labelling.

    Attributes:
        beverage: The beverage (label and description still empty).
        variety: Its variety (the key is ``<category>_<variety>``).
        tests: Its test templates, one per task type a rule covers.
        decoy: The prior beverage its category, material and colour copy (distractors).
    """

    beverage: Beverage
    variety: str
    tests: tuple[Template, ...]
    decoy: str | None = None


class Drawer:
    """Draws beverages from a vocabulary against a working catalogue of the priors.

    Args:
        working: The base's priors and their beverages, with the vocabulary's packagings,
            materials and categories added (so rules and affordances know them).
        vocabulary: The vocabulary.
        rng: The generator's random numbers (the only source of randomness).
    """

    def __init__(self, working: Catalogue, vocabulary: Vocabulary, rng: np.random.Generator):
        self.working, self.vocabulary, self.rng = working, vocabulary, rng
        self.used: set[tuple[str, str]] = set()
        self.prior_beverages = list(dict.fromkeys(b for t in working.priors() for b in t.beverages))
        self._prior_steps: dict[str, list[ActionStep]] = {}

    def solves(self, catalogue: Catalogue, prior: Template, test: Template) -> bool:
        """:func:`kg.makedrink.oracle.solves`, with the priors' ground truths computed once."""
        if prior.key not in self._prior_steps:
            self._prior_steps[prior.key] = ground_truth(self.working, prior)
        mapping = object_mapping(
            [f"{b}.o" for b in prior.beverages], [f"{b}.o" for b in test.beverages]
        )
        steps = self._prior_steps[prior.key]
        moved = substitute_steps(steps, mapping, transfer_names(prior.name, test.name))
        return signatures(moved) == signatures(ground_truth(catalogue, test))

    def free_varieties(self, category: str) -> list[str]:
        """The varieties of ``category`` no beverage uses yet, in vocabulary order."""
        spec = self.vocabulary.categories[category]
        return [v for v in spec.varieties if (category, v) not in self.used]

    def combos(self) -> list[tuple[str, str]]:
        """(packaging, form) pairs in a random order: a packaging first, then one of its forms."""
        packagings = list(self.vocabulary.packagings)
        out = []
        for p in self.rng.permutation(len(packagings)):
            spec = self.vocabulary.packagings[packagings[int(p)]]
            out += [(spec.key, spec.forms[int(f)]) for f in self.rng.permutation(len(spec.forms))]
        return out

    def colour(self, base: Sequence[float]) -> RGBA:
        """``base`` with each colour channel moved by up to the vocabulary's jitter."""
        jitter = self.vocabulary.colour_jitter
        moved = [min(1.0, max(0.0, c + float(self.rng.uniform(-jitter, jitter)))) for c in base[:3]]
        r, g, b = (round(c, 2) for c in moved)
        return (r, g, b, float(base[3]))

    def candidate(
        self, category: str, variety: str, packaging: str, form: str, material: str, colour: RGBA
    ) -> Beverage:
        """A beverage with a size and mass drawn for its packaging."""
        spec = self.vocabulary.packagings[packaging]
        size = draw_size(spec, self.rng)
        mass = rounded_mass(package_mass(self.vocabulary, packaging, form, material, size))
        return Beverage(
            key=f"{category}_{variety}",
            label="",
            category=category,
            form=form,
            packaging=packaging,
            material=material,
            size=size,
            mass=mass,
            shape=spec.shape,
            colour=colour,
        )

    def with_beverage(self, beverage: Beverage) -> Catalogue:
        """The working catalogue with ``beverage`` added."""
        beverages = {**self.working.beverages, beverage.key: beverage}
        return dataclasses.replace(self.working, beverages=beverages)

    def tests_of(self, beverage: Beverage) -> tuple[Template, ...] | None:
        """Its test templates, or ``None`` if some test has no prior of its type solving it."""
        catalogue = self.with_beverage(beverage)
        tests = []
        for task_type in catalogue.task_types:
            try:
                plan_for(catalogue, task_type, beverage.key)
            except NoRuleError:
                continue  # no rule covers it: the task type does not apply (Make on a liquid)
            key = template_name(catalogue, task_type, beverage.key)
            test = Template(key, task_type, (beverage.key,), "test")
            if not any(self.solves(catalogue, p, test) for p in catalogue.priors(task_type)):
                return None
            tests.append(test)
        return tuple(tests) if tests else None

    def misled(self, beverage: Beverage, tests: Sequence[Template]) -> int:
        """How many tests the priors of the beverage's category all fail (0 if it has none)."""
        catalogue = self.with_beverage(beverage)
        count = 0
        for test in tests:
            same = [
                p
                for p in catalogue.priors(test.task_type)
                if catalogue.beverages[p.beverages[0]].category == beverage.category
            ]
            if same and not any(self.solves(catalogue, p, test) for p in same):
                count += 1
        return count

    def _pick(self, items: Sequence[str]) -> str:
        return items[int(self.rng.integers(len(items)))]

    def _accept(self, draft: Draft) -> Draft:
        self.used.add((draft.beverage.category, draft.variety))
        return draft

    def recombined(self) -> Draft | None:
        """A beverage of any category whose forms include the drawn form (``None``: none left)."""
        vocabulary = self.vocabulary
        for packaging, form in self.combos():
            categories = [
                c
                for c, spec in vocabulary.categories.items()
                if form in spec.forms and self.free_varieties(c)
            ]
            if not categories:
                continue
            category = self._pick(categories)
            variety = self._pick(self.free_varieties(category))
            material = self._pick(list(vocabulary.packagings[packaging].walls))
            colours = vocabulary.categories[category].colours
            colour = self.colour(colours[int(self.rng.integers(len(colours)))])
            beverage = self.candidate(category, variety, packaging, form, material, colour)
            tests = self.tests_of(beverage)
            if tests is not None:
                return self._accept(Draft(beverage, variety, tests))
        return None

    def distractor(self) -> Draft | None:
        """A beverage whose category, material and colour copy a prior beverage of other handling.

        The decoy is drawn among the priors' beverages whose category's priors all fail at
        least one of the new beverage's tests; the material is the decoy's when the packaging
        can be made of it. ``None``: no name or combination is left.
        """
        for packaging, form in self.combos():
            walls = list(self.vocabulary.packagings[packaging].walls)
            options = []
            for key in self.prior_beverages:
                decoy = self.working.beverages[key]
                if decoy.category not in self.vocabulary.categories:
                    continue
                if not self.free_varieties(decoy.category):
                    continue
                probe = self.candidate(
                    decoy.category, "probe", packaging, form, walls[0], _PROBE_COLOUR
                )
                tests = self.tests_of(probe)
                if tests is not None and self.misled(probe, tests) > 0:
                    options.append(decoy)
            if not options:
                continue
            decoy = options[int(self.rng.integers(len(options)))]
            variety = self._pick(self.free_varieties(decoy.category))
            material = decoy.material if decoy.material in walls else self._pick(walls)
            colour = self.colour(decoy.colour)
            beverage = self.candidate(decoy.category, variety, packaging, form, material, colour)
            tests = self.tests_of(beverage)
            if tests is not None:
                return self._accept(Draft(beverage, variety, tests, decoy.key))
        return None


def label_of(
    draft: Draft, vocabulary: Vocabulary, working: Catalogue, form: bool, packaging: bool
) -> str:
    """``"<variety> <category label>"``, wrapped in the form's and the packaging's patterns."""
    bev = draft.beverage
    name = f"{draft.variety.replace('_', ' ')} {working.categories[bev.category].label}"
    if form:
        name = vocabulary.forms[bev.form].label.format(name=name)
    if packaging:
        name = vocabulary.packagings[bev.packaging].label.format(name=name)
    return name


def description_of(draft: Draft, working: Catalogue, handling: bool) -> str:
    """The variety and category; with ``handling``, also the form, packaging and affordances."""
    bev = draft.beverage
    category = working.categories[bev.category]
    name = f"{draft.variety.replace('_', ' ')} {category.label}"
    text = f"{name[:1].upper()}{name[1:]}. {category.description}".strip()
    if not handling:
        return text
    form, packaging = working.forms[bev.form], working.packagings[bev.packaging]
    affords = "; ".join(working.affordances[a].description for a in packaging.affords)
    return (
        f"{text} Its form: {form.label}. {form.description} Its packaging: a {packaging.label}. "
        f"{packaging.description} The package: {affords}."
    )


def finish(
    draft: Draft,
    vocabulary: Vocabulary,
    working: Catalogue,
    not_in_graph: tuple[str, ...],
    text_only: bool,
) -> Beverage:
    """The beverage with its level's label, description and ``not_in_graph``.

    Args:
        draft: The drawn beverage.
        vocabulary: The vocabulary (label patterns).
        working: The working catalogue (concept labels and descriptions).
        not_in_graph: The attribute edges the graph leaves out.
        text_only: State the form, packaging and affordances in the description (and keep
            them out of the label).
    """
    neutral = text_only or draft.decoy is not None
    label = label_of(
        draft,
        vocabulary,
        working,
        form=not neutral and "form" not in not_in_graph,
        packaging=not neutral and "packaging" not in not_in_graph,
    )
    return dataclasses.replace(
        draft.beverage,
        label=label,
        description=description_of(draft, working, handling=text_only),
        not_in_graph=not_in_graph,
    )
