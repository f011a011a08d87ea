"""Skill-transfer benchmark: which prior template does each agent transfer to each test task?

With ``--execution none`` (this module) only the action sequence is judged: the chosen prior
is transferred to the test task's objects by the knowledge base (:func:`kg.transfer.transfer`)
and compared, step by step, with the test template's ground truth. The physical version runs
the same choices through the MuJoCo environments (simulation and environment issues).
"""

from __future__ import annotations

import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from agents.choice_selection import METHOD as CHOICE_WEIGHTS_METHOD
from benchmarks.common.catalogue import describe
from kg.makedrink import Catalogue, build_make_drink_kb, ground_truth, load_catalogue, oracle_bound
from kg.store import KnowledgeBase
from kg.transfer import sequence_matches, transfer

#: The paper's Table 3 (percent): action-sequence prediction / robot execution.
PAPER_TABLE3: dict[str, tuple[float, float]] = {
    "pattern": (51.85, 43.70),
    "distmult": (74.07, 61.48),
    "transe": (85.19, 74.81),
    "line-bfs": (92.59, 82.96),
}


@dataclass(frozen=True)
class Choice:
    """One agent's choice for one test template."""

    agent: str
    seed: int
    template: str
    task_type: str
    chosen: str
    sequence_correct: bool


def judge(kb: KnowledgeBase, catalogue: Catalogue, test: str, chosen: str) -> bool:
    """Whether transferring ``chosen`` to the test task reproduces its ground-truth sequence."""
    template = catalogue.template(test)
    predicted = transfer(kb, chosen if chosen.endswith(".t") else f"{chosen}.t", template.name)
    return sequence_matches(predicted, ground_truth(catalogue, test))


def run_symbolic(
    make_agent: Callable[[str, int], object],
    agents: Sequence[str],
    seeds: int = 1,
    catalogue: Catalogue | None = None,
    progress: Callable[[str], None] = print,
) -> dict[str, object]:
    """Run every agent on every test template and judge the transferred sequences.

    Args:
        make_agent: ``(name, seed) -> Agent`` (see :mod:`agents.registry`).
        agents: Agent names.
        seeds: Seeds per agent (deterministic agents give the same answer each time).
        catalogue: The make-drink knowledge (default: the packaged catalogue).
        progress: Receives one line per agent and seed.

    Returns:
        Per agent: accuracy mean ± std over seeds, per task type, and every choice; plus the
        oracle bound and the category baseline.
    """
    catalogue = catalogue or load_catalogue()
    kb = build_make_drink_kb(catalogue)
    priors = [t.name for t in catalogue.priors()]
    tests = catalogue.tests()
    oracle = oracle_bound(catalogue)
    report: dict[str, object] = {
        "benchmark": "skill_transfer",
        "execution": "none",
        "catalogue": describe(catalogue.path),
        "priors": priors,
        "tests": [t.key for t in tests],
        "oracle_sequence_accuracy": oracle.bound,
        "category_baseline_accuracy": oracle.category_baseline,
        "choice_weights_selection": CHOICE_WEIGHTS_METHOD,
        "agents": {},
    }
    for name in agents:
        choices: list[Choice] = []
        weights: dict[str, object] = {}
        for seed in range(seeds):
            progress(f"[skill transfer] {name} seed {seed}")
            agent = make_agent(name, seed)
            agent.fit(kb)  # type: ignore[attr-defined]
            selection = getattr(agent, "choice_selection", None)
            if selection is not None:  # weights selected on the priors, never on the tests
                weights[str(seed)] = selection.as_dict()
            for test in tests:
                chosen = agent.choose(kb, test.name, priors)  # type: ignore[attr-defined]
                correct = judge(kb, catalogue, test.key, chosen)
                choices.append(Choice(name, seed, test.key, test.task_type, chosen, correct))
        report["agents"][name] = summarise(choices, seeds)  # type: ignore[index]
        if weights:
            report["agents"][name]["choice_weights"] = weights  # type: ignore[index]
    return report


def summarise(choices: Sequence[Choice], seeds: int) -> dict[str, object]:
    """Accuracy over templates per seed, then mean ± std over seeds; per task type too."""
    per_seed = [
        statistics.fmean(c.sequence_correct for c in choices if c.seed == seed)
        for seed in range(seeds)
    ]
    task_types = sorted({c.task_type for c in choices})
    by_type = {
        task_type: statistics.fmean(c.sequence_correct for c in choices if c.task_type == task_type)
        for task_type in task_types
    }
    return {
        "sequence_accuracy": {
            "mean": statistics.fmean(per_seed),
            "std": statistics.stdev(per_seed) if seeds > 1 else 0.0,
            "per_seed": per_seed,
        },
        "by_task_type": by_type,
        "choices": [c.__dict__ for c in choices],
    }


def markdown_table(report: dict[str, object]) -> str:
    """Sequence accuracy per agent beside the paper's Table 3."""
    catalogue = report.get("catalogue") or {}
    lines = [
        f"Catalogue: `{catalogue.get('path', 'packaged')}` (SHA-256 "
        f"`{catalogue.get('sha256', '?')}`).",
        "",
        "Skill transfer on the make-drink test templates, action sequences only "
        f"(oracle bound {100 * float(report['oracle_sequence_accuracy']):.2f}%, choosing by "
        f"category {100 * float(report['category_baseline_accuracy']):.2f}%).",
        "",
        "| agent | sequence accuracy | Pour | Stir | Make | paper |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for name, entry in report["agents"].items():  # type: ignore[union-attr]
        acc = entry["sequence_accuracy"]
        types = entry["by_task_type"]
        paper = PAPER_TABLE3.get(name)
        cells = [
            f"{100 * types.get(t, 0.0):.2f}" for t in ("Pour_Drink", "Stir_Drink", "Make_Drink")
        ]
        lines.append(
            f"| {name} | {100 * acc['mean']:.2f} ± {100 * acc['std']:.2f} | {' | '.join(cells)} | "
            f"{'—' if paper is None else f'{paper[0]:.2f}'} |"
        )
    selected = [
        f"{name} seed {seed}: type {w['selected']['type_weight']:g}, object "
        f"{w['selected']['object_weight']:g}, hops {w['selected']['object_hops']}, node "
        f"{w['selected']['node_weight']:g} (leave-one-out {100 * w['selected_accuracy']:.1f}% of "
        f"{w['table'][0]['total']} priors, {w['reachable']} reachable by any candidate)"
        for name, entry in report["agents"].items()  # type: ignore[union-attr]
        for seed, w in entry.get("choice_weights", {}).items()
    ]
    if selected:
        lines += [
            "",
            f"Embedding agents' choice weights selected by {report['choice_weights_selection']}:",
            "",
            *(f"- {line}" for line in selected),
        ]
    return "\n".join(lines) + "\n"
