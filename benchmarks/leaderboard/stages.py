"""The stages of the leaderboard, in running order (:data:`STAGES`).

A stage whose optional input (the SkillKG data, a Neo4j server) is missing is reported as
skipped with the reason, never as a failure. Stages that write result submissions validate
them (:mod:`benchmarks.submission`: schema, recomputed figures, every episode re-judged, a
sample of physics episodes simulated again) and report every problem.

Stages: knowledge-base statistics (make-drink, and SkillKG when its data is found), the
make-drink catalogue report (templates, priors, tests, oracle bound), the knowledge-base
query benchmark (embedded, RDF, and Neo4j when a server answers), link prediction
(make-drink, and SkillKG's paper and leakage-free splits), the RL baselines (trained with
symbolic execution), skill transfer executed in physics (every agent, the RL stage's models
included, through ``gym.make``; the scripted oracle beside it) and the environment speed
(symbolic and physics), then the knowledge-update stages: extraction from how-to text and
entity alignment (:mod:`benchmarks.leaderboard.update_stages`).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from kg.errors import DataNotFoundError

if TYPE_CHECKING:
    from benchmarks.common.backends import Backend
    from benchmarks.submission.validate import Verdict


@dataclass
class StageResult:
    """What one stage produced.

    Attributes:
        name: Stage name.
        status: ``done`` or ``skipped``.
        summary: One line for the terminal table.
        markdown: The stage's section of ``LEADERBOARD.md``.
        data: JSON-serialisable figures.
        seconds: Wall time of the stage.
        started: When the stage started, seconds after the run began (stages that overlap
            show it: the RL stage runs inside the skill-transfer stage).
        problems: What validating the stage's submissions found (empty: all valid).
    """

    name: str
    status: str
    summary: str
    markdown: str = ""
    data: dict[str, object] = field(default_factory=dict)
    seconds: float = 0.0
    problems: list[str] = field(default_factory=list)
    started: float = 0.0


@dataclass(frozen=True)
class Options:
    """Leaderboard options.

    Attributes:
        out: The directory written (a run directory, or ``results/`` with --update-results).
        data: SkillKG data root (``None``: ``$SKILLKG_DATA`` or the cache).
        quick: Small workloads (a smoke test).
        workers: Processes for training and physics.
        stages: Only these stages (empty: all).
        rl_models: Filled by the RL stage for the skill-transfer stage (``"ppo:0"`` -> path).
        resimulate: Physics episodes per skill-transfer submission simulated again when
            validating it.
        backend: Where physics episodes and validations run (``pool`` or ``ray``).
        address: The Ray cluster (``None``: a local Ray with ``workers`` CPUs).
        runner: The started backend (:mod:`benchmarks.common.backends`) the run shares;
            :func:`~benchmarks.leaderboard.board.run_leaderboard` starts one when ``None``.
        overlap: Train the RL baselines while the skill-transfer episodes of the other agents
            run (``False``: one stage after the other, the old order).
        catalogue: The make-drink catalogue file of the make-drink, link-prediction
            (make-drink split) and skill-transfer stages and of the submissions' validation
            (``None``: the packaged one). The RL stage trains on the packaged priors (the
            leaderboard refuses a catalogue whose priors differ when it runs), the speed
            stages time the packaged knowledge.
    """

    out: Path
    data: Path | None
    quick: bool
    workers: int = 2
    stages: tuple[str, ...] = ()
    rl_models: dict[str, str] = field(default_factory=dict)
    resimulate: int = 2
    backend: str = "pool"
    address: str | None = None
    runner: Backend | None = None
    overlap: bool = True
    catalogue: Path | None = None


#: Test templates of the quick run's physics stage: one per task type.
QUICK_TASKS = ("Pour_Tea_e", "Stir_Milk_d", "Make_Tea_c")
#: The physics skill transfer's accuracies kept in the leaderboard's data.
ACCURACY_KEYS = ("sequence_accuracy", "execution_accuracy", "execution_accuracy_measured")


def quick_tasks(catalogue: Path | None) -> tuple[str, ...]:
    """The quick run's test templates: :data:`QUICK_TASKS`, or a catalogue's first per type."""
    if catalogue is None:
        return QUICK_TASKS
    from kg.makedrink import load_catalogue

    first: dict[str, str] = {}
    for test in load_catalogue(catalogue).tests():
        first.setdefault(test.task_type, test.key)
    return tuple(first.values())


def stage_make_drink(options: Options) -> StageResult:
    """Statistics and catalogue report of our make-drink knowledge."""
    from benchmarks.common.catalogue import describe
    from benchmarks.leaderboard.sections import make_drink_report
    from kg.makedrink import load_catalogue, oracle_bound
    from kg.summary import make_drink_summary

    summary = make_drink_summary(options.catalogue)
    catalogue = load_catalogue(options.catalogue)
    named = describe(options.catalogue)
    markdown = (
        make_drink_report(catalogue, oracle_bound(catalogue))
        + f"\nCatalogue: `{named['path']}` (SHA-256 `{named['sha256']}`).\n"
    )
    summary = {**summary, "catalogue": named}
    line = (
        f"{summary['beverages']} beverages, {summary['templates']} templates "
        f"({summary['priors']} priors / {summary['tests']} tests), oracle "
        f"{100 * float(summary['oracle_sequence_accuracy']):.2f}%"
    )
    return StageResult("make-drink knowledge", "done", line, markdown, summary)


def stage_skillkg(options: Options) -> StageResult:
    """Statistics of the published SkillKG data (skipped when it is not found)."""
    from benchmarks.leaderboard.sections import skillkg_report
    from kg.summary import skillkg_summary

    try:
        meta = skillkg_summary(options.data, "meta")
        split = skillkg_summary(options.data, "split")
    except DataNotFoundError as error:
        return StageResult("SkillKG statistics", "skipped", f"SkillKG data not found: {error}")
    test_unique = split["splits"]["test"]["unique"]  # type: ignore[index]
    line = (
        f"meta {meta['triples']} triples / {meta['entities']} entities; split "
        f"{split['test_in_train']} of {test_unique} unique test triples in train"
    )
    data = {"meta": meta, "split": split}
    return StageResult("SkillKG statistics", "done", line, skillkg_report(meta, split), data)


def stage_kb_query(options: Options) -> StageResult:
    """Path-query speed of the embedded store, Neo4j (when a server answers) and RDF (Fig. 5)."""
    from benchmarks.speed.kb_query import neo4j_available, run_benchmark
    from benchmarks.speed.kb_query_report import format_report, plot

    backends = ["memory", "rdf"] if options.quick else ["memory", "rdf", "rdf-text"]
    ok, why = neo4j_available()
    if ok:
        backends.insert(1, "neo4j")
    size = {"queries": 50, "repeats": 1} if options.quick else {"queries": 500, "repeats": 3}
    dataset = "skillkg"
    try:
        report = run_benchmark(dataset, backends, data=options.data, progress=False, **size)
    except DataNotFoundError:
        dataset = "make-drink"
        report = run_benchmark(dataset, backends, progress=False, **size)
    rows = [r for r in report["results"]["memory"] if r["kind"] == "path"]  # type: ignore[index]
    line = "memory path queries " + ", ".join(f"d{r['depth']} {r['p50_us']:.1f} µs" for r in rows)
    if not ok:
        line += f"; Neo4j skipped: {why}"
    figure = options.out / "kb_query.png"
    plot(report, figure)
    markdown = (
        "## Knowledge-base query speed\n\n"
        + format_report(report)
        + (f"\n\nNeo4j skipped: {why}; start it with `skillkg kb neo4j start`." if not ok else "")
        + f"\n\n![query time by depth]({figure.name})\n"
    )
    report["neo4j_skipped"] = why
    return StageResult(f"KB query speed ({dataset})", "done", line, markdown, report)


def stage_env_speed(options: Options) -> StageResult:
    """Episodes per second (symbolic), physics episode times and the simulation's speed."""
    from benchmarks.common.report import write_json
    from benchmarks.speed.env import format_report, run_benchmark

    report = run_benchmark(episodes=200 if options.quick else 2000, quick_physics=options.quick)
    rows = report["symbolic"]  # type: ignore[index]
    line = ", ".join(f"{k.split('/')[1]} {v['episodes_per_s']:.0f} ep/s" for k, v in rows.items())
    physics = report["physics"]
    if isinstance(physics, dict):
        make = physics["simulation"]["executions"]["Make_Drink"]
        line += f"; physics make-drink execution {make['cpu_time_s']} s CPU"
        vector, backends = physics.get("vector"), physics.get("backends")
        if isinstance(vector, dict):
            line += f"; AsyncVectorEnv x{vector['workers']} {vector['speedup']:.2f}x one env"
        if isinstance(backends, dict) and backends.get("status") == "done":
            line += f"; Ray/pool wall {backends['ray_over_pool']:.2f}x"
    write_json(report, options.out / "env_speed.json")
    markdown = "## Environment speed\n\n" + format_report(report) + "\n"
    return StageResult("environment speed", "done", line, markdown, report)


def stage_link_prediction(options: Options) -> StageResult:
    """Link prediction (Table 2): make-drink always; SkillKG's paper and clean splits if found."""
    from benchmarks import link_prediction as lp

    agents = ("transe", "distmult") if options.quick else ("transe", "distmult", "line-bfs", "rgcn")
    seeds = 1 if options.quick else 3
    splits: list[tuple[str, bool]] = [("make-drink", True)]
    skipped = ""
    try:
        from kg.datasets import resolve_data_root

        resolve_data_root(options.data)
        splits += [] if options.quick else [("paper", False), ("clean", False)]
    except DataNotFoundError as error:
        skipped = f"SkillKG splits skipped: {error}"
    sections, data, summary = [], {}, []
    validation: dict[str, object] = {"files": [], "rejudged": 0, "resimulated": 0,
                                     "problems": [], "notes": []}  # fmt: skip
    for split, make_drink in splits:
        report = lp.run_benchmark(
            split, agents, seeds, options.data, make_drink, _quiet, options.workers,
            catalogue=options.catalogue if make_drink else None,
        )  # fmt: skip
        lp.write_report(report, options.out / "link_prediction" / f"{split}.json")
        for key, value in _write_submissions(report, options).items():
            validation[key] += value  # type: ignore[operator]
        data[split] = {a: e["summary"] for a, e in report["agents"].items()}  # type: ignore[union-attr]
        best = max(data[split].items(), key=lambda item: item[1]["filtered/mrr"]["mean"])
        summary.append(f"{split}: best {best[0]} MRR {100 * best[1]['filtered/mrr']['mean']:.1f}")
        sections.append(
            lp.markdown_table(report)
            + f"\n![{split} link prediction](link_prediction/{split}.png)\n"
        )
    line = "; ".join(summary) + (f"; {skipped}" if skipped else "")
    markdown = (
        "## Link prediction\n\n" + "\n".join(sections) + (f"\n{skipped}\n" if skipped else "")
    )
    return _validated(StageResult("link prediction", "done", line, markdown, data), validation)


def stage_rl(options: Options) -> StageResult:
    """Stable-Baselines3 baselines on the template and primitive environments (symbolic)."""
    from benchmarks.rl.baselines import markdown_table, run_rl_baselines

    report = run_rl_baselines(
        options.quick, 1 if options.quick else 3, options.out / "rl", progress=_quiet
    )
    for agent, entry in report.get("template_selection", {}).items():
        algo, extractor = agent.split("-", 1)
        if extractor == "gnn":  # the skill-transfer stage evaluates these in physics
            for run in entry["runs"]:
                options.rl_models[f"{algo}:{run['seed']}"] = str(run["model_path"])
    table = markdown_table(report)  # it has its own heading
    cells = []
    for agent, entry in report.get("template_selection", {}).items():
        symbolic = entry["summary"].get("symbolic", {})
        if symbolic.get("status") == "done":
            accuracy = 100 * symbolic["sequence_accuracy"]["mean"]
            cells.append(f"{agent} {accuracy:.1f}%")
    line = "test sequence accuracy: " + ", ".join(cells) if cells else "see rl/"
    return StageResult("RL baselines", "done", line, table, report)


def stage_skill_transfer(
    options: Options, train_rl: Callable[[], Mapping[str, str]] | None = None
) -> StageResult:
    """Skill transfer in physics (Table 3): sequence and execution accuracy of every agent.

    Args:
        options: The leaderboard's options (``options.runner`` runs the episodes).
        train_rl: Runs the RL stage once the other agents' episodes are started and returns
            its models (the run overlaps RL training with those episodes); ``None``: the
            models already in ``options.rl_models``.
    """
    from benchmarks.skill_transfer.physics import PhysicsConfig, run_physics
    from benchmarks.skill_transfer.report import markdown_table, write_report

    agents = ("pattern", "transe", "distmult", "line-bfs", "rgcn", "handling", "ppo", "dqn")
    config = PhysicsConfig(
        agents=("pattern", "transe", "ppo") if options.quick else agents,
        seeds=1 if options.quick else 3,
        trials=1 if options.quick else 5,
        workers=options.workers,
        tasks=quick_tasks(options.catalogue) if options.quick else None,
        out_dir=options.out / "skill_transfer",
        rl_models=dict(options.rl_models),
        catalogue=None if options.catalogue is None else str(options.catalogue),
    )
    report = run_physics(config, progress=_quiet, backend=options.runner, train_rl=train_rl)
    write_report(report, options.out / "skill_transfer" / "physics.json")
    validation = _write_submissions(report, options)
    line = ", ".join(
        f"{name} {100 * e['sequence_accuracy']['mean']:.1f}/"
        f"{100 * e['execution_accuracy']['mean']:.1f}%"
        for name, e in report["agents"].items()
    )
    markdown = (
        "## Skill transfer (sequence / execution accuracy)\n\n"
        + markdown_table(report)
        + "\n![skill transfer](skill_transfer/physics.png)\n"
    )
    data = {
        name: {k: e[k] for k in (*ACCURACY_KEYS, "failure_reasons")}
        for name, e in report["agents"].items()
    }
    data["timing"] = report["timing"]
    data["catalogue"] = report["catalogue"]
    result = StageResult("skill transfer (physics)", "done", line, markdown, data)
    return _validated(result, validation)


def _write_submissions(report: dict, options: Options) -> dict[str, object]:
    """Write one result-submission file per agent of ``report`` and validate what was written.

    Returns:
        ``files``, ``rejudged`` episodes, ``resimulated`` physics episodes, ``problems`` and
        ``notes`` (each prefixed by its file).
    """
    from benchmarks.submission import export

    checked: dict[str, object] = {"files": [], "rejudged": 0, "resimulated": 0}
    problems: list[str] = []
    notes: list[str] = []
    paths = export(report, options.out / "submissions", command="skillkg leaderboard")
    catalogue = options.catalogue
    jobs = [(_content(path), options.resimulate, catalogue) for path in paths]
    # each file's validation (its re-simulated episodes) is one task on the run's backend
    verdicts = options.runner.map(_check, jobs) if options.runner else list(map(_check, jobs))
    for path, verdict in zip(paths, verdicts, strict=True):
        checked["files"].append(path.name)  # type: ignore[union-attr]
        checked["rejudged"] += verdict.rejudged  # type: ignore[operator]
        checked["resimulated"] += verdict.resimulated  # type: ignore[operator]
        problems += [f"{path.name}: {problem}" for problem in verdict.problems]
        notes += [f"{path.name}: {note}" for note in verdict.notes]
    return {**checked, "problems": problems, "notes": notes}


def _content(path: Path) -> dict | Path:
    """The written submission's content (sent to the worker), or its path if unreadable."""
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return path  # check_file reports why


def _check(job: tuple[dict | Path, int, Path | None]) -> Verdict:
    """Validate one written submission in whatever process runs it (the validation task).

    ``job``: the submission (or its path), the episodes to simulate again, the catalogue.
    """
    from benchmarks.submission.validate import check_file, check_submission

    what, resimulate, catalogue = job
    if isinstance(what, Path):
        return check_file(what, resimulate=resimulate, catalogue=catalogue)
    return check_submission(what, resimulate=resimulate, catalogue=catalogue)


def _validated(result: StageResult, validation: dict[str, object]) -> StageResult:
    """``result`` with the validation of its submissions recorded (and its problems kept)."""
    result.data["validation"] = validation
    result.problems = list(validation["problems"])  # type: ignore[call-overload]
    files = len(validation["files"])  # type: ignore[arg-type]
    verdict = f"{len(result.problems)} problem(s)" if result.problems else "valid"
    result.summary += (
        f"; {files} submission(s) {verdict} ({validation['rejudged']} episodes re-judged, "
        f"{validation['resimulated']} re-simulated)"
    )
    if result.problems:
        result.status = "invalid"
        result.markdown += "\nSubmission problems:\n\n" + "".join(
            f"- {problem}\n" for problem in result.problems
        )
    return result


def _quiet(message: str) -> None:
    """Progress lines of inner benchmarks go to the log, not between the stage bars."""


#: The stages in running order, by the name ``--stages`` takes.
STAGES: dict[str, Callable[[Options], StageResult]] = {
    "make-drink": stage_make_drink,
    "skillkg": stage_skillkg,
    "kb-query": stage_kb_query,
    "link-prediction": stage_link_prediction,
    "rl": stage_rl,
    "skill-transfer": stage_skill_transfer,
    "env-speed": stage_env_speed,
    "extraction": lambda options: _update_stage("stage_extraction", options),
    "alignment": lambda options: _update_stage("stage_alignment", options),
}


def _update_stage(name: str, options: Options) -> StageResult:
    """Run a knowledge-update stage (:mod:`benchmarks.leaderboard.update_stages`)."""
    from benchmarks.leaderboard import update_stages

    return getattr(update_stages, name)(options)
