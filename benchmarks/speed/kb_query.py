"""Knowledge-base query benchmark: path-query time and memory by depth (the paper's Figure 5).

Two kinds of query, each of depth ``d``, start at an entity:

* ``path``: follow a relation path of ``d`` out-edges
  (``Make_Coffee_a.t -start-> · -next-> · -object-> ·``) and return every entity at its end;
* ``reach``: return every entity within ``d`` out-hops, whatever the relations
  (Cypher's ``(n)-[*1..d]->(m)``), a heavier query whose answer grows with the depth.

The workload is drawn once, from seeded random walks over the graph, so each path exists, and
the same queries run on every backend.

Run ``python -m benchmarks.speed.kb_query --backends memory --depths 1-6`` (see ``--help``).
"""

from __future__ import annotations

import argparse
import gc
import json
import random
import sys
import time
import tracemalloc
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from benchmarks.common.machine import machine_info
from kg.store import KnowledgeBase, MemoryStore

#: Goals of the embedded store (p50, microseconds) by the largest depth they apply to.
MEMORY_GOALS_US: dict[int, float] = {3: 20.0, 5: 100.0}
#: Goals of the Neo4j store over Bolt (milliseconds), up to this depth.
NEO4J_GOAL_P50_MS = 2.0
NEO4J_GOAL_P99_MS = 10.0
NEO4J_GOAL_DEPTH = 5
#: The embedded store should answer path queries this many times faster than the RDF store.
RDF_GOAL_RATIO = 100.0


@dataclass(frozen=True)
class PathQuery:
    """One path query: a start entity and the relations to follow."""

    start: str
    relations: tuple[str, ...]


@dataclass(frozen=True)
class DepthResult:
    """Timings of one backend at one depth.

    Attributes:
        kind: ``path`` or ``reach``.
        depth: Path length in hops.
        queries: Number of distinct queries.
        runs: Timed executions (queries x repeats).
        p50_us: Median time per query, microseconds.
        p99_us: 99th-percentile time per query, microseconds.
        mean_us: Mean time per query, microseconds.
        peak_kib: Median peak memory allocated by one query, KiB (Python heap, tracemalloc).
        mean_results: Mean number of entities a query returns.
    """

    kind: str
    depth: int
    queries: int
    runs: int
    p50_us: float
    p99_us: float
    mean_us: float
    peak_kib: float
    mean_results: float


def sample_queries(
    kb: KnowledgeBase, depth: int, count: int, seed: int, max_tries: int = 200_000
) -> list[PathQuery]:
    """Draw path queries of one depth from seeded random walks along out-edges.

    Args:
        kb: The knowledge base.
        depth: Number of hops of each query.
        count: Number of queries to draw.
        seed: Random seed (the same seed gives the same workload).
        max_tries: Walks to attempt before giving up.

    Returns:
        ``count`` queries, or fewer if the graph holds too few paths of that depth.
    """
    rng = random.Random(seed * 1009 + depth)
    edges = {e.name: kb.out_edges(e.name) for e in kb.entities()}
    starts = sorted(name for name, out in edges.items() if out)
    queries: list[PathQuery] = []
    for _ in range(max_tries):
        if len(queries) == count or not starts:
            break
        node = rng.choice(starts)
        start, relations = node, []
        for _hop in range(depth):
            out = edges.get(node)
            if not out:
                break
            relation, node = rng.choice(out)
            relations.append(relation)
        if len(relations) == depth:
            queries.append(PathQuery(start, tuple(relations)))
    return queries


def time_queries(
    run: Callable[[PathQuery], Sequence[str]], queries: Sequence[PathQuery], repeats: int
) -> tuple[np.ndarray, float]:
    """Time each query ``repeats`` times; return per-run seconds and the mean result size."""
    for query in queries[: min(len(queries), 20)]:  # warm caches and code paths
        run(query)
    times = np.empty(len(queries) * repeats)
    sizes = 0
    clock = time.perf_counter_ns
    index = 0
    gc.disable()
    try:
        for _ in range(repeats):
            for query in queries:
                begin = clock()
                result = run(query)
                times[index] = clock() - begin
                index += 1
                sizes += len(result)
    finally:
        gc.enable()
    return times * 1e-9, sizes / max(1, len(times))


def peak_memory_kib(
    run: Callable[[PathQuery], Sequence[str]], queries: Sequence[PathQuery]
) -> float:
    """Median peak Python-heap allocation of one query, in KiB (measured apart from timing)."""
    peaks = []
    tracemalloc.start()
    try:
        for query in queries[:200]:
            tracemalloc.reset_peak()
            base = tracemalloc.get_traced_memory()[0]
            run(query)
            peaks.append(max(0, tracemalloc.get_traced_memory()[1] - base))
    finally:
        tracemalloc.stop()
    return float(np.median(peaks)) / 1024 if peaks else 0.0


#: Query kinds: how a backend answers a drawn query of each kind.
KINDS: dict[str, Callable[[KnowledgeBase, PathQuery], Sequence[str]]] = {
    "path": lambda kb, query: kb.follow(query.start, query.relations),
    "reach": lambda kb, query: tuple(kb.k_hop(query.start, len(query.relations), "out").hops),
}


def benchmark_backend(
    kb: KnowledgeBase,
    workloads: dict[int, list[PathQuery]],
    repeats: int,
    progress: bool = True,
    kind: str = "path",
) -> list[DepthResult]:
    """Run every depth's workload of one query kind on one backend."""
    answer = KINDS[kind]

    def run(query: PathQuery) -> Sequence[str]:
        return answer(kb, query)

    results = []
    for depth, queries in tqdm(workloads.items(), desc=kind, disable=not progress):
        seconds, mean_results = time_queries(run, queries, repeats)
        micro = seconds * 1e6
        results.append(
            DepthResult(
                kind=kind,
                depth=depth,
                queries=len(queries),
                runs=len(micro),
                p50_us=float(np.percentile(micro, 50)),
                p99_us=float(np.percentile(micro, 99)),
                mean_us=float(micro.mean()),
                peak_kib=peak_memory_kib(run, queries),
                mean_results=mean_results,
            )
        )
    return results


def parse_depths(text: str) -> list[int]:
    """Parse ``1-6`` or ``1,3,5`` into a list of depths."""
    depths: list[int] = []
    for part in text.split(","):
        low, _, high = part.partition("-")
        depths.extend(range(int(low), int(high or low) + 1))
    if not depths or min(depths) < 1:
        raise ValueError(f"depths must be positive integers, got {text!r}")
    return sorted(set(depths))


def load_dataset(name: str, data: Path | None) -> KnowledgeBase:
    """Load the benchmark graph into an embedded store: ``skillkg`` (meta) or ``make-drink``."""
    if name == "skillkg":
        from kg.datasets import load_skillkg

        return load_skillkg(data, variant="meta").to_knowledge_base(MemoryStore())
    if name == "make-drink":
        from kg.makedrink import build_make_drink_kb, load_catalogue

        return build_make_drink_kb(load_catalogue(None))
    raise ValueError(f"unknown dataset {name!r}; use skillkg or make-drink")


def _neo4j_backend(source: KnowledgeBase) -> KnowledgeBase:
    """The source's knowledge in the Neo4j test server (its own namespace, replaced)."""
    from kg.store.neo4j import Neo4jStore

    return Neo4jStore.from_knowledge_base(source, namespace="bench-kb-query")


def _rdf_backend(source: KnowledgeBase, prepared: bool = True) -> KnowledgeBase:
    """The source's knowledge in an rdflib graph queried with SPARQL property paths."""
    from kg.store.rdf import RdfStore

    return RdfStore.from_knowledge_base(source, prepared=prepared)


#: Backends by name: each takes the loaded embedded store and returns a store to query.
#: ``rdf`` reuses parsed SPARQL queries; ``rdf-text`` parses the query text every time.
BACKENDS: dict[str, Callable[[KnowledgeBase], KnowledgeBase]] = {
    "memory": lambda kb: kb,
    "neo4j": _neo4j_backend,
    "rdf": _rdf_backend,
    "rdf-text": lambda kb: _rdf_backend(kb, prepared=False),
}


def run_benchmark(
    dataset: str = "skillkg",
    backends: Sequence[str] = ("memory",),
    depths: Sequence[int] = (1, 2, 3, 4, 5, 6),
    queries: int = 1000,
    repeats: int = 5,
    seed: int = 0,
    data: Path | None = None,
    progress: bool = True,
    kinds: Sequence[str] = ("path", "reach"),
) -> dict[str, object]:
    """Run the benchmark and return a JSON-serialisable report."""
    unknown = [b for b in backends if b not in BACKENDS]
    if unknown:
        raise ValueError(f"unknown backend(s) {unknown}; available: {', '.join(BACKENDS)}")
    unknown = [k for k in kinds if k not in KINDS]
    if unknown:
        raise ValueError(f"unknown query kind(s) {unknown}; available: {', '.join(KINDS)}")
    source = load_dataset(dataset, data)
    workloads = {d: sample_queries(source, d, queries, seed) for d in depths}
    report: dict[str, object] = {
        "benchmark": "kb_query",
        "dataset": dataset,
        "entities": source.stats().entities,
        "triples": source.stats().triples,
        "queries_per_depth": queries,
        "repeats": repeats,
        "seed": seed,
        "machine": machine_info(),
        "results": {},
    }
    for backend in backends:
        kb = BACKENDS[backend](source)
        try:
            rows = [
                row
                for kind in kinds
                for row in benchmark_backend(kb, workloads, repeats, progress, kind)
            ]
        finally:
            if kb is not source:
                getattr(kb, "clear", lambda: None)()
                kb.close()
        report["results"][backend] = [asdict(row) for row in rows]  # type: ignore[index]
    return report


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


def plot(report: dict[str, object], path: Path) -> None:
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


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backends", "--backend", default="memory", help="comma-separated")
    parser.add_argument("--depths", default="1-6", help="e.g. 1-6 or 1,3,5")
    parser.add_argument("--dataset", default="skillkg", choices=["skillkg", "make-drink"])
    parser.add_argument("--data", type=Path, default=None, help="SkillKG data root")
    parser.add_argument("--queries", type=int, default=1000, help="queries per depth")
    parser.add_argument("--repeats", type=int, default=5, help="timed runs of each query")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--kinds", default="path,reach", help="query kinds: path, reach")
    parser.add_argument("--out", type=Path, default=None, help="write the JSON report here")
    args = parser.parse_args(argv)
    try:
        report = run_benchmark(
            dataset=args.dataset,
            backends=[b.strip() for b in args.backends.split(",") if b.strip()],
            depths=parse_depths(args.depths),
            queries=args.queries,
            repeats=args.repeats,
            seed=args.seed,
            data=args.data,
            kinds=[k.strip() for k in args.kinds.split(",") if k.strip()],
        )
    except (ValueError, OSError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    print(format_report(report))
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(report, indent=2) + "\n")
        args.out.with_suffix(".md").write_text(format_report(report) + "\n")
        plot(report, args.out.with_suffix(".png"))
        print(f"wrote {args.out} and its .md and .png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
