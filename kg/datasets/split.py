"""A leakage-free train/valid/test split of SkillKG, and the named splits of the benchmark.

The published embedding split (``split/``, "paper") repeats triples and shares 304 of its 498
unique test triples with train. :func:`make_clean_split` builds a split from SkillKG-meta
that has neither problem:

1. deduplicate the triples and sort them by name (so the file order of the source does not
   matter), then shuffle them with ``numpy.random.default_rng(seed)``;
2. walk the shuffled triples and hold one out (for valid, then test) only while its head, its
   tail and its relation keep at least one triple in train, until the held-out share of
   ``ratios`` is reached.

So every entity and relation of valid and test also appears in train, no triple is in two
splits, and the same seed gives the same split. :func:`write_split` writes it in the split
layout with a ``MANIFEST.sha256`` (``sha256sum -c`` compatible) and a ``split.json``.

Example:
    >>> from kg.datasets import load_skillkg
    >>> clean = make_clean_split(load_skillkg(variant="meta"), seed=0)  # doctest: +SKIP
    >>> clean.counts()  # doctest: +SKIP
    {'train': 11270, 'valid': 939, 'test': 939}
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from kg.datasets.fetch import sha256_file
from kg.datasets.skillkg import (
    META_LAYOUT,
    SPLIT_LAYOUT,
    SPLITS,
    SkillKGData,
    detect_layout,
    load_skillkg,
)
from kg.errors import DataFormatError

#: The named splits :func:`load_named_split` knows (besides a path).
split_names: tuple[str, ...] = ("paper", "clean")
MANIFEST = "MANIFEST.sha256"
SPLIT_JSON = "split.json"
DEFAULT_RATIOS: tuple[float, float, float] = (12, 1, 1)
DATA_FILES: tuple[str, ...] = (
    "entities.dict",
    "relations.dict",
    "train.txt",
    "valid.txt",
    "test.txt",
)

Name = tuple[str, str, str]


class SplitFrames(NamedTuple):
    """Train, valid and test triples of a split (categorical ``head``/``relation``/``tail``).

    The categories of every frame are the split's entities and relations in id order.
    """

    train: pd.DataFrame
    valid: pd.DataFrame
    test: pd.DataFrame


@dataclass(frozen=True, eq=False)
class CleanSplit:
    """A leakage-free split built by :func:`make_clean_split`.

    Attributes:
        train: Train triples, sorted by name.
        valid: Valid triples, sorted by name.
        test: Test triples, sorted by name.
        entities: Entity names in id order (those of the source).
        relations: Relation names in id order (those of the source).
        seed: The seed of the shuffle.
        ratios: The train:valid:test ratios asked for.
        source: The source directory's name (e.g. ``SkillKG-meta``).
        source_sha256: SHA-256 of the source's sorted unique triples (``h<TAB>r<TAB>t`` lines).
    """

    train: pd.DataFrame
    valid: pd.DataFrame
    test: pd.DataFrame
    entities: tuple[str, ...]
    relations: tuple[str, ...]
    seed: int
    ratios: tuple[float, float, float]
    source: str
    source_sha256: str

    def frames(self) -> SplitFrames:
        """Return the three triple frames."""
        return SplitFrames(self.train, self.valid, self.test)

    def counts(self) -> dict[str, int]:
        """Return the number of triples per split."""
        return {name: len(frame) for name, frame in zip(SPLITS, self.frames(), strict=True)}


def make_clean_split(
    data: SkillKGData, seed: int = 0, ratios: tuple[float, float, float] = DEFAULT_RATIOS
) -> CleanSplit:
    """Build a deterministic, leakage-free split of the unique triples of ``data``.

    Args:
        data: The source (SkillKG-meta for the benchmark's "clean" split; any layout works,
            all its splits are pooled).
        seed: Seed of the shuffle; the same seed gives the same split.
        ratios: Train, valid and test shares (only their proportions matter). Fewer triples
            are held out if coverage of entities and relations in train does not allow more.

    Returns:
        The split.

    Raises:
        ValueError: If ``ratios`` is not three non-negative numbers with a positive train share.
    """
    if len(ratios) != 3 or min(ratios) < 0 or ratios[0] <= 0:
        raise ValueError(
            f"ratios must be three non-negative numbers (train, valid, test) with train > 0, "
            f"got {ratios!r}"
        )
    unique = sorted(_names(data.unique_triples()))
    total = sum(ratios)
    n_valid = round(len(unique) * ratios[1] / total)
    n_test = round(len(unique) * ratios[2] / total)
    entity_degree = Counter(head for head, _, _ in unique) + Counter(tail for _, _, tail in unique)
    relation_count = Counter(relation for _, relation, _ in unique)
    held: list[int] = []
    for index in np.random.default_rng(seed).permutation(len(unique)).tolist():
        if len(held) == n_valid + n_test:
            break
        head, relation, tail = unique[index]
        ends = Counter((head, tail))
        if relation_count[relation] > 1 and all(entity_degree[e] > c for e, c in ends.items()):
            held.append(index)
            relation_count[relation] -= 1
            entity_degree.subtract(ends)
    valid, test = set(held[:n_valid]), set(held[n_valid:])
    parts = {
        "train": [t for i, t in enumerate(unique) if i not in valid and i not in test],
        "valid": [t for i, t in enumerate(unique) if i in valid],
        "test": [t for i, t in enumerate(unique) if i in test],
    }
    frames = {name: _frame(rows, data.entities, data.relations) for name, rows in parts.items()}
    return CleanSplit(
        train=frames["train"],
        valid=frames["valid"],
        test=frames["test"],
        entities=data.entities,
        relations=data.relations,
        seed=int(seed),
        ratios=tuple(ratios),
        source=data.path.name,
        source_sha256=hashlib.sha256(_lines(unique).encode()).hexdigest(),
    )


def source_sha256(data: SkillKGData) -> str:
    """Return the SHA-256 of the sorted unique triples of ``data`` (``h<TAB>r<TAB>t`` lines).

    It identifies the source of a clean split independently of file order and location.
    """
    return hashlib.sha256(_lines(sorted(_names(data.unique_triples()))).encode()).hexdigest()


def write_split(split: CleanSplit, out_dir: Path) -> Path:
    """Write a split in the split layout, with ``MANIFEST.sha256`` and ``split.json``.

    Files are written atomically (a temporary file, then a rename) and their content depends
    only on the split, so the same split always gives the same bytes.

    Args:
        split: The split.
        out_dir: The folder to write (created if needed; our files in it are replaced).

    Returns:
        The path of ``MANIFEST.sha256``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    contents = {
        "entities.dict": "".join(f"{i}\t{name}\n" for i, name in enumerate(split.entities)),
        "relations.dict": "".join(f"{i}\t{name}\n" for i, name in enumerate(split.relations)),
    }
    for name, frame in zip(SPLITS, split.frames(), strict=True):
        contents[f"{name}.txt"] = _lines(sorted(_names(frame)))
    digests = {name: hashlib.sha256(text.encode()).hexdigest() for name, text in contents.items()}
    info = {
        "seed": split.seed,
        "ratios": list(split.ratios),
        "source": split.source,
        "source_sha256": split.source_sha256,
        "method": "dedupe, sort, shuffle with numpy default_rng(seed), hold out while head, "
        "tail and relation keep a train triple",
        "counts": {
            **split.counts(),
            "entities": len(split.entities),
            "relations": len(split.relations),
        },
        "sha256": digests,
    }
    contents[SPLIT_JSON] = json.dumps(info, indent=2, sort_keys=True) + "\n"
    digests[SPLIT_JSON] = hashlib.sha256(contents[SPLIT_JSON].encode()).hexdigest()
    contents[MANIFEST] = "".join(f"{digests[name]}  {name}\n" for name in sorted(digests))
    for name, text in contents.items():
        _write_atomic(out / name, text)
    return out / MANIFEST


def verify_manifest(folder: Path) -> list[str]:
    """Check the files of a written split against its ``MANIFEST.sha256``.

    Returns:
        The names of files that are missing or whose SHA-256 differs (empty when all agree).

    Raises:
        DataFormatError: If the manifest is missing a checksum or a file name on a line.
    """
    path = Path(folder) / MANIFEST
    bad = []
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        digest, sep, name = line.partition("  ")
        if not sep or len(digest) != 64 or not name:
            raise DataFormatError(path, "expected '<sha256>  <file name>'", line=number)
        target = path.parent / name
        if not target.is_file() or sha256_file(target) != digest:
            bad.append(name)
    return bad


def load_named_split(
    name_or_path: str | Path,
    data_root: Path | None = None,
    seed: int = 0,
    cache: Path | None = None,
) -> SplitFrames:
    """Load the train/valid/test triples of a named split or of a split-layout folder.

    Args:
        name_or_path: ``"paper"`` (the published ``split/``, every line kept), ``"clean"``
            (:func:`make_clean_split` of SkillKG-meta) or a folder in the split layout.
        data_root: Where the SkillKG data lives (see :func:`resolve_data_root`).
        seed: Seed of the clean split.
        cache: For ``"clean"``: a folder holding a split written by :func:`write_split`; it is
            read when its seed, source and manifest agree, else (re)built and written there.

    Returns:
        The three frames.

    Raises:
        ValueError: If the name is neither a known split nor a split-layout folder.
    """
    if isinstance(name_or_path, str) and name_or_path in split_names:
        if name_or_path == "paper":
            return _split_frames(load_skillkg(data_root, variant="split"), "paper")
        return _clean_frames(load_skillkg(data_root, variant="meta"), seed, cache)
    path = Path(name_or_path)
    if not path.is_dir():
        raise ValueError(
            f"unknown split {str(name_or_path)!r}: use one of {', '.join(split_names)} or a "
            "folder in the split layout (entities.dict, relations.dict, train/valid/test.txt)"
        )
    return _split_frames(load_skillkg(path, variant="split"), str(path))


def _clean_frames(data: SkillKGData, seed: int, cache: Path | None) -> SplitFrames:
    if data.layout != META_LAYOUT:
        raise ValueError(f"the clean split is built from the meta layout; {data.path} is not")
    if cache is not None:
        cache = Path(cache)
        info_path = cache / SPLIT_JSON
        if info_path.is_file() and detect_layout(cache) == SPLIT_LAYOUT:
            info = json.loads(info_path.read_text(encoding="utf-8"))
            fresh = (
                info.get("seed") == seed
                and info.get("ratios") == list(DEFAULT_RATIOS)
                and info.get("source_sha256") == source_sha256(data)
            )
            if fresh and not verify_manifest(cache):
                return _split_frames(load_skillkg(cache), str(cache))
    clean = make_clean_split(data, seed=seed)
    if cache is not None:
        write_split(clean, cache)
    return clean.frames()


def _split_frames(data: SkillKGData, name: str) -> SplitFrames:
    if data.layout != SPLIT_LAYOUT:
        raise ValueError(f"split {name!r}: {data.path} is in the {data.layout} layout, not split")
    return SplitFrames(*(data.triples[split] for split in SPLITS))


def _names(frame: pd.DataFrame) -> list[Name]:
    return list(zip(frame["head"], frame["relation"], frame["tail"], strict=True))


def _lines(rows: list[Name]) -> str:
    return "".join(f"{h}\t{r}\t{t}\n" for h, r, t in rows)


def _frame(rows: list[Name], entities: tuple[str, ...], relations: tuple[str, ...]) -> pd.DataFrame:
    entity_kind = pd.CategoricalDtype(pd.Index(entities))
    relation_kind = pd.CategoricalDtype(pd.Index(relations))
    heads, rels, tails = zip(*rows, strict=True) if rows else ((), (), ())
    return pd.DataFrame(
        {
            "head": pd.Categorical(heads, dtype=entity_kind),
            "relation": pd.Categorical(rels, dtype=relation_kind),
            "tail": pd.Categorical(tails, dtype=entity_kind),
        }
    )


def _write_atomic(path: Path, text: str) -> None:
    handle, temp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="\n") as stream:
            stream.write(text)
        os.chmod(temp, 0o644)
        os.replace(temp, path)
    except BaseException:
        Path(temp).unlink(missing_ok=True)
        raise
