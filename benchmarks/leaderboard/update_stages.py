"""The knowledge-update stages of the leaderboard: extraction from how-to text and alignment.

Both run the same code as their ``skillkg bench`` commands (:mod:`benchmarks.extraction`,
:mod:`benchmarks.alignment`) at the leaderboard's scale and write JSON, Markdown and a plot
into the leaderboard's directory as ``extraction/leaderboard.*`` and ``alignment/leaderboard.*``
(beside, never over, the benchmarks' own committed reports ``extraction.json`` and
``alignment.json``):

* ``extraction``: the rules extractor on wikiHow-FG's gold (skipped with the reason when the
  corpus is not found), the make-drink how-to corpus and its variants (exact sequences), the
  time of a SkillKG-scale update of the embedded store and, unless ``--quick``, the extracted
  make-drink templates executed in physics beside the catalogue's own (one trial seed: the
  three-seed figures are ``skillkg bench extraction --physics --seeds 3``).
* ``alignment``: string, LINE-BFS, combined and knowledge-feature entity alignment on the
  synthetic two-view benchmark and the hand-checked gold pairs (one seed with ``--quick``,
  else three).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from benchmarks.leaderboard.stages import Options, StageResult, _quiet
from kg.errors import DataNotFoundError, KGError

#: Where the stage looks for wikiHow-FG: ``skillkg bench extraction``'s default (relative to
#: the working directory), then beside this clone (``../shared/datasets/wikihow-fg``).
WIKIHOW_FG = (
    Path("../shared/datasets/wikihow-fg"),
    Path(__file__).resolve().parents[2].parent / "shared" / "datasets" / "wikihow-fg",
)

#: LINE-BFS edge samples per fit in a quick run (the full run keeps the benchmark's default).
QUICK_LINE_SAMPLES = 200_000


def stage_extraction(options: Options) -> StageResult:
    """How-to text to templates: wikiHow-FG F1, make-drink exact match, physics, update time."""
    from benchmarks.common.report import write_report
    from benchmarks.extraction import markdown, plot, run

    corpus = next((path for path in WIKIHOW_FG if path.is_dir()), None)
    skipped = "" if corpus else f"wikiHow-FG not found at {' or '.join(map(str, WIKIHOW_FG))}"
    try:
        report = run(corpus, physics=not options.quick, seeds=(0,), workers=options.workers,
                     speed=True, progress=_quiet)  # fmt: skip
    except DataNotFoundError as error:  # no SkillKG files: no SkillKG-scale update to time
        report = run(corpus, physics=not options.quick, seeds=(0,), workers=options.workers,
                     speed=False, progress=_quiet)  # fmt: skip
        skipped = "; ".join(filter(None, [skipped, f"update speed skipped: {error}"]))
    table = markdown(report)
    out = options.out / "extraction" / "leaderboard.json"
    write_report(report, out, markdown=table, plot=lambda p: plot(report, p))
    md = report["make_drink"]["rules"]
    parts = [f"make-drink {md['exact']}/{md['texts']} exact"]
    if "pairs" in report:
        parts.insert(0, f"wikiHow-FG pairs F1 {report['pairs']['f1']:.3f}, "
                        f"actions F1 {report['actions']['f1']:.3f}")  # fmt: skip
    if "physics" in report:
        won = report["physics"]["extracted"]
        parts.append(f"physics {won['success']}/{won['episodes']}")
    if "update_speed" in report:
        parts.append(f"update {report['update_speed']['embedded']['seconds']:.2f} s embedded")
    if skipped:
        parts.append(skipped)
    section = "## Knowledge update: how-to text\n\n" + table + "\n"
    return StageResult("extraction", "done", "; ".join(parts), section, report)


def stage_alignment(options: Options) -> StageResult:
    """Entity alignment on SkillKG names (skipped when the SkillKG data is not found)."""
    from benchmarks.alignment import run
    from benchmarks.alignment_report import markdown, plot
    from benchmarks.common.report import write_report

    line_bfs = {"samples": QUICK_LINE_SAMPLES} if options.quick else None
    try:
        report = run(1 if options.quick else 3, options.data, line_bfs=line_bfs, progress=_quiet)
    except DataNotFoundError as error:
        return StageResult("alignment", "skipped", f"SkillKG data not found: {error}")
    except KGError as error:
        return StageResult("alignment", "skipped", f"alignment could not run: {error}")
    table = markdown(report)
    out = options.out / "alignment" / "leaderboard.json"
    write_report(report, out, markdown=table, plot=lambda p: plot(report, p))
    line = _alignment_line(report.get("goals", {}))
    section = "## Knowledge update: entity alignment\n\n" + table + "\n"
    return StageResult("alignment", "done", line, section, report)


def _alignment_line(goals: dict[str, Any]) -> str:
    """The terminal line: synthetic Hits@1 margins over the string baseline and gold F1."""
    parts = []
    margin = goals.get("synthetic_hits_at_1_margin", {})
    for method, entry in margin.items():
        if isinstance(entry, dict) and "mean" in entry:
            parts.append(f"synthetic Hits@1 {method} {100 * entry['mean']:+.1f} pts")
    gold = goals.get("gold_f1", {})
    if "f1" in gold:
        met = "met" if gold.get("met") else "not met"
        parts.append(f"gold F1 {gold['f1']['mean']:.3f} ({gold.get('best_method')}; goal "
                     f"{gold.get('goal')} {met})")  # fmt: skip
    return "; ".join(parts) or "done"
