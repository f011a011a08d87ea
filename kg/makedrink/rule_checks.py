"""Rules that can never apply: every beverage they match is taken by an earlier rule.

Rules are tried in file order and the first match wins, so a rule written after broader ones
(or with a condition no beverage meets) never gives any template its sequence. The loader
rejects such a rule (:func:`check_rules`): it is always a mistake, whatever beverages the file
may gain later from the values it defines. A rule that merely covers no template *yet* is fine.
"""

from __future__ import annotations

from collections.abc import Sequence

from kg.makedrink.model import Catalogue, Rule
from kg.makedrink.rules import RuleError


def _candidates(catalogue: Catalogue, fields: Sequence[str]) -> list[dict[str, str]]:
    """The beverages a rule could ever see, as condition field values.

    Every beverage of the file, and every combination of the category, form, packaging and
    material values the file defines (for the fields the rules test) on a beverage not yet in
    the file.
    """
    found = [{f: bev.field_value(f) for f in fields} for bev in catalogue.beverages.values()]
    domains = {
        "category": catalogue.categories,
        "form": catalogue.forms,
        "packaging": catalogue.packagings,
        "material": catalogue.materials,
    }
    combos: list[dict[str, str]] = [{"beverage": ""}]  # "": a beverage not yet in the file
    for name in fields:
        if name != "beverage":
            combos = [{**c, name: value} for c in combos for value in domains[name]]
    return found + combos


def _matches(rule: Rule, values: dict[str, str]) -> bool:
    return all(values[f] in allowed for f, allowed in rule.when.allowed.items())


def shadowed_rules(catalogue: Catalogue) -> list[tuple[Rule, tuple[Rule, ...]]]:
    """The rules that can never apply, each with the earlier rules that take its beverages.

    A rule is shadowed when every beverage its ``when`` matches (any beverage of the file, or
    any combination of the values the file defines) is matched by an earlier rule of the same
    task type, which wins.
    """
    found = []
    for rules in catalogue.rules.values():
        fields = sorted({f for rule in rules for f in rule.when.allowed})
        candidates = _candidates(catalogue, fields)
        for index, rule in enumerate(rules):
            mine = [c for c in candidates if _matches(rule, c)]
            earlier = rules[:index]
            if all(any(_matches(e, c) for e in earlier) for c in mine):
                takers = tuple(e for e in earlier if any(_matches(e, c) for c in mine))
                found.append((rule, takers))
    return found


def check_rules(catalogue: Catalogue) -> None:
    """Fail on a rule that can never apply (see :func:`shadowed_rules`).

    Such a rule is always a mistake (a rule written after a broader one, or a condition no
    beverage can meet), and it would silently give no template its sequence.

    Raises:
        RuleError: Naming the shadowed rule and the earlier rules that take its beverages.
    """
    for rule, takers in shadowed_rules(catalogue):
        if not takers:
            raise RuleError(
                rule.entry, f"this rule can never apply: no beverage meets {rule.when.describe()}"
            )
        earlier = "; ".join(f"{t.entry} ({t.when.describe()})" for t in takers)
        raise RuleError(
            rule.entry,
            f"this rule can never apply: every beverage it matches ({rule.when.describe()}) is "
            f"taken by an earlier rule: {earlier}. Remove it, or move it before "
            f"{takers[0].entry} if it is meant to win",
            "when",
        )
