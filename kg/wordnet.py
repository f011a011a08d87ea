"""The project's one reader of WordNet 3.0, as Debian's ``wordnet-base`` package installs it.

Nothing is downloaded: the ``dict`` files are read from ``$SKILLKG_WORDNET`` or
:data:`DEFAULT_WORDNET_DIR` (``/usr/share/wordnet``, where ``apt-get install wordnet-base``
puts them). Every part of speech (``n``, ``v``, ``a``, ``r``) is served in two ways:

* **Look-ups** (the rules extractor, the aligners): an index file is sorted by lemma, so
  :meth:`WordNet.entry` binary-searches its bytes (about 17 seeks) and nothing is loaded up
  front; a synset is read by seeking to its byte offset in the data file (WordNet's offsets
  are byte offsets). Both are cached.
* **The whole database** (the SPARQL endpoint's WordNet graph): :meth:`WordNet.iter_synsets`
  reads a data file once, in file order.

:meth:`WordNet.morphy` is WordNet's base-form finder (exception lists, then the suffix rules
of ``morphy(7WN)``).

Example:
    >>> wn = load_wordnet()  # doctest: +SKIP
    >>> "refrigerator" in wn.synonyms("icebox", "n")  # doctest: +SKIP
    True
    >>> wn.morphy("teas")  # doctest: +SKIP
    ('tea',)
"""

from __future__ import annotations

import functools
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from kg.errors import DataNotFoundError

#: Environment variable naming a WordNet ``dict`` directory.
ENV_WORDNET = "SKILLKG_WORDNET"
#: Where Debian's ``wordnet-base`` puts the database.
DEFAULT_WORDNET_DIR = Path("/usr/share/wordnet")
#: Part-of-speech letter -> the suffix of its files (``index.noun``, ``data.noun``, ``noun.exc``).
POS_FILES: dict[str, str] = {"n": "noun", "v": "verb", "a": "adj", "r": "adv"}
#: Pointer symbols read as hypernyms: ``@`` hypernym, ``@i`` instance hypernym.
HYPERNYM_POINTERS = frozenset({"@", "@i"})
#: The suffix rules of WordNet's ``morphy`` per part of speech (``morphy(7WN)``, "Rules of
#: Detachment"): ``(suffix, ending)`` replaces a final ``suffix`` by ``ending``.
MORPHY_RULES: dict[str, tuple[tuple[str, str], ...]] = {
    "n": (
        ("s", ""),
        ("ses", "s"),
        ("xes", "x"),
        ("zes", "z"),
        ("ches", "ch"),
        ("shes", "sh"),
        ("men", "man"),
        ("ies", "y"),
    ),
    "v": (
        ("s", ""),
        ("ies", "y"),
        ("es", "e"),
        ("es", ""),
        ("ed", "e"),
        ("ed", ""),
        ("ing", "e"),
        ("ing", ""),
    ),
    "a": (("er", ""), ("est", ""), ("er", "e"), ("est", "e")),
    "r": (),
}


class WordNetError(DataNotFoundError):
    """The WordNet database is missing or unreadable, or a part of speech is unknown."""


@dataclass(frozen=True)
class Synset:
    """One WordNet synset.

    Attributes:
        offset: Byte offset in its data file (the synset id within a part of speech).
        pos: ``n``, ``v``, ``a`` or ``r``.
        lemmas: Its words, lower case, ``_`` between the parts (``ice_box``), in file order.
        hypernyms: Offsets of its hypernyms (``@`` and ``@i`` pointers), same part of speech.
        gloss: The definition and examples.
    """

    offset: int
    pos: str
    lemmas: tuple[str, ...]
    hypernyms: tuple[int, ...]
    gloss: str

    @property
    def id(self) -> str:
        """WordNet's 8-digit form of the offset (``00001740``)."""
        return f"{self.offset:08d}"


@dataclass(frozen=True)
class IndexEntry:
    """A lemma's entry in an index file: its synsets (most frequent first) and tagged count."""

    offsets: tuple[int, ...]
    tagged_senses: int


def wordnet_dir(path: str | os.PathLike[str] | None = None) -> Path:
    """The WordNet directory: ``path``, else ``$SKILLKG_WORDNET``, else Debian's."""
    if path is not None:
        return Path(path)
    return Path(os.environ.get(ENV_WORDNET) or DEFAULT_WORDNET_DIR)


def _check_pos(pos: str) -> str:
    if pos not in POS_FILES:
        raise WordNetError(f"unknown part of speech {pos!r}; use one of {sorted(POS_FILES)}")
    return pos


class WordNet:
    """WordNet look-ups: synsets, synonyms, hypernyms, sense counts and base forms.

    Args:
        root: The ``dict`` directory (default :func:`wordnet_dir`).

    Raises:
        WordNetError: If the directory lacks the WordNet files (names the package).
    """

    def __init__(self, root: str | os.PathLike[str] | None = None) -> None:
        self.root = wordnet_dir(root)
        missing = [
            name
            for pos in POS_FILES.values()
            for name in (f"index.{pos}", f"data.{pos}", f"{pos}.exc")
            if not (self.root / name).is_file()
        ]
        if missing:
            raise WordNetError(
                f"no WordNet database in {self.root} (missing {', '.join(missing[:3])}): "
                "install Debian's WordNet data (apt-get install wordnet-base) or set "
                f"${ENV_WORDNET} to a WordNet 3.0 dict directory"
            )
        self._index: dict[str, dict[str, IndexEntry | None]] = {}
        self._cache: dict[tuple[str, int], Synset] = {}
        self._exceptions: dict[str, dict[str, tuple[str, ...]]] = {}

    # ------------------------------------------------------------------ index look-ups
    def entry(self, lemma: str, pos: str) -> IndexEntry | None:
        """The index entry of a lemma (spaces or underscores, any case), or ``None``."""
        key = lemma.strip().lower().replace(" ", "_")
        cache = self._index.setdefault(_check_pos(pos), {})
        if key not in cache:
            line = self._search(self.root / f"index.{POS_FILES[pos]}", key)
            cache[key] = _parse_index(line) if line else None
        return cache[key]

    def _search(self, path: Path, key: str) -> str | None:
        """The line of a sorted index file that starts with ``key`` (binary search)."""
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

    # ------------------------------------------------------------------ synsets
    def synset(self, offset: int, pos: str) -> Synset:
        """The synset at ``offset`` of part of speech ``pos``."""
        key = (_check_pos(pos), offset)
        if key not in self._cache:
            with open(self.root / f"data.{POS_FILES[pos]}", "rb") as handle:
                handle.seek(offset)
                line = handle.readline().decode("latin-1")
            self._cache[key] = _parse_synset(line, pos)
        return self._cache[key]

    def synsets(self, lemma: str, pos: str) -> list[Synset]:
        """The synsets of a lemma exactly as written, most frequent sense first."""
        found = self.entry(lemma, pos)
        return [self.synset(o, pos) for o in found.offsets] if found else []

    def iter_synsets(self, pos: str) -> Iterator[Synset]:
        """Every synset of a part of speech, in file order (one pass over its data file)."""
        with open(self.root / f"data.{POS_FILES[_check_pos(pos)]}", encoding="latin-1") as f:
            for line in f:
                if not line.startswith("  "):  # the licence header
                    yield _parse_synset(line, pos)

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

    # ------------------------------------------------------------------ base forms
    def exceptions(self, pos: str) -> dict[str, tuple[str, ...]]:
        """The irregular forms of a part of speech (``noun.exc``: ``mice`` -> ``mouse``)."""
        if pos not in self._exceptions:
            table: dict[str, list[str]] = {}
            path = self.root / f"{POS_FILES[_check_pos(pos)]}.exc"
            for line in path.read_text(encoding="latin-1").splitlines():
                form, *bases = line.split()
                if bases:
                    table.setdefault(form, []).extend(bases)
            self._exceptions[pos] = {k: tuple(v) for k, v in table.items()}
        return self._exceptions[pos]

    def morphy(self, word: str, pos: str = "n") -> tuple[str, ...]:
        """Base forms of ``word`` that WordNet knows as ``pos`` (WordNet's ``morphy``).

        The word itself if it is a lemma, then the exception list's bases, then the bases the
        suffix rules of :data:`MORPHY_RULES` give; for a compound (``tea_bags``) the rules
        apply to its last part. Empty if none is a lemma.
        """
        key = word.strip().lower().replace(" ", "_")
        candidates = [key, *self.exceptions(pos).get(key, ())]
        for suffix, ending in MORPHY_RULES[pos]:
            if key.endswith(suffix) and len(key) > len(suffix):
                candidates.append(key[: len(key) - len(suffix)] + ending)
        return tuple(dict.fromkeys(c for c in candidates if self.has(c, pos)))


@functools.lru_cache(maxsize=4)
def load_wordnet(path: str | None = None) -> WordNet:
    """The reader of a directory (default :func:`wordnet_dir`), one per process.

    Raises:
        WordNetError: If the database is not installed there.
    """
    return WordNet(path)


def default_wordnet() -> WordNet | None:
    """The reader of the default location, or ``None`` when WordNet is not installed."""
    try:
        return load_wordnet()
    except WordNetError:
        return None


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
        if symbol in HYPERNYM_POINTERS and target_pos[0] == pos[0]:
            hypernyms.append(int(target))
    return Synset(offset, pos, lemmas, tuple(hypernyms), gloss.strip())


def _strip_marker(word: str) -> str:
    """Adjective lemmas may end in a syntactic marker such as ``(a)``."""
    return word.split("(")[0]
