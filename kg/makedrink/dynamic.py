"""Read the dynamic layers of the catalogue: actions, skills, task types, rules, templates.

Called by :func:`kg.makedrink.catalogue.parse_catalogue` after the static layers, with the
same :class:`~kg.makedrink.catalogue.Context`; every error names the entry and field.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from kg.makedrink.fields import Entry, check_key
from kg.makedrink.model import (
    CONDITION_FIELDS,
    ROLES,
    ActionSpec,
    Condition,
    Part,
    Rule,
    Skill,
    StepPattern,
    TaskType,
    Template,
)
from kg.makedrink.placeholders import placeholders_in
from kg.schema import COMPLEMENT_RELATIONS

if TYPE_CHECKING:
    from kg.makedrink.catalogue import Context

_CONDITION_SECTIONS = {
    "beverage": "beverages",
    "category": "categories",
    "form": "forms",
    "packaging": "packagings",
    "material": "materials",
}
_STEP_EXAMPLE = '{ action = "pick", object = "{beverage}", from = "{beverage_area}" }'


def parse(ctx: Context) -> dict[str, Any]:
    """Parse the dynamic sections; returns the corresponding :class:`Catalogue` fields."""
    ctx.sections["actions"] = {_key(e): _action(ctx, e) for e in ctx.entries("actions")}
    ctx.sections["skills"] = {_key(e): _skill(ctx, e) for e in ctx.entries("skills")}
    raw_types = ctx.entries("task_types")
    ctx.sections["verbs"] = {_key(e): e.text("verb", _key(e).split("_")[0]) for e in raw_types}
    task_types = {_key(e): _task_type(ctx, e) for e in raw_types}
    return {
        "actions": ctx.sections["actions"],
        "skills": ctx.sections["skills"],
        "task_types": task_types,
        "rules": _rules(ctx),
        "templates": {_key(e): _template(ctx, e) for e in ctx.entries("templates")},
    }


def _key(e: Entry) -> str:
    return e.entry.split(".", 1)[1]


def _action(ctx: Context, e: Entry) -> ActionSpec:
    e.only(("description", "subject", "object", "complements", "pre", "post", "by_complement"))
    complements = e.choices("complements", COMPLEMENT_RELATIONS, "complement relation")
    if not complements:
        e.fail("complements", "list at least one complement relation")
    by_complement = {}
    for relation, table in e.subtable("by_complement", {}).items():
        if relation not in complements:
            e.fail(
                "by_complement",
                f"{relation!r} is not one of this action's complements ({', '.join(complements)})",
            )
        sub = Entry(e.source, f"{e.entry}.by_complement.{relation}", table)
        sub.only(("pre", "post"))
        pre = ctx.literals(sub, "pre", effect=False)[0]
        by_complement[relation] = (pre, ctx.literals(sub, "post", effect=True)[0])
    return ActionSpec(
        key=_key(e),
        description=e.text("description"),
        subject_role=e.text("subject", "the agent"),
        object_role=e.text("object", "the object"),
        complements=complements,
        pre=ctx.literals(e, "pre", effect=False)[0],
        post=ctx.literals(e, "post", effect=True)[0],
        by_complement=by_complement,
    )


def _steps(ctx: Context, e: Entry, subject: str) -> tuple[StepPattern, ...]:
    value = e.table.get("steps")
    if not isinstance(value, list) or not value:
        e.fail("steps", f"expected a non-empty list of steps such as {_STEP_EXAMPLE}")
    actions = ctx.sections["actions"]
    steps = []
    for index, table in enumerate(value):
        field = f"steps[{index}]"
        if not isinstance(table, dict):
            e.fail(field, f"expected an inline table such as {_STEP_EXAMPLE}")
        action = actions.get(table.get("action"))
        if action is None:
            known = ", ".join(actions)
            e.fail(f"{field}.action", f"unknown action {table.get('action')!r}; known: {known}")
        others = [k for k in table if k not in ("action", "object", "subject")]
        if len(others) != 1 or others[0] not in action.complements:
            e.fail(
                field,
                f"{action.key} takes exactly one complement among "
                f"{', '.join(action.complements)}; got {', '.join(others) or 'none'}",
            )
        relation = others[0]
        values = []
        for role in ("subject", "object", relation):
            raw = table.get(role, subject if role == "subject" else None)
            if not isinstance(raw, str) or not raw:
                e.fail(f"{field}.{role}", f"expected an entity name or placeholder, got {raw!r}")
            filled = ctx.fill(e, f"{field}.{role}", raw)
            names = placeholders_in(filled)
            if names and filled != f"{{{names[0]}}}":
                e.fail(f"{field}.{role}", f"{raw!r}: a placeholder must be the whole value")
            if not names:
                ctx.known_entity(e, f"{field}.{role}", filled)
            values.append(filled)
        steps.append(StepPattern(action.key, values[0], values[1], relation, values[2]))
    return tuple(steps)


def _subject(ctx: Context, e: Entry) -> str:
    subject = ctx.fill(e, "subject", e.text("subject", "{agent}"))
    if placeholders_in(subject):
        e.fail("subject", f"{subject!r}: the subject must be an agent, not a beverage")
    ctx.known_entity(e, "subject", subject)
    return subject


def _skill(ctx: Context, e: Entry) -> Skill:
    e.only(("description", "subject", "steps"))
    subject = _subject(ctx, e)
    return Skill(_key(e), e.text("description"), subject, _steps(ctx, e, subject))


def _condition(ctx: Context, e: Entry, field: str, table: object) -> Condition:
    sub = Entry(e.source, e.entry, {field: table})
    allowed = {}
    for key, values in sub.subtable(field).items():
        if key not in CONDITION_FIELDS:
            known = ", ".join(CONDITION_FIELDS)
            e.fail(field, f"unknown condition field {key!r}; known: {known}")
        inner = Entry(e.source, e.entry, {f"{field}.{key}": values})
        known_values = ctx.sections[_CONDITION_SECTIONS[key]]
        allowed[key] = frozenset(inner.choices(f"{field}.{key}", known_values, key))
    return Condition(allowed)


def _parts(ctx: Context, e: Entry, field: str) -> tuple[Part, ...]:
    value = e.table.get(field, [])
    if not isinstance(value, list):
        e.fail(field, 'expected a list of parts such as { task = "Pour_Drink" }')
    verbs, skills = ctx.sections["verbs"], ctx.sections["skills"]
    parts = []
    for index, table in enumerate(value):
        where = f"{field}[{index}]"
        if not isinstance(table, dict) or len({"task", "skill"} & set(table)) != 1:
            e.fail(where, "a part names exactly one of 'task' or 'skill'")
        p = Entry(e.source, e.entry, table)
        p.only(("task", "skill", "name", "when"))
        when = _condition(ctx, e, f"{where}.when", table.get("when", {}))
        if "task" in table:
            ref = p.choice("task", verbs, "task type")
            parts.append(Part("task", ref, verbs[ref], when))
        else:
            ref = p.choice("skill", skills, "skill")
            verb = p.text("name", ref)
            check_key(e.source, f"{e.entry}.{where}.name", verb)
            parts.append(Part("skill", ref, verb, when))
    return tuple(parts)


def _task_type(ctx: Context, e: Entry) -> TaskType:
    e.only(("description", "verb", "goal", "prepare"))
    key = _key(e)
    verb = ctx.sections["verbs"][key]
    check_key(e.source, f"{e.entry}.verb", verb)
    goal = ctx.literals(e, "goal", effect=False, beverage_ok=True)[1]
    return TaskType(key, e.text("description"), verb, goal, _parts(ctx, e, "prepare"))


def _rules(ctx: Context) -> dict[str, tuple[Rule, ...]]:
    found: dict[str, tuple[Rule, ...]] = {}
    verbs, skills = ctx.sections["verbs"], ctx.sections["skills"]
    for task_type, items in ctx.data.get("rules", {}).items():
        if task_type not in verbs:
            known = ", ".join(verbs)
            raise ctx.source.error(
                f"rules.{task_type}", f"unknown task type {task_type!r}; known: {known}"
            )
        if not isinstance(items, list):
            raise ctx.source.error(f"rules.{task_type}", "write rules as [[rules.<task type>]]")
        of_type = []
        for index, item in enumerate(items):
            e = Entry(ctx.source, f"rules.{task_type}[{index}]", item)
            e.only(("when", "skill", "parts"))
            if ("skill" in e.table) == ("parts" in e.table):
                raise ctx.source.error(e.entry, "a rule gives exactly one of 'skill' or 'parts'")
            when = _condition(ctx, e, "when", e.table.get("when", {}))
            if "skill" in e.table:
                skill = e.choice("skill", skills, "skill")
                of_type.append(Rule(task_type, index, when, skill=skill))
                continue
            parts = _parts(ctx, e, "parts")
            if not parts:
                e.fail("parts", "list at least one part")
            of_type.append(Rule(task_type, index, when, parts=parts))
        found[task_type] = tuple(of_type)
    return found


def _template(ctx: Context, e: Entry) -> Template:
    e.only(("task_type", "beverage", "beverages", "role", "description", "steps", "subject"))
    beverages = ctx.sections["beverages"]
    if ("beverage" in e.table) == ("beverages" in e.table):
        raise ctx.source.error(e.entry, "give exactly one of 'beverage' or 'beverages'")
    if "beverage" in e.table:
        keys: tuple[str, ...] = (e.choice("beverage", beverages, "beverage"),)
    else:
        keys = e.choices("beverages", beverages, "beverage")
        if not keys or len(set(keys)) != len(keys):
            e.fail("beverages", "list one or more distinct beverages")
    steps = _steps(ctx, e, _subject(ctx, e)) if "steps" in e.table else None
    return Template(
        key=_key(e),
        task_type=e.choice("task_type", ctx.sections["verbs"], "task type"),
        beverages=keys,
        role=e.choice("role", ROLES, "role"),
        description=e.text("description", ""),
        steps=steps,
    )
