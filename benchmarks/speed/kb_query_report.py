"""Reports of the knowledge-base query benchmark: the Markdown table, the goals, the plot.

The figures come from :func:`benchmarks.speed.kb_query.run_benchmark`.
"""

from __future__ import annotations

from pathlib import Path

#: Goals of the embedded store (p50, microseconds) by the largest depth they apply to.
MEMORY_GOALS_US: dict[int, float] = {3: 20.0, 5: 100.0}
#: Goals of the Neo4j store over Bolt (milliseconds), up to this depth.
NEO4J_GOAL_P50_MS = 2.0
NEO4J_GOAL_P99_MS = 10.0
NEO4J_GOAL_DEPTH = 5
#: The embedded store should answer path queries this many times faster than the RDF store.
RDF_GOAL_RATIO = 100.0


def format_report(report: dict[str, object]) -> str:
    """Render the report as a Markdown table with the goals."""
    lines = [
        f"KB path queries on {report['dataset']} ({report['entities']} entities, "
        f"{report['triples']} triples), {report['queries_per_depth']} queries x "
        f"{report['repeats']} runs per depth",
        "",
        "| backend | query | depth | p50 (µs) | p99 (µs) | mean (µs) | peak mem (KiB) | results |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for backend, rows in report["results"].items():  # type: ignore[union-attr]
        for row in rows:
            lines.append(
                f"| {backend} | {row['kind']} | {row['depth']} | {row['p50_us']:.2f} | "
                f"{row['p99_us']:.2f} | "
                f"{row['mean_us']:.2f} | {row['peak_kib']:.2f} | {row['mean_results']:.1f} |"
            )
    memory = {
        row["depth"]: row
        for row in report["results"].get("memory", [])  # type: ignore[union-attr]
        if row["kind"] == "path"
    }
    if memory:
        lines.append("")
        for limit, goal in MEMORY_GOALS_US.items():
            worst = max((r["p50_us"] for d, r in memory.items() if d <= limit), default=None)
            if worst is not None:
                verdict = "met" if worst <= goal else "NOT met"
                lines.append(
                    f"goal memory p50 <= {goal:g} µs for path queries at <= {limit} hops: "
                    f"worst {worst:.2f} µs ({verdict})"
                )
    lines += _backend_goals(report)
    return "\n".join(lines)


def _path_rows(report: dict[str, object], backend: str) -> dict[int, dict]:
    rows = report["results"].get(backend, [])  # type: ignore[union-attr]
    return {row["depth"]: row for row in rows if row["kind"] == "path"}


def _backend_goals(report: dict[str, object]) -> list[str]:
    """Goal lines for Neo4j (p50 <= 2 ms, p99 <= 10 ms at <= 5 hops) and the RDF ratio."""
    lines = []
    memory, neo4j = _path_rows(report, "memory"), _path_rows(report, "neo4j")
    shallow = [row for depth, row in neo4j.items() if depth <= NEO4J_GOAL_DEPTH]
    if shallow:
        p50 = max(row["p50_us"] for row in shallow) / 1000
        p99 = max(row["p99_us"] for row in shallow) / 1000
        met = p50 <= NEO4J_GOAL_P50_MS and p99 <= NEO4J_GOAL_P99_MS
        lines.append(
            f"goal neo4j p50 <= {NEO4J_GOAL_P50_MS:g} ms and p99 <= {NEO4J_GOAL_P99_MS:g} ms "
            f"at <= {NEO4J_GOAL_DEPTH} hops: worst p50 {p50:.2f} ms, worst p99 {p99:.2f} ms "
            f"({'met' if met else 'NOT met'})"
        )
    for backend in ("rdf", "rdf-text"):
        rdf = _path_rows(report, backend)
        ratios = [rdf[d]["p50_us"] / memory[d]["p50_us"] for d in rdf if d in memory]
        if ratios:
            worst = min(ratios)
            verdict = "met" if worst >= RDF_GOAL_RATIO else "NOT met"
            lines.append(
                f"goal memory >= {RDF_GOAL_RATIO:g}x faster than {backend} (p50, path queries): "
                f"{worst:.0f}x to {max(ratios):.0f}x over the depths ({verdict})"
            )
    return lines


def plot(report: dict[str, object], path: Path) -> Path:
    """Query time (p50, with p99 as a dotted line) and memory by depth, per backend and kind."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 3.8))
    for backend, rows in report["results"].items():  # type: ignore[union-attr]
        for kind, style in (("path", "-"), ("reach", "--")):
            mine = [r for r in rows if r["kind"] == kind]
            if not mine:
                continue
            depths = [r["depth"] for r in mine]
            line = left.plot(depths, [r["p50_us"] for r in mine], style, marker="o",
                             label=f"{backend} {kind} p50")[0]  # fmt: skip
            left.plot(depths, [r["p99_us"] for r in mine], ":", color=line.get_color())
            right.plot(depths, [r["peak_kib"] for r in mine], style, marker="o",
                       color=line.get_color(), label=f"{backend} {kind}")  # fmt: skip
    left.set_yscale("log")
    left.set_xlabel("query depth (hops)")
    left.set_ylabel("time per query (µs, log)")
    left.set_title(f"(a) query time, {report['dataset']}")
    left.legend(fontsize=7)
    right.set_xlabel("query depth (hops)")
    right.set_ylabel("peak client memory per query (KiB)")
    right.set_title("(b) memory")
    right.legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
