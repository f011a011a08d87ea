"""Markdown sections of the leaderboard for the knowledge sources."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from kg.makedrink import Catalogue, OracleResult


def _counts_table(title: str, counts: Mapping[str, object]) -> list[str]:
    lines = [f"| {title} | count |", "|---|---:|"]
    lines += [f"| {key} | {value} |" for key, value in counts.items()]
    return [*lines, ""]


def skillkg_report(meta: Mapping[str, object], split: Mapping[str, object]) -> str:
    """The SkillKG statistics section: the two published layouts side by side."""
    splits: Mapping[str, Mapping[str, int]] = split["splits"]  # type: ignore[assignment]
    lines = [
        "## SkillKG (published data)",
        "",
        "| layout | entities | relations | triples (lines) | unique triples |",
        "|---|---:|---:|---:|---:|",
        f"| meta | {meta['entities']} | {meta['relations']} | {meta['triples']} | "
        f"{meta['unique_triples']} |",
        f"| split | {split['entities']} | {split['relations']} | {split['triples']} | "
        f"{split['unique_triples']} |",
        "",
        "| split | lines | unique |",
        "|---|---:|---:|",
        *(f"| {name} | {row['lines']} | {row['unique']} |" for name, row in splits.items()),
        "",
        f"{split['test_in_train']} of the {splits['test']['unique']} unique test triples of the "
        "published split also appear in its train split; link prediction is therefore also "
        "reported on a leakage-free split (`skillkg data split`).",
        "",
    ]
    lines += _counts_table("meta: layer", meta["by_layer"])  # type: ignore[arg-type]
    lines += _counts_table("meta: knowledge type", meta["by_knowledge_type"])  # type: ignore[arg-type]
    return "\n".join(lines)


def make_drink_report(catalogue: Catalogue, oracle: OracleResult) -> str:
    """The make-drink catalogue section: templates, routes, oracle bound, category baseline."""
    from kg.makedrink import plan_template

    summary = catalogue.summary()
    outcomes = {o.template: o for o in oracle.outcomes}
    lines = [
        "## Make-drink knowledge",
        "",
        f"{summary['beverages']} beverages in {summary['categories']} categories, "
        f"{summary['templates']} task templates ({summary['priors']} priors, "
        f"{summary['tests']} tests) over {summary['task_types']} task types.",
        "",
        "| task type | oracle bound | choosing by category |",
        "|---|---:|---:|",
    ]
    for task_type, bound in oracle.per_task_type.items():
        category = oracle.category_per_task_type[task_type]
        lines.append(f"| {task_type} | {100 * bound:.2f}% | {100 * category:.2f}% |")
    lines += [
        f"| all | {100 * oracle.bound:.2f}% | {100 * oracle.category_baseline:.2f}% |",
        "",
        "The oracle bound is the best action-sequence accuracy any agent can reach with these "
        "priors; choosing the prior of the same category is sometimes wrong because a "
        "beverage's handling follows its form and packaging.",
        "",
        "| template | role | beverage | category | form | packaging | route | best prior |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for template in catalogue.templates.values():
        beverage = catalogue.beverage(template.beverages[0])
        plan = plan_template(catalogue, template.key)
        route = plan.skill or " + ".join(str(part.skill) for part in plan.parts)
        outcome = outcomes.get(template.key)
        best = (outcome.best or "none") if outcome else "—"
        lines.append(
            f"| {template.key} | {template.role} | {beverage.key} ({beverage.label}) | "
            f"{beverage.category} | {beverage.form} | {beverage.packaging} | "
            f"{route.replace('.s', '')} | {best} |"
        )
    return "\n".join([*lines, ""])
