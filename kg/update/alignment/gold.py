"""The hand-checked gold alignment of SkillKG names (``data/gold_pairs.tsv``; see its README).

Each row names a *query* that string matching against DBpedia leaves unresolved and the
SkillKG entity it is (or is a kind, form or package of), or ``-`` when SkillKG holds none.
Three groups: ``missed`` (the 122 objects of ``obj_not_in_wiki.txt``), ``external`` (names the
retrieved DBpedia triples brought in that SkillKG does not use, e.g. ``teas.o``) and
``duplicate`` (SkillKG entities that name another SkillKG entity's thing, e.g. ``icebox.o``).
A fixed ``dev`` / ``test`` column (a hash of the query) keeps threshold and weight selection
(dev) apart from the reported numbers (test).

:func:`gold_task` builds the :class:`~kg.update.alignment.task.AlignmentTask`: the graph is
SkillKG-meta plus the retrieved triples as published (raw names: the graph as fusion leaves it
before alignment); candidates are the SkillKG objects, agents and locations the endpoint
resolves (all but the 122 missed ones).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from kg.errors import DataFormatError
from kg.update.alignment.task import AlignmentTask

GOLD_FILE = "gold_pairs.tsv"
GROUPS = ("missed", "external", "duplicate")
SPLITS = ("dev", "test")
KINDS = ("same", "kind", "form", "packaged", "none", "part", "place")
_COLUMNS = ["query", "target", "group", "kind", "split"]


@dataclass(frozen=True)
class GoldPair:
    """One row of the gold set (``target`` ``None``: no counterpart in SkillKG)."""

    query: str
    target: str | None
    group: str
    kind: str
    split: str


def gold_path() -> Path:
    """The packaged gold file."""
    return Path(str(resources.files("kg.update.alignment") / "data" / GOLD_FILE))


def load_gold(path: str | Path | None = None) -> list[GoldPair]:
    """Reads the gold pairs (default: the packaged file).

    Raises:
        DataFormatError: A wrong header, column value or repeated query (file and line).
    """
    path = Path(path) if path is not None else gold_path()
    with path.open(encoding="utf-8", newline="") as f:
        reader = csv.reader(f, delimiter="\t")
        header = next(reader, None)
        if header != _COLUMNS:
            raise DataFormatError(path, f"header must be {'<TAB>'.join(_COLUMNS)}", line=1)
        pairs, seen = [], set()
        for number, row in enumerate(reader, start=2):
            if len(row) != len(_COLUMNS):
                raise DataFormatError(path, f"{len(row)} columns, expected 5", line=number)
            query, target, group, kind, split = row
            for value, allowed, what in ((group, GROUPS, "group"), (kind, KINDS, "kind")):
                if value not in allowed:
                    raise DataFormatError(path, f"{what} {value!r} not in {allowed}", number)
            if split not in SPLITS:
                raise DataFormatError(path, f"split {split!r} not in {SPLITS}", line=number)
            if query in seen:
                raise DataFormatError(path, f"query {query!r} repeated", line=number)
            seen.add(query)
            pairs.append(GoldPair(query, None if target == "-" else target, group, kind, split))
    return pairs


@dataclass(frozen=True)
class GoldSources:
    """What the gold task is built from (:func:`load_gold_sources`).

    Attributes:
        kb_triples: SkillKG-meta's triples.
        external_triples: The retrieved DBpedia triples as published (raw names).
        missed: The names string matching did not find (``obj_not_in_wiki.txt``).
        descriptions: SkillKG's descriptions (``entity2textlong.txt``), else the abstract the
            endpoint serves for the name (:func:`kg.sparql_server.dataset.read_abstracts`).
        path: The SkillKG-meta folder read.
    """

    kb_triples: list[tuple[str, str, str]]
    external_triples: list[tuple[str, str, str]]
    missed: set[str]
    descriptions: dict[str, str]
    path: str


def load_gold_sources(data: str | Path | None = None) -> GoldSources:
    """Reads SkillKG-meta and its construction files (default root ``$SKILLKG_DATA``).

    Raises:
        DataNotFoundError: The SkillKG data is not there.
    """
    from kg.datasets import load_skillkg
    from kg.sparql_server.dataset import (
        construction_dir,
        read_abstracts,
        read_names,
        read_triples,
    )

    loaded = load_skillkg(Path(data) if data is not None else None, variant="meta")
    kb = loaded.to_knowledge_base()
    triples = [(t.head, t.relation, t.tail) for t in kb.triples()]
    root = construction_dir(Path(loaded.path).parent)
    external = read_triples(root / "first_search" / "db_triple_list.txt")[0]
    second = root / "second_search" / "db_triple_list2.txt"
    if second.is_file():
        external += read_triples(second)[0]
    missed = set(read_names(root / "first_search" / "obj_not_in_wiki.txt"))
    descriptions = read_abstracts(root) | {k: v for k, v in loaded.descriptions.items() if v}
    return GoldSources(triples, external, missed, descriptions, str(loaded.path))


def gold_task(
    kb_triples: list[tuple[str, str, str]],
    external_triples: list[tuple[str, str, str]],
    missed: set[str],
    pairs: list[GoldPair] | None = None,
    split: str | None = None,
    descriptions: dict[str, str] | None = None,
) -> AlignmentTask:
    """The gold alignment task over SkillKG-meta and the retrieved triples.

    Args:
        kb_triples: The knowledge base's triples (SkillKG-meta).
        external_triples: The retrieved DBpedia triples (raw names).
        missed: Names the endpoint does not resolve (never candidates).
        pairs: Gold pairs (default :func:`load_gold`).
        split: ``dev``, ``test`` or ``None`` (all).
        descriptions: Name -> description (SkillKG's ``entity2textlong.txt``, the endpoint's
            abstracts); kept for the task's queries and candidates.
    """
    pairs = [p for p in (pairs or load_gold()) if split is None or p.split == split]
    graph = list(dict.fromkeys([*kb_triples, *external_triples]))
    kb_names = {n for h, _, t in kb_triples for n in (h, t)}
    candidates = sorted(n for n in kb_names if n.endswith((".o", ".i", ".l")) and n not in missed)
    queries = tuple(p.query for p in pairs)
    wanted = {*queries, *candidates}
    return AlignmentTask(
        name=f"gold-{split or 'all'}",
        triples=tuple(graph),
        queries=queries,
        candidates=tuple(candidates),
        targets=tuple(p.target for p in pairs),
        descriptions={n: d for n, d in (descriptions or {}).items() if n in wanted and d},
    )
