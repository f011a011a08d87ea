"""A small reader of the WordNet 3.0 database files (Debian's ``wordnet-base`` package).

Nothing is downloaded: the files are read from :data:`DEFAULT_ROOT` (``/usr/share/wordnet``,
where ``apt-get install wordnet-base`` puts them) or ``$SKILLKG_WORDNET``. Index files are
parsed on first use of a part of speech; a synset is read by seeking to its byte offset in the
data file (WordNet's offsets are byte offsets), so a look-up costs one seek.

Example:
    >>> wn = WordNet()  # doctest: +SKIP
    >>> "spoon" in wn.hypernym_lemmas("teaspoon", "n")  # doctest: +SKIP
    True
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass
from pathlib import Path

from kg.errors import DataNotFoundError

#: Where Debian's ``wordnet-base`` installs the database.
DEFAULT_ROOT = Path("/usr/share/wordnet")
#: Environment variable naming another WordNet ``dict`` directory.
ROOT_VARIABLE = "SKILLKG_WORDNET"
POS_FILES: dict[str, str] = {"n": "noun", "v": "verb", "a": "adj", "r": "adv"}


@dataclass(frozen=True)
class Synset:
    """One WordNet synset.

    Attributes:
        offset: Byte offset in its data file (the synset id within a part of speech).
        pos: ``n``, ``v``, ``a`` or ``r``.
        lemmas: Its words, lower case, spaces as underscores.
        hypernyms: Offsets of its hypernyms (``@`` and ``@i`` pointers), same part of speech.
        gloss: The definition and examples.
    """

    offset: int
    pos: str
    lemmas: tuple[str, ...]
    hypernyms: tuple[int, ...]
    gloss: str


@dataclass(frozen=True)
class IndexEntry:
    """A lemma's entry in an index file: its synsets (most frequent first) and tagged count."""

    offsets: tuple[int, ...]
    tagged_senses: int


class WordNet:
    """WordNet look-ups: synsets, synonyms, hypernyms and sense counts.

    Args:
        root: The ``dict`` directory; ``$SKILLKG_WORDNET`` or :data:`DEFAULT_ROOT` when omitted.

    Raises:
        DataNotFoundError: If the directory lacks the WordNet files.
    """

    def __init__(self, root: str | os.PathLike | None = None) -> None:
        self.root = Path(root or os.environ.get(ROOT_VARIABLE) or DEFAULT_ROOT)
        if not (self.root / "index.verb").is_file() or not (self.root / "data.noun").is_file():
            raise DataNotFoundError(
                f"no WordNet database in {self.root}: install Debian's wordnet-base package "
                f"(apt-get install wordnet-base) or set {ROOT_VARIABLE} to a WordNet 3.0 dict "
                "directory"
            )
        self._index: dict[str, dict[str, IndexEntry | None]] = {}
        self._cache: dict[tuple[str, int], Synset] = {}

    def entry(self, lemma: str, pos: str) -> IndexEntry | None:
        """The index entry of a lemma (spaces or underscores), or ``None``.

        Index files are sorted by lemma: a binary search over the file's bytes finds the line
        (about 17 seeks), so nothing is loaded up front.
        """
        key = lemma.lower().replace(" ", "_")
        cache = self._index.setdefault(pos, {})
        if key not in cache:
            line = self._search(self.root / f"index.{POS_FILES[pos]}", key)
            cache[key] = _parse_index(line) if line else None  # type: ignore[assignment]
        return cache[key]

    def _search(self, path: Path, key: str) -> str | None:
        target = key.encode("latin-1", "replace")
        with open(path, "rb") as handle:
            size = handle.seek(0, os.SEEK_END)
            low, high = 0, size
            while low < high:
                middle = (low + high) // 2
                handle.seek(middle)
                if middle:
                    handle.readline()  # to the start of the next line
                start = handle.tell()
                line = handle.readline()
                if not line:
                    high = middle
                    continue
                word = line.split(b" ", 1)[0]
                if line.startswith(b" ") or word < target:
                    low = max(start, middle + 1) if start > middle else middle + 1
                elif word > target:
                    high = middle
                else:
                    return line.decode("latin-1")
            handle.seek(low)
            if low:
                handle.readline()
            for line in handle:  # the last few lines the bisection may step over
                word = line.split(b" ", 1)[0]
                if word == target:
                    return line.decode("latin-1")
                if word > target and not line.startswith(b" "):
                    return None
        return None

    def has(self, lemma: str, pos: str) -> bool:
        """Whether WordNet knows ``lemma`` as that part of speech."""
        return self.entry(lemma, pos) is not None

    def tagged_count(self, lemma: str, pos: str) -> int:
        """How many of the lemma's senses of that part of speech were tagged in SemCor."""
        found = self.entry(lemma, pos)
        return found.tagged_senses if found else 0

    def synset(self, offset: int, pos: str) -> Synset:
        """The synset at ``offset`` of part of speech ``pos``."""
        key = (pos, offset)
        if key not in self._cache:
            with open(self.root / f"data.{POS_FILES[pos]}", "rb") as handle:
                handle.seek(offset)
                line = handle.readline().decode("latin-1")
            self._cache[key] = _parse_synset(line, pos)
        return self._cache[key]

    def synsets(self, lemma: str, pos: str) -> list[Synset]:
        """The synsets of a lemma, most frequent sense first."""
        found = self.entry(lemma, pos)
        return [self.synset(o, pos) for o in found.offsets] if found else []

    def synonyms(self, lemma: str, pos: str, senses: int = 1) -> list[str]:
        """Lemmas sharing one of the first ``senses`` synsets (spaces for underscores)."""
        out: dict[str, None] = {}
        for synset in self.synsets(lemma, pos)[:senses]:
            out |= dict.fromkeys(x.replace("_", " ") for x in synset.lemmas)
        return list(out)

    @functools.lru_cache(maxsize=4096)  # noqa: B019 - one reader per process, bounded
    def hypernym_lemmas(self, lemma: str, pos: str, senses: int = 2, depth: int = 6) -> frozenset:
        """Lemmas of the hypernyms (up to ``depth`` levels) of the first ``senses`` synsets."""
        out: set[str] = set()
        frontier = [s.offset for s in self.synsets(lemma, pos)[:senses]]
        seen: set[int] = set(frontier)
        for _ in range(depth):
            following = []
            for offset in frontier:
                for parent in self.synset(offset, pos).hypernyms:
                    if parent not in seen:
                        seen.add(parent)
                        following.append(parent)
                        out |= {x.replace("_", " ") for x in self.synset(parent, pos).lemmas}
            frontier = following
        return frozenset(out)


def _parse_index(line: str) -> IndexEntry:
    fields = line.split()
    synsets, pointers = int(fields[2]), int(fields[3])
    tagged = int(fields[5 + pointers])
    offsets = tuple(int(x) for x in fields[6 + pointers : 6 + pointers + synsets])
    return IndexEntry(offsets, tagged)


def _parse_synset(line: str, pos: str) -> Synset:
    data, _, gloss = line.partition(" | ")
    fields = data.split()
    offset = int(fields[0])
    words = int(fields[3], 16)
    lemmas = tuple(_strip_marker(fields[4 + 2 * i]).lower() for i in range(words))
    at = 4 + 2 * words
    pointers = int(fields[at])
    hypernyms = []
    for i in range(pointers):
        symbol, target, target_pos = fields[at + 1 + 4 * i : at + 4 + 4 * i]
        if symbol in ("@", "@i") and target_pos[0] == pos[0]:
            hypernyms.append(int(target))
    return Synset(offset, pos, lemmas, tuple(hypernyms), gloss.strip())


def _strip_marker(word: str) -> str:
    """Adjective lemmas may end in a syntactic marker such as ``(a)``."""
    return word.split("(")[0]


@functools.cache
def default_wordnet() -> WordNet | None:
    """The WordNet of the default location, or ``None`` when it is not installed."""
    try:
        return WordNet()
    except DataNotFoundError:
        return None
