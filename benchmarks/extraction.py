r"""``skillkg bench extraction``: how-to text -> actions and templates, scored.

1. **wikiHow-FG** (:mod:`benchmarks.extraction_wikihow`): step-level precision, recall and F1
   of actions and of ``(action, entity)`` pairs (``Targ`` objects and ``Dest`` destinations)
   against the corpus's gold, by token position, for the ``rules`` extractor, the first-word
   baseline and (with ``--llm-url``) the LLM extractor; on the development articles, the
   held-out ones and all.
2. **Make-drink corpus** (:mod:`kg.update.corpus`): the share of the 36 how-to texts (and of
   the 18 variants written later) whose extracted template is exactly the catalogue's
   sequence.
3. **Physics** (``--physics``, :mod:`benchmarks.extraction_physics`): every extracted template
   written into the knowledge base and run by ``gym.make(..., execution="physics")`` beside
   the catalogue's own, over ``--seeds`` trial seeds.
4. **Update speed** (``--speed``, :mod:`benchmarks.extraction_speed`): a SkillKG-scale update
   into the embedded store and (``--neo4j``) into Neo4j.

The JSON report's top level holds ``actions`` and ``pairs`` (``{precision, recall, f1}``) of
the ``rules`` extractor on all articles; ``extractors.<name>`` holds each extractor's scores
(top-level ``actions`` and ``pairs``, then ``objects``, ``destinations``, ``actions_raw_tokens``
and ``splits.dev|heldout``). :func:`run` is the leaderboard's entry point.

Example:
    skillkg bench extraction --wikihow-fg ../shared/datasets/wikihow-fg \\
        --physics --speed --neo4j --out results/extraction/extraction.json
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Annotated, Any

import typer

DEFAULT_WIKIHOW = Path("../shared/datasets/wikihow-fg")
GOALS = {"rules_pairs_f1": 0.70, "rules_actions_f1": 0.85, "make_drink_exact": 0.95}


def _wikihow(root: Path, llm: Any, progress: Callable[[str], None]) -> dict[str, Any]:
    from benchmarks.extraction_wikihow import (
        first_word_predictor,
        llm_predictor,
        rules_predictor,
        score_articles,
    )
    from kg.update.wikihow_fg import load_articles

    articles = load_articles(root)
    predictors = {"rules": rules_predictor(), "first_word": first_word_predictor()}
    if llm is not None:
        predictors[llm.name] = llm_predictor(llm)
    extractors = {}
    for name, predict in predictors.items():
        begin = time.perf_counter()
        splits = score_articles(articles, predict)
        every = splits["all"]
        extractors[name] = {
            "actions": every["actions"],
            "pairs": every["pairs"],
            "objects": every["objects"],
            "destinations": every["destinations"],
            "actions_raw_tokens": every["actions_raw_tokens"],
            "splits": {"dev": splits["dev"], "heldout": splits["heldout"]},
            "seconds": round(time.perf_counter() - begin, 2),
        }
        progress(
            f"wikiHow-FG {name}: actions F1 {every['actions']['f1']:.3f}, "
            f"pairs F1 {every['pairs']['f1']:.3f}"
        )
    dev = sorted(str(a.path.name) for a in articles if a.split == "dev")
    corpus = {
        "dir": str(root),
        "articles": len(articles),
        "steps": sum(len(a.steps) for a in articles),
        "dev_articles": dev,
        "dev_rule": "the first 20% of each domain's files in sorted order",
    }
    return {"corpus": corpus, "extractors": extractors}


def _make_drink(extractor: Any, paths: Any = None) -> tuple[dict[str, Any], set[str]]:
    from kg.update.corpus import check_corpus

    begin = time.perf_counter()
    results = check_corpus(extractor, paths)
    seconds = time.perf_counter() - begin
    exact = {r.template for r in results if r.exact}
    rows = {
        r.template: {
            "exact": r.exact,
            "extracted": [s.describe() for s in r.extracted],
            "error": r.error,
        }
        for r in results
    }
    summary = {
        "texts": len(results),
        "exact": len(exact),
        "rate": len(exact) / len(results) if results else 0.0,
        "seconds_per_text": round(seconds / max(len(results), 1), 3),
        "templates": rows,
    }
    return summary, exact


def run(
    wikihow_fg: Path | str | None = DEFAULT_WIKIHOW,
    llm: dict[str, Any] | None = None,
    physics: bool = False,
    seeds: Sequence[int] = (0, 1, 2),
    workers: int = 2,
    speed: bool = False,
    neo4j: bool = False,
    progress: Callable[[str], None] = lambda _: None,
) -> dict[str, Any]:
    """Run the extraction benchmark and return its report (see the module docstring).

    Args:
        wikihow_fg: A directory in wikiHow-FG's layout (``None`` skips this part).
        llm: LLM extractor options (``base_url``, ``model``, ``api_key``); ``None`` skips it.
        physics: Run the extracted make-drink templates in physics.
        seeds: Trial seeds of the physics episodes.
        workers: Processes for the physics episodes.
        speed: Time a SkillKG-scale update (needs the SkillKG files).
        neo4j: Also time it into Neo4j (needs the test server).
        progress: Called with one line per finished part.

    Raises:
        KGError: For a missing corpus, SkillKG data or server (the CLI exits with code 2).
    """
    from benchmarks.common.machine import machine_info
    from kg.update.extract import make_extractor

    begin = time.perf_counter()
    extractor = make_extractor("llm", **llm) if llm else None
    report: dict[str, Any] = {"benchmark": "extraction", "machine": machine_info()}
    if wikihow_fg is not None:
        part = _wikihow(Path(wikihow_fg), extractor, progress)
        report["actions"] = part["extractors"]["rules"]["actions"]
        report["pairs"] = part["extractors"]["rules"]["pairs"]
        report["wikihow_fg"] = part["corpus"]
        report["extractors"] = part["extractors"]
    from kg.update.corpus import VARIANTS_FIRST_EVALUATION, variant_paths

    make_drink, exact = _make_drink("rules")
    variants = _make_drink("rules", variant_paths())[0]
    variants["first_evaluation"] = VARIANTS_FIRST_EVALUATION
    report["make_drink"] = {"rules": make_drink, "rules_variants": variants}
    progress(f"make-drink corpus: {make_drink['exact']}/{make_drink['texts']} exact")
    if extractor is not None:
        report["make_drink"][extractor.name] = _make_drink(extractor)[0]
    if physics:
        from tqdm import tqdm

        from benchmarks.extraction_physics import run_loop, summarise
        from kg.update.corpus import corpus_paths

        paths = corpus_paths()
        with tqdm(total=len(paths), desc="physics", unit="template", leave=False) as bar:
            results = run_loop(paths, list(seeds), workers, progress=bar.update)
        report["physics"] = {"seeds": list(seeds), **summarise(results, exact)}
        won = report["physics"]["extracted"]
        progress(f"physics: extracted {won['success']}/{won['episodes']} succeed")
    if speed:
        from benchmarks.extraction_speed import run_speed

        report["update_speed"] = run_speed(neo4j=neo4j)
        progress(f"update speed: {report['update_speed']}")
    report["goals"] = _goals(report)
    report["wall_time_s"] = round(time.perf_counter() - begin, 1)
    return report


def _goals(report: dict[str, Any]) -> dict[str, Any]:
    goals: dict[str, Any] = {}
    if "extractors" in report:
        rules = report["extractors"]["rules"]
        goals["rules_pairs_f1"] = [rules["pairs"]["f1"], GOALS["rules_pairs_f1"]]
        goals["rules_actions_f1"] = [rules["actions"]["f1"], GOALS["rules_actions_f1"]]
    goals["make_drink_exact"] = [report["make_drink"]["rules"]["rate"], GOALS["make_drink_exact"]]
    for key, (value, goal) in list(goals.items()):
        goals[key] = {"value": round(value, 4), "goal": goal, "met": value >= goal}
    speed = report.get("update_speed", {})
    for store, limit in (("embedded", 5.0), ("neo4j", 30.0)):
        if store in speed:
            value = speed[store]["seconds"]
            goals[f"update_seconds_{store}"] = {
                "value": value,
                "goal": limit,
                "met": value <= limit,
            }
    return goals


def markdown(report: dict[str, Any]) -> str:
    """The report as Markdown tables."""
    lines = ["# Extraction benchmark", ""]
    if "extractors" in report:
        corpus = report["wikihow_fg"]
        lines += [
            f"wikiHow-FG: {corpus['articles']} articles, {corpus['steps']} steps "
            f"({len(corpus['dev_articles'])} development articles: {corpus['dev_rule']}).",
            "",
            "| extractor | split | actions P / R / F1 | pairs P / R / F1 | objects F1 | "
            "destinations F1 |",
            "|---|---|---|---|---|---|",
        ]
        for name, scores in report["extractors"].items():
            for split, s in (("all", scores), *scores["splits"].items()):
                a, p = s["actions"], s["pairs"]
                lines.append(
                    f"| {name} | {split} | {a['precision']:.3f} / {a['recall']:.3f} / "
                    f"{a['f1']:.3f} | {p['precision']:.3f} / {p['recall']:.3f} / {p['f1']:.3f} "
                    f"| {s['objects']['f1']:.3f} | {s['destinations']['f1']:.3f} |"
                )
        lines.append("")
    for name, md in report["make_drink"].items():
        first = md.get("first_evaluation")
        before = f"; at their first evaluation {first['exact']}/{first['texts']}" if first else ""
        lines.append(
            f"Make-drink corpus ({name}): {md['exact']}/{md['texts']} texts give exactly the "
            f"catalogue's sequence ({md['rate']:.1%}{before})."
        )
    if "physics" in report:
        ph = report["physics"]
        lines += [
            "",
            f"Physics (seeds {ph['seeds']}): extracted templates {ph['extracted']['success']}/"
            f"{ph['extracted']['episodes']} episodes succeed, the catalogue's own "
            f"{ph['catalogue']['success']}/{ph['catalogue']['episodes']}; every exactly "
            f"matched template as well as the catalogue's: "
            f"{ph['every_exact_match_as_well_as_catalogue']}.",
        ]
    if "update_speed" in report:
        sp = report["update_speed"]
        cells = ", ".join(f"{k} {sp[k]['seconds']:.2f} s" for k in ("embedded", "neo4j") if k in sp)
        lines += ["", f"SkillKG-scale update ({sp['candidates']} triples): {cells}."]
    lines += ["", "| goal | value | target | met |", "|---|---|---|---|"]
    for key, goal in report["goals"].items():
        lines.append(f"| {key} | {goal['value']} | {goal['goal']} | {goal['met']} |")
    return "\n".join(lines) + "\n"


def plot(report: dict[str, Any], path: Path) -> Path | None:
    """Bar chart of F1 (actions, pairs, objects, destinations) per extractor."""
    if "extractors" not in report:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = ("actions", "pairs", "objects", "destinations")
    names = list(report["extractors"])
    fig, ax = plt.subplots(figsize=(7, 3.5))
    width = 0.8 / len(names)
    for i, name in enumerate(names):
        values = [report["extractors"][name][k]["f1"] for k in keys]
        ax.bar([j + i * width for j in range(len(keys))], values, width, label=name)
    ax.set_xticks([j + width * (len(names) - 1) / 2 for j in range(len(keys))], keys)
    ax.set_ylabel("F1 (wikiHow-FG, all articles)")
    ax.set_ylim(0, 1)
    ax.axhline(0.70, color="grey", linestyle=":", linewidth=1)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def command(
    wikihow_fg: Annotated[
        Path, typer.Option("--wikihow-fg", help="A directory in wikiHow-FG's layout.")
    ] = DEFAULT_WIKIHOW,
    out: Annotated[
        Path | None, typer.Option("--out", help="JSON report (.md and .png beside it).")
    ] = None,
    physics: Annotated[
        bool, typer.Option("--physics", help="Run the extracted templates in physics.")
    ] = False,
    seeds: Annotated[int, typer.Option("--seeds", min=1, help="Physics trial seeds.")] = 3,
    workers: Annotated[int, typer.Option("--workers", min=1, help="Physics processes.")] = 2,
    speed: Annotated[bool, typer.Option("--speed", help="Time a SkillKG-scale update.")] = False,
    neo4j: Annotated[bool, typer.Option("--neo4j", help="With --speed: also into Neo4j.")] = False,
    llm_url: Annotated[
        str | None, typer.Option("--llm-url", help="Score the LLM extractor too (API root).")
    ] = None,
    llm_model: Annotated[str | None, typer.Option("--llm-model", help="LLM model.")] = None,
    llm_key: Annotated[str | None, typer.Option("--llm-key", help="LLM API key.")] = None,
) -> None:
    """Score extraction on wikiHow-FG and the make-drink corpus (optionally physics, speed)."""
    from benchmarks.common.cli import run_or_exit
    from benchmarks.common.report import write_report

    llm = None
    if llm_url or llm_model:
        llm = {"base_url": llm_url, "model": llm_model, "api_key": llm_key}
    report = run_or_exit(
        run,
        wikihow_fg,
        llm=llm,
        physics=physics,
        seeds=tuple(range(seeds)),
        workers=workers,
        speed=speed,
        neo4j=neo4j,
        progress=typer.echo,
    )
    text = markdown(report)
    typer.echo(text)
    if out is not None:
        for path in write_report(report, out, markdown=text, plot=lambda p: plot(report, p)):
            typer.echo(f"wrote {path}")


if __name__ == "__main__":
    typer.run(command)
