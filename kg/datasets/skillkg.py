"""Loaders for the two published SkillKG layouts.

* **split layout** (``split/``, the paper's embedding split): ``entities.dict`` and
  ``relations.dict`` (``id<TAB>name``), ``train.txt``, ``valid.txt`` and ``test.txt``
  (``head<TAB>relation<TAB>tail`` by name). Every line is kept, duplicates included.
* **meta layout** (``SkillKG-meta/`` and ``SkillKG/``): ``gt2id.txt``
  (``head_id<TAB>relation<TAB>tail_id``), ``entity2text.txt`` (``id<TAB>name``),
  ``entity2textlong.txt`` (``id<TAB>description``) and ``relations.txt`` (one name a line).

Every name is checked against :mod:`kg.schema` (layer suffix, relation); a malformed file
raises :class:`~kg.errors.DataFormatError` naming the file and the 1-based line.

Example:
    >>> data = load_skillkg(variant="meta")  # doctest: +SKIP
    >>> data.stats()["unique_triples"]  # doctest: +SKIP
    13148
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from kg.datasets import tsv
from kg.datasets.fetch import default_data_dir, is_complete
from kg.errors import ArgumentError, DataFormatError, DataNotFoundError, SchemaError
from kg.schema import RELATIONS, layer_of
from kg.store.base import Entity, KnowledgeBase, Triple

#: Environment variable naming a data root (a folder holding ``split/`` and ``SkillKG-meta/``).
DATA_ENV = "SKILLKG_DATA"
SPLIT_LAYOUT = "split"
META_LAYOUT = "meta"
#: Files each layout needs.
SPLIT_FILES: tuple[str, ...] = (
    "entities.dict",
    "relations.dict",
    "train.txt",
    "valid.txt",
    "test.txt",
)
META_FILES: tuple[str, ...] = (
    "gt2id.txt",
    "entity2text.txt",
    "entity2textlong.txt",
    "relations.txt",
)
#: The splits of the split layout, in file order.
SPLITS: tuple[str, ...] = ("train", "valid", "test")
#: Variant name to its folder inside a data root.
VARIANTS: dict[str, str] = {"split": "split", "meta": "SkillKG-meta", "skillkg": "SkillKG"}
#: Names in the published files that lack their layer suffix, and the entity they denote.
#: ``split/entities.dict`` holds both ``soybean_oil.o`` (id 82) and ``soybean_oil`` (id 941);
#: the loader keeps both ids (946 entities, as the paper's models saw them) and merges the second
#: into the first when it fills a knowledge base.
ERRATA: dict[str, str] = {"soybean_oil": "soybean_oil.o"}
TRIPLE_COLUMNS: tuple[str, ...] = ("head", "relation", "tail")
_FIX = "pass --data DIR, set SKILLKG_DATA=DIR, or run `skillkg data fetch`"


@dataclass(frozen=True, eq=False)
class SkillKGData:
    """One loaded SkillKG directory.

    Every triple frame has categorical columns ``head``, ``relation`` and ``tail`` whose
    categories are :attr:`entities` and :attr:`relations` in id order, so ``.cat.codes`` are ids.

    Attributes:
        layout: ``"split"`` or ``"meta"``.
        path: The directory the data was read from.
        entities: Entity names in id order.
        relations: Relation names in id order.
        descriptions: Entity name to long description (meta layout; empty for the split).
        triples: Split name to triple frame: ``train``/``valid``/``test`` (split layout, every
            line kept) or ``all`` (meta layout).
        notes: Known errata met while loading (e.g. a name without layer suffix).
    """

    layout: str
    path: Path
    entities: tuple[str, ...]
    relations: tuple[str, ...]
    descriptions: dict[str, str]
    triples: dict[str, pd.DataFrame]
    notes: tuple[str, ...] = field(default=())

    @property
    def splits(self) -> tuple[str, ...]:
        """The names of the triple frames, in file order."""
        return tuple(self.triples)

    def frame(self, split: str = "all") -> pd.DataFrame:
        """Return the triples of one split, or of all splits concatenated.

        Args:
            split: A split name (see :attr:`splits`) or ``"all"``.

        Returns:
            A new frame with categorical columns ``head``, ``relation``, ``tail`` and ``split``.

        Raises:
            ValueError: If the split is unknown; the message lists the choices.
        """
        names = self._split_names(split)
        kind = pd.CategoricalDtype(list(self.splits))
        parts = [
            self.triples[name].assign(
                split=pd.Categorical([name] * len(self.triples[name]), dtype=kind)
            )
            for name in names
        ]
        return pd.concat(parts, ignore_index=True)

    def unique_triples(self, split: str = "all") -> pd.DataFrame:
        """Return the distinct triples of a split (or of all), in order of first appearance."""
        names = self._split_names(split)
        frame = pd.concat([self.triples[name] for name in names], ignore_index=True)
        return frame.drop_duplicates(ignore_index=True)

    def stats(self) -> dict[str, object]:
        """Return counts as a JSON-ready dict.

        Keys: ``entities``, ``relations``, ``triples`` (lines), ``unique_triples`` (over all
        splits); the split layout adds ``splits`` (``lines`` and ``unique`` per split) and
        ``test_in_train`` (unique test triples that also appear in train).
        """
        out: dict[str, object] = {
            "entities": len(self.entities),
            "relations": len(self.relations),
            "triples": sum(len(frame) for frame in self.triples.values()),
            "unique_triples": len(self.unique_triples()),
        }
        if self.layout == SPLIT_LAYOUT:
            out["splits"] = {
                name: {"lines": len(frame), "unique": len(frame.drop_duplicates())}
                for name, frame in self.triples.items()
            }
            out["test_in_train"] = len(
                triple_keys(self.triples["test"]) & triple_keys(self.triples["train"])
            )
        return out

    def to_knowledge_base(self, kb: KnowledgeBase | None = None) -> KnowledgeBase:
        """Fill a knowledge base with the typed entities and the unique triples.

        Layers follow the name suffixes and knowledge types are inferred
        (:meth:`kg.store.base.Entity.from_name`); descriptions are kept. Names listed in
        :data:`ERRATA` are merged into the entity they denote. Everything is written in one
        all-or-nothing ``kb.add`` call.

        Args:
            kb: The store to fill; a new :class:`kg.store.memory.MemoryStore` when omitted.

        Returns:
            The filled store.
        """
        if kb is None:
            from kg.store.memory import MemoryStore

            kb = MemoryStore()
        entities: dict[str, Entity] = {}
        for name in self.entities:
            canonical = ERRATA.get(name, name)
            if canonical not in entities:
                description = self.descriptions.get(name, "")
                entities[canonical] = Entity.from_name(canonical, description=description)
        unique = self.unique_triples()
        triples = dict.fromkeys(
            Triple(ERRATA.get(head, head), relation, ERRATA.get(tail, tail))
            for head, relation, tail in zip(
                unique["head"], unique["relation"], unique["tail"], strict=True
            )
        )
        kb.add(list(entities.values()), list(triples))
        return kb

    def _split_names(self, split: str) -> tuple[str, ...]:
        if split == "all":
            return self.splits
        if split not in self.triples:
            raise ValueError(
                f"unknown split {split!r} for {self.path}; choose one of "
                f"{', '.join(('all', *self.splits))}"
            )
        return (split,)


def triple_keys(frame: pd.DataFrame) -> set[tuple[str, str, str]]:
    """Return the set of ``(head, relation, tail)`` name tuples of a triple frame."""
    return set(zip(frame["head"], frame["relation"], frame["tail"], strict=True))


def resolve_data_root(data: Path | None = None) -> Path:
    """Find the SkillKG data: ``data``, else ``$SKILLKG_DATA``, else the fetch cache.

    Args:
        data: An explicit data root or layout directory.

    Returns:
        The directory to load from.

    Raises:
        DataNotFoundError: If the named directory does not exist, or none is named and the
            fetch cache is empty; the message says how to provide the data.
    """
    if data is not None:
        return _existing_dir(Path(data).expanduser(), str(data))
    env = os.environ.get(DATA_ENV)
    if env:
        return _existing_dir(Path(env).expanduser(), f"{DATA_ENV}={env}")
    cache = default_data_dir()
    if is_complete(cache):
        return cache
    raise DataNotFoundError(
        f"no SkillKG data found (no --data, {DATA_ENV} unset, fetch cache {cache} empty); "
        f"{_FIX} to download it"
    )


def _existing_dir(path: Path, what: str) -> Path:
    if not path.is_dir():
        problem = "is not a directory" if path.exists() else "does not exist"
        raise DataNotFoundError(f"SkillKG data {what} {problem}; {_FIX}")
    return path


def detect_layout(path: Path) -> str | None:
    """Return ``"split"`` or ``"meta"`` for a layout directory, ``None`` for anything else."""
    if not path.is_dir():
        return None
    if any((path / name).is_file() for name in ("entities.dict", "relations.dict", "train.txt")):
        return SPLIT_LAYOUT
    if any((path / name).is_file() for name in ("gt2id.txt", "entity2text.txt")):
        return META_LAYOUT
    return None


def load_skillkg(path: Path | None = None, variant: str = "meta") -> SkillKGData:
    """Load a SkillKG directory in either published layout.

    Args:
        path: A layout directory (its layout is detected from its files, and ``variant`` is
            not used) or a data root holding ``split/``, ``SkillKG-meta/`` and ``SkillKG/``.
            When omitted, :func:`resolve_data_root` finds the root.
        variant: Which folder of a data root to load: ``"split"``, ``"meta"``
            (SkillKG-meta, the default) or ``"skillkg"`` (SkillKG, without meta nodes).

    Returns:
        The loaded data.

    Raises:
        ArgumentError: If ``variant`` is unknown (a ``ValueError`` too).
        DataNotFoundError: If the directory or one of its files is missing.
        DataFormatError: If a file is malformed (the message names file and line), or a file
            of entities, relations or triples holds none.
    """
    if variant not in VARIANTS:
        raise ArgumentError(f"unknown variant {variant!r}; choose one of {', '.join(VARIANTS)}")
    root = resolve_data_root(path)
    layout = detect_layout(root)
    if layout is None:
        folder = root / VARIANTS[variant]
        layout = detect_layout(folder)
        if layout is None:
            raise DataNotFoundError(
                f"{root} is neither a SkillKG layout directory (split: "
                f"{', '.join(SPLIT_FILES)}; meta: {', '.join(META_FILES)}) nor a data root "
                f"with a {VARIANTS[variant]}/ folder for variant {variant!r}; {_FIX}"
            )
        root = folder
    return _load_split(root) if layout == SPLIT_LAYOUT else _load_meta(root)


# ----------------------------------------------------------------------- parsing helpers


def _entity_name(name: str, path: Path, number: int, notes: list[str]) -> str:
    try:
        layer_of(name)
    except SchemaError as error:
        if name not in ERRATA:
            raise DataFormatError(path, str(error), line=number) from None
        notes.append(
            f"{path}:{number}: {name!r} has no layer suffix (known erratum); kept as its own id, "
            f"merged into {ERRATA[name]!r} in a knowledge base"
        )
    return name


def _relation_name(name: str, path: Path, number: int, notes: list[str]) -> str:
    if name not in RELATIONS:
        raise DataFormatError(
            path, f"unknown relation {name!r}; the schema knows {', '.join(RELATIONS)}", number
        )
    return name


def _read_dict(
    path: Path, check: Callable[[str, Path, int, list[str]], str], notes: list[str]
) -> tuple[tuple[str, ...], dict[int, int]]:
    """Read an ``id<TAB>name`` file; return names in id order and id to position."""
    ids: dict[int, int] = {}
    names: dict[str, int] = {}
    rows: list[tuple[int, str]] = []
    for number, (raw_id, name) in tsv.rows(path, ("id", "name")):
        ident = tsv.parse_id(raw_id, path, number)
        tsv.first_seen(ids, ident, path, number, "id")
        tsv.first_seen(names, name, path, number, "name")
        rows.append((ident, check(name, path, number, notes)))
    tsv.require_rows(path, len(rows), "names", "id<TAB>name")
    rows.sort()
    return tuple(name for _, name in rows), {ident: pos for pos, (ident, _) in enumerate(rows)}


def _read_triples(
    path: Path,
    columns: tuple[str, ...],
    entity: Callable[[str, int], int],
    relations: tuple[str, ...],
    source: str,
    entities: tuple[str, ...],
    required: bool = True,
) -> pd.DataFrame:
    """Read a triple file into a categorical frame; ``entity`` maps a field to a position.

    Raises:
        DataFormatError: If a line is malformed, or ``required`` and the file holds no triple.
    """
    relation_pos = {name: pos for pos, name in enumerate(relations)}
    heads, rels, tails = [], [], []
    for number, (head, relation, tail) in tsv.rows(path, columns):
        if relation not in relation_pos:
            _relation_name(relation, path, number, [])
        heads.append(entity(head, number))
        rels.append(tsv.lookup(relation_pos, relation, path, number, "relation", source))
        tails.append(entity(tail, number))
    if required:
        tsv.require_rows(path, len(heads), "triples", "<TAB>".join(columns))
    entity_index = pd.Index(entities)
    return pd.DataFrame(
        {
            "head": pd.Categorical.from_codes(heads, categories=entity_index),
            "relation": pd.Categorical.from_codes(rels, categories=pd.Index(relations)),
            "tail": pd.Categorical.from_codes(tails, categories=entity_index),
        }
    )


# ----------------------------------------------------------------------------- layouts
def _load_split(folder: Path) -> SkillKGData:
    tsv.require_files(folder, SPLIT_FILES, SPLIT_LAYOUT)
    notes: list[str] = []
    entities, _ = _read_dict(folder / "entities.dict", _entity_name, notes)
    relations, _ = _read_dict(folder / "relations.dict", _relation_name, notes)
    entity_pos = {name: pos for pos, name in enumerate(entities)}
    frames = {}
    for split in SPLITS:
        path = folder / f"{split}.txt"

        def entity(name: str, number: int, path: Path = path) -> int:
            return tsv.lookup(entity_pos, name, path, number, "entity", "entities.dict")

        # valid and test may be empty (a split of a small graph holds nothing out); train may not
        frames[split] = _read_triples(
            path, TRIPLE_COLUMNS, entity, relations, "relations.dict", entities, split == "train"
        )
    return SkillKGData(SPLIT_LAYOUT, folder, entities, relations, {}, frames, tuple(notes))


def _load_meta(folder: Path) -> SkillKGData:
    tsv.require_files(folder, META_FILES, META_LAYOUT)
    notes: list[str] = []
    entities, id_pos = _read_dict(folder / "entity2text.txt", _entity_name, notes)
    relations = _read_relations(folder / "relations.txt", notes)
    descriptions: dict[str, str] = {}
    path = folder / "entity2textlong.txt"
    seen: dict[int, int] = {}
    for number, (raw_id, text) in tsv.rows(path, ("id", "description"), rest=True):
        ident = tsv.parse_id(raw_id, path, number)
        name = entities[tsv.lookup(id_pos, ident, path, number, "entity id", "entity2text.txt")]
        tsv.first_seen(seen, ident, path, number, "id")
        descriptions[name] = text.strip()
    path = folder / "gt2id.txt"

    def entity(raw: str, number: int) -> int:
        ident = tsv.parse_id(raw, path, number)
        return tsv.lookup(id_pos, ident, path, number, "entity id", "entity2text.txt")

    frame = _read_triples(
        path, ("head_id", "relation", "tail_id"), entity, relations, "relations.txt", entities
    )
    return SkillKGData(
        META_LAYOUT, folder, entities, relations, descriptions, {"all": frame}, tuple(notes)
    )


def _read_relations(path: Path, notes: list[str]) -> tuple[str, ...]:
    names: dict[str, int] = {}
    for number, (name,) in tsv.rows(path, ("relation",)):
        tsv.first_seen(names, name, path, number, "relation")
        _relation_name(name, path, number, notes)
    tsv.require_rows(path, len(names), "relations", "one name a line")
    return tuple(names)
