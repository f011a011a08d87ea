"""Sequence rules: a task's action sequence from its beverage's form and packaging.

For a task type and a beverage the first matching ``[[rules.<task type>]]`` entry gives a skill
(whose step patterns are filled with the beverage) or a list of parts (sub-tasks, each a skill
or another task type's rule). :func:`plan_template` returns the resulting tree; the root's
steps are the ground-truth sequence (:func:`ground_truth`). The sequences are checked here
with the symbolic evaluator of :mod:`kg.makedrink.predicates`: from the task's initial state
(after its task type's ``prepare`` parts) every step's preconditions hold and the goal is met.

Example:
    >>> from kg.makedrink import load_catalogue
    >>> catalogue = load_catalogue()
    >>> [s.describe() for s in ground_truth(catalogue, "Pour_Soda_a")]  # doctest: +ELLIPSIS
    ['pick(ur5.i, soda_a.o, from material_area_1.l)', 'pour(ur5.i, soda_a.o, into cup.o)', ...]
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from kg.errors import KGError
from kg.makedrink.model import Part, Rule, StepPattern, Template
from kg.makedrink.placeholders import beverage_values, fill, object_title, placeholders_in
from kg.makedrink.predicates import PredicateError, State, apply, parse_literal, unmet
from kg.schema import template_action_name
from kg.store.base import ActionStep
from kg.transfer import hashed_identifier

if TYPE_CHECKING:
    from kg.makedrink.model import Catalogue

#: Separates a template's name from its sub-task's (never inside a template name).
SUBTASK_SEPARATOR = "__"


class RuleError(KGError, ValueError):
    """A rule, template or sequence problem, with the catalogue entry and field it is in."""

    def __init__(self, entry: str, message: str, field: str | None = None) -> None:
        self.entry, self.message, self.field = entry, message, field
        super().__init__(f"[{entry}] {message}")


class NoRuleError(RuleError, LookupError):
    """No rule of a task type covers a beverage."""


@dataclass(frozen=True)
class Plan:
    """A task (or sub-task) expanded by the rules.

    Attributes:
        name: The entity name, e.g. ``Make_Coffee_a.t`` or ``Make_Coffee_a__Pour_Coffee_a.t``.
        skill: The skill it instantiates (``Scoop_Into_Cup.s``), or ``None`` for a composite
            task or an explicit sequence.
        steps: All its steps, in order, named.
        parts: Its sub-tasks, in order (empty unless composite).
        rule: The rule entry that produced it, e.g. ``rules.Pour_Drink[1]``.
    """

    name: str
    skill: str | None
    steps: tuple[ActionStep, ...]
    parts: tuple[Plan, ...] = ()
    rule: str | None = None


def template_name(catalogue: Catalogue, task_type: str, beverage: str) -> str:
    """The conventional template stem of a task type on a beverage (``Pour_Coffee_a``)."""
    return f"{catalogue.task_types[task_type].verb}_{object_title(beverage)}"


def find_rule(catalogue: Catalogue, task_type: str, beverage: str) -> Rule:
    """The first rule of ``task_type`` whose condition the beverage matches.

    Raises:
        NoRuleError: If none matches (or the task type has no rules).
    """
    bev = catalogue.beverages[beverage]
    for rule in catalogue.rules.get(task_type, ()):
        if rule.when.matches(bev):
            return rule
    tried = "; ".join(r.when.describe() for r in catalogue.rules.get(task_type, ())) or "none"
    raise NoRuleError(
        f"rules.{task_type}",
        f"no rule of task type {task_type!r} covers beverage {beverage!r} (category "
        f"{bev.category}, form {bev.form}, packaging {bev.packaging}); rules tried: {tried}. "
        "Add a [[rules." + task_type + "]] entry that matches it",
    )


def _fill_steps(
    catalogue: Catalogue, patterns: Sequence[StepPattern], beverages: Sequence[str], where: str
) -> list[tuple[str, str, str, str, str]]:
    values = beverage_values(beverages)
    out = []
    for p in patterns:
        fields = (p.subject, p.object, p.target)
        missing = [n for f in fields for n in placeholders_in(f) if n not in values]
        if missing:
            raise RuleError(
                where,
                f"placeholder {{{missing[0]}}} has no beverage to name "
                f"(the task has {len(beverages)})",
            )
        subject, obj, target = (fill(f, values) for f in fields)
        out.append((f"{p.action}.a", subject, obj, p.relation, target))
    return out


def _expand(
    catalogue: Catalogue, task_type: str, beverages: Sequence[str], name: str, stack: tuple
) -> tuple[str | None, list, list[tuple[str, int, int, object]], str]:
    """Return (skill, raw steps, sub-parts as (name, start, stop, sub-expansion), rule entry)."""
    if task_type in stack:
        cycle = " -> ".join((*stack, task_type))
        raise RuleError(f"rules.{task_type}", f"the rules refer to each other in a cycle: {cycle}")
    if len(beverages) != 1:
        raise NoRuleError(
            f"rules.{task_type}",
            f"rules cover one beverage; a task on {len(beverages)} beverages needs explicit "
            "'steps'",
        )
    rule = find_rule(catalogue, task_type, beverages[0])
    if rule.skill is not None:
        skill = catalogue.skills[rule.skill]
        return (
            skill.name,
            _fill_steps(catalogue, skill.steps, beverages, rule.entry),
            [],
            rule.entry,
        )
    steps: list = []
    parts = []
    for part in _active(catalogue, rule.parts, beverages[0]):
        stem = f"{name}{SUBTASK_SEPARATOR}{part.verb}_{object_title(beverages[0])}"
        sub = _expand_part(catalogue, part, beverages, stem, (*stack, task_type))
        parts.append((f"{stem}.t", len(steps), len(steps) + len(sub[1]), sub))
        steps += sub[1]
    return None, steps, parts, rule.entry


def _expand_part(catalogue: Catalogue, part: Part, beverages: Sequence[str], stem: str, stack):
    if part.kind == "task":
        return _expand(catalogue, part.ref, beverages, stem, stack)
    skill = catalogue.skills[part.ref]
    return (
        skill.name,
        _fill_steps(catalogue, skill.steps, beverages, f"skills.{skill.key}"),
        [],
        None,
    )


def _active(catalogue: Catalogue, parts: Sequence[Part], beverage: str) -> list[Part]:
    bev = catalogue.beverages[beverage]
    return [part for part in parts if part.when.matches(bev)]


def _build(name: str, expansion, named: list[ActionStep], offset: int = 0) -> Plan:
    skill, raw, parts, rule = expansion
    children = tuple(
        _build(sub_name, sub, named, offset + start) for sub_name, start, _stop, sub in parts
    )
    return Plan(name, skill, tuple(named[offset : offset + len(raw)]), children, rule)


def _named(template: str, raw: list) -> list[ActionStep]:
    return [
        ActionStep(
            name=template_action_name(concept, hashed_identifier(template, index)),
            concept=concept,
            subject=subject,
            object=obj,
            complements=((relation, target),),
        )
        for index, (concept, subject, obj, relation, target) in enumerate(raw)
    ]


def plan_template(catalogue: Catalogue, template: str | Template) -> Plan:
    """Expand a template by the rules (or its explicit ``steps``).

    Action names are ``<concept stem>_<hash>.a`` with the hash from the template name and the
    step's position, so the same catalogue always gives the same names; sub-tasks share their
    parent's action entities.

    Raises:
        NoRuleError: If no rule covers the template's beverage.
        RuleError: On a rule cycle or a placeholder without a beverage.
    """
    tpl = template if isinstance(template, Template) else catalogue.template(template)
    where = f"templates.{tpl.key}"
    if tpl.steps is not None:
        expansion = (None, _fill_steps(catalogue, tpl.steps, tpl.beverages, where), [], None)
    else:
        try:
            expansion = _expand(catalogue, tpl.task_type, tpl.beverages, tpl.key, ())
        except NoRuleError as error:
            raise NoRuleError(where, error.message, "beverage") from None
    return _build(tpl.name, expansion, _named(tpl.name, expansion[1]))


def plan_for(catalogue: Catalogue, task_type: str, beverage: str) -> Plan:
    """Expand a task type on a beverage, whether or not the catalogue has that template.

    The plan is named as the conventional template (``Stir_Tea_c.t``, see
    :func:`template_name`).

    Raises:
        KeyError: For an unknown task type or beverage.
        NoRuleError: If no rule covers the beverage.
    """
    key = beverage[:-2] if beverage.endswith(".o") else beverage
    catalogue.beverage(key)
    if task_type.endswith(".t"):
        task_type = task_type[:-2]
    if task_type not in catalogue.task_types:
        raise KeyError(f"unknown task type {task_type!r}; known: {', '.join(catalogue.task_types)}")
    stem = template_name(catalogue, task_type, key)
    return plan_template(catalogue, Template(stem, task_type, (key,), "test"))


def ground_truth(catalogue: Catalogue, template: str | Template) -> list[ActionStep]:
    """The ground-truth action sequence of a template (from the rules, not from a KB)."""
    return list(plan_template(catalogue, template).steps)


def ground_truth_for(catalogue: Catalogue, task_type: str, beverage: str) -> list[ActionStep]:
    """The ground-truth action sequence of any task type on any beverage of the catalogue."""
    return list(plan_for(catalogue, task_type, beverage).steps)


# ------------------------------------------------------------- symbolic check
def initial_state(catalogue: Catalogue, template: str | Template) -> State:
    """The symbolic state a template's task starts in.

    The ``[initial_state]`` facts (those naming ``{beverage}`` once per beverage), then the
    task type's ``prepare`` parts executed (a Stir task starts with the drink poured).

    Raises:
        RuleError: If a preparation step cannot be executed.
    """
    tpl = template if isinstance(template, Template) else catalogue.template(template)
    facts = []
    for pattern in catalogue.initial_facts:
        if "beverage" in placeholders_in(pattern):
            facts += [fill(pattern, beverage_values([b])) for b in tpl.beverages]
        else:
            facts.append(fill(pattern, beverage_values(tpl.beverages)))
    state = State.of(facts, catalogue.affordance_table())
    task = catalogue.task_types[tpl.task_type]
    for part in _active(catalogue, task.prepare, tpl.beverages[0]):
        stem = f"{tpl.key}{SUBTASK_SEPARATOR}prepare"
        raw = _expand_part(catalogue, part, tpl.beverages, stem, ())[1]
        state = execute(catalogue, _named(stem, raw), state, f"task_types.{task.key}")
    return state


def goal(catalogue: Catalogue, template: str | Template) -> list[str]:
    """The goal literals of a template's task, with its beverages filled in."""
    tpl = template if isinstance(template, Template) else catalogue.template(template)
    goals = catalogue.task_types[tpl.task_type].goal
    return [fill(g, beverage_values(tpl.beverages)) for g in goals]


def execute(
    catalogue: Catalogue, steps: Sequence[ActionStep], state: State, where: str = "steps"
) -> State:
    """Run steps through the symbolic evaluator.

    Raises:
        RuleError: Naming the first step whose action is unknown, whose complement the action
            does not allow, or whose precondition fails.
    """
    for index, step in enumerate(steps):
        key = step.concept[:-2] if step.concept.endswith(".a") else step.concept
        action = catalogue.actions.get(key)
        prefix = f"step {index + 1} {step.describe()}"
        if action is None:
            raise RuleError(where, f"{prefix}: unknown action {step.concept!r}")
        if len(step.complements) != 1 or step.complements[0][0] not in action.complements:
            raise RuleError(
                where, f"{prefix}: {key} takes one complement among {', '.join(action.complements)}"
            )
        relation, target = step.complements[0]
        pre, post = action.conditions(relation)
        bindings = {
            "?subject": step.subject or "",
            "?object": step.object or "",
            "?complement": target,
        }
        try:
            state = apply(state, pre, post, bindings)
        except PredicateError as error:
            raise RuleError(where, f"{prefix}: {error}") from None
    return state


def check_sequence(
    catalogue: Catalogue,
    template: str | Template,
    steps: Sequence[ActionStep],
    state: State | None = None,
) -> list[str]:
    """Execute ``steps`` from the template's initial state; return the unmet goal literals.

    Args:
        catalogue: The catalogue.
        template: The template whose initial state and goal apply.
        steps: The sequence to check (e.g. a transferred prior).
        state: The start state; :func:`initial_state` when omitted.

    Raises:
        RuleError: If a step cannot be executed.
    """
    tpl = template if isinstance(template, Template) else catalogue.template(template)
    state = initial_state(catalogue, tpl) if state is None else state
    state = execute(catalogue, steps, state, f"templates.{tpl.key}")
    literals = [parse_literal(text) for text in goal(catalogue, tpl)]
    return [str(literal) for literal in unmet(literals, state)]


def check_catalogue(catalogue: Catalogue, check_execution: bool = True) -> None:
    """Check that a rule covers every template and (optionally) that every sequence works.

    Args:
        catalogue: The catalogue.
        check_execution: Also execute every template's sequence symbolically.

    Raises:
        RuleError: Naming the template entry and what is wrong.
    """
    for tpl in catalogue.templates.values():
        plan = plan_template(catalogue, tpl)
        if not check_execution:
            continue
        where = f"templates.{tpl.key}"
        try:
            state = initial_state(catalogue, tpl)
        except RuleError as error:
            raise RuleError(
                where,
                f"cannot prepare the initial state of {tpl.task_type} "
                f"(its 'prepare' parts): {error.message}",
            ) from None
        try:
            missing = check_sequence(catalogue, tpl, plan.steps, state)
        except RuleError as error:
            origin = f" (from {plan.rule})" if plan.rule else ""
            raise RuleError(
                where, f"the sequence{origin} cannot be executed: {error.message}"
            ) from None
        if missing:
            raise RuleError(
                where,
                f"the sequence does not reach the goal of "
                f"{tpl.task_type}: {', '.join(missing)} still false",
            )
