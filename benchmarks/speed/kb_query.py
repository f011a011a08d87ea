"""Knowledge-base query benchmark: path-query time and memory by depth (the paper's Figure 5).

Two kinds of query, each of depth ``d``, start at an entity:

* ``path``: follow a relation path of ``d`` out-edges
  (``Make_Coffee_a.t -start-> · -next-> · -object-> ·``) and return every entity at its end;
* ``reach``: return every entity within ``d`` out-hops, whatever the relations
  (Cypher's ``(n)-[*1..d]->(m)``), a heavier query whose answer grows with the depth.

The workload is drawn once, from seeded random walks over the graph, so each path exists, and
the same queries run on every backend.

Run ``skillkg bench kb-query --backends memory --depths 1-6`` (or
``python -m benchmarks.speed.kb_query``; see ``--help``). The Markdown table, the goals and the
plot are in :mod:`benchmarks.speed.kb_query_report`.
"""

from __future__ import annotations

import gc
import random
import shutil
import tempfile
import time
import tracemalloc
import weakref
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from benchmarks.common.cli import fail, names, publish, run_or_exit
from benchmarks.common.machine import machine_info
from benchmarks.common.runs import default_out

if TYPE_CHECKING:
    import numpy as np

    from kg.store import KnowledgeBase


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
    import numpy as np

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
    import numpy as np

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
    import numpy as np
    from tqdm import tqdm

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
    from kg.store import MemoryStore

    if name == "skillkg":
        from kg.datasets import load_skillkg

        return load_skillkg(data, variant="meta").to_knowledge_base(MemoryStore())
    if name == "make-drink":
        from kg.makedrink import build_make_drink_kb, load_catalogue

        return build_make_drink_kb(load_catalogue(None))
    raise ValueError(f"unknown dataset {name!r}; use skillkg or make-drink")


def neo4j_available() -> tuple[bool, str]:
    """Whether a Neo4j server answers with the configured settings, and why not."""
    from kg.neo4j_server import check_bolt, connection_settings

    try:
        settings = connection_settings()
        check_bolt(settings.uri, settings.user, settings.password, timeout_s=5.0)
    except Exception as error:  # any failure means: no Neo4j here, and say why
        return False, f"no Neo4j server answers ({' '.join(str(error).split())[:160]})"
    return True, ""


def _opened(address: str, source: KnowledgeBase, replace: bool = False) -> KnowledgeBase:
    """The store at ``address`` (:func:`kg.store.open`) holding exactly the source's knowledge."""
    from kg.store import open as open_store

    store = open_store(address)
    try:
        if replace:
            store.clear()  # type: ignore[attr-defined]
        store.add(source.entities(), source.triples())
    except BaseException:
        store.close()
        raise
    return store


def _file_backend(source: KnowledgeBase) -> KnowledgeBase:
    """The source's knowledge in a file store in a temporary folder (removed with the store)."""
    folder = tempfile.mkdtemp(prefix="skillkg-kb-query-")
    store = _opened(f"sqlite:///{folder}/kb.sqlite", source)
    weakref.finalize(store, shutil.rmtree, folder, ignore_errors=True)
    return store


def _neo4j_backend(source: KnowledgeBase) -> KnowledgeBase:
    """The source's knowledge in the Neo4j test server (its own namespace, replaced)."""
    from kg.store.address import neo4j_address

    return _opened(neo4j_address("bench-kb-query"), source, replace=True)


def _rdf_backend(source: KnowledgeBase, prepared: bool = True) -> KnowledgeBase:
    """The source's knowledge in an rdflib graph queried with SPARQL property paths."""
    from kg.store.rdf import RdfStore

    return RdfStore.from_knowledge_base(source, prepared=prepared)


#: Backends by name: each takes the loaded embedded store and returns a store to query, opened
#: with ``kg.store.open`` (``file``: a SQLite file; ``neo4j``: a namespace of the configured
#: server). ``rdf`` reuses parsed SPARQL queries; ``rdf-text`` parses the query text every time.
BACKENDS: dict[str, Callable[[KnowledgeBase], KnowledgeBase]] = {
    "memory": lambda kb: kb,
    "file": _file_backend,
    "neo4j": _neo4j_backend,
    "rdf": lambda kb: _opened("rdf:", kb),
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


#: Datasets the benchmark can load (:func:`load_dataset`).
DATASETS: tuple[str, ...] = ("skillkg", "make-drink")


def _depths(text: str) -> list[int]:
    try:
        return parse_depths(text)
    except ValueError as error:
        raise typer.BadParameter(f"{error} (e.g. 1-6 or 1,3,5)", param_hint="--depths") from None


def command(
    backends: Annotated[
        str, typer.Option(help=f"Comma-separated: {', '.join(BACKENDS)}.")
    ] = "memory",
    depths: Annotated[str, typer.Option(help="Query depths, e.g. 1-6 or 1,3,5.")] = "1-6",
    dataset: Annotated[str, typer.Option(help="skillkg (SkillKG-meta) or make-drink.")] = (
        "skillkg"
    ),
    data: Annotated[Path | None, typer.Option(help="SkillKG data root.")] = None,
    queries: Annotated[int, typer.Option(min=1, help="Queries per depth.")] = 1000,
    repeats: Annotated[int, typer.Option(min=1, help="Timed runs of each query.")] = 5,
    seed: Annotated[int, typer.Option(help="Seed of the drawn workload.")] = 0,
    kinds: Annotated[str, typer.Option(help=f"Comma-separated: {', '.join(KINDS)}.")] = (
        "path,reach"
    ),
    out: Annotated[
        Path | None,
        typer.Option(help="JSON report (.md, .png beside); default: a new run under runs/."),
    ] = None,
) -> None:
    """Path-query time and memory by depth on each knowledge-base backend (Figure 5)."""
    from benchmarks.speed.kb_query_report import format_report, plot

    chosen = names(backends, "--backends", BACKENDS, "backend")
    query_kinds = names(kinds, "--kinds", KINDS, "query kind")
    if dataset not in DATASETS:
        raise typer.BadParameter(
            f"unknown dataset {dataset!r}; use {', '.join(DATASETS)}", param_hint="--dataset"
        )
    if "neo4j" in chosen:
        ok, why = neo4j_available()
        if not ok:
            raise fail(f"{why}; start one with `skillkg kb neo4j start` or drop neo4j")
    report = run_or_exit(
        run_benchmark, dataset, chosen, _depths(depths), queries, repeats, seed, data,
        kinds=query_kinds,
    )  # fmt: skip
    publish(
        report,
        default_out(out, "kb-query", "kb_query.json"),
        format_report(report),
        plot=lambda path: plot(report, path),
    )


if __name__ == "__main__":
    typer.run(command)
