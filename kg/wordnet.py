"""A reader of the WordNet 3.0 noun database as Debian's ``wordnet-base`` package installs it.

Reads ``data.noun`` (synsets: lemmas, hypernym pointers), ``index.noun`` (lemma -> synsets in
sense order) and ``noun.exc`` (irregular plurals) from a WordNet ``dict`` directory
(default ``$SKILLKG_WORDNET``, else ``/usr/share/wordnet``). Nothing is downloaded: install the
data with ``apt-get install wordnet-base``.

Example:
    >>> wn = WordNet.load()  # doctest: +SKIP
    >>> wn.synonyms("icebox")  # doctest: +SKIP
    ('refrigerator', 'icebox')
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass
from pathlib import Path

from kg.errors import KGError

#: Environment variable naming a WordNet ``dict`` directory.
ENV_WORDNET = "SKILLKG_WORDNET"
#: Where Debian's ``wordnet-base`` puts the database.
DEFAULT_WORDNET_DIR = Path("/usr/share/wordnet")
#: Noun suffix rules of WordNet's ``morphy`` (``wnintro(7WN)``, "Rules of Detachment").
NOUN_SUFFIXES: tuple[tuple[str, str], ...] = (
    ("s", ""),
    ("ses", "s"),
    ("xes", "x"),
    ("zes", "z"),
    ("ches", "ch"),
    ("shes", "sh"),
    ("men", "man"),
    ("ies", "y"),
)
#: Pointer symbols read as hypernyms: ``@`` hypernym, ``@i`` instance hypernym.
HYPERNYM_POINTERS = frozenset({"@", "@i"})


class WordNetError(KGError, FileNotFoundError):
    """The WordNet database is missing or unreadable."""


@dataclass(frozen=True)
class Synset:
    """One noun synset.

    Attributes:
        offset: Byte offset in ``data.noun`` (WordNet's synset id, 8 digits).
        lemmas: Its words, lower case, ``_`` between the parts (``ice_box``), in file order.
        hypernyms: Offsets of its hypernym and instance-hypernym synsets.
        gloss: The definition and examples.
    """

    offset: str
    lemmas: tuple[str, ...]
    hypernyms: tuple[str, ...]
    gloss: str


def wordnet_dir(path: str | os.PathLike[str] | None = None) -> Path:
    """Returns the WordNet directory: ``path``, else ``$SKILLKG_WORDNET``, else Debian's."""
    if path is not None:
        return Path(path)
    env = os.environ.get(ENV_WORDNET)
    return Path(env) if env else DEFAULT_WORDNET_DIR


class WordNet:
    """WordNet's nouns: synsets, the lemma index and the irregular plurals.

    Args:
        synsets: Synsets by offset.
        index: Lemma -> offsets of its synsets, most frequent sense first.
        exceptions: Irregular form -> base forms (``noun.exc``).
        root: The directory the data came from.
    """

    def __init__(
        self,
        synsets: dict[str, Synset],
        index: dict[str, tuple[str, ...]],
        exceptions: dict[str, tuple[str, ...]],
        root: Path,
    ) -> None:
        self.synsets, self.index, self.exceptions, self.root = synsets, index, exceptions, root

    @classmethod
    def load(cls, path: str | os.PathLike[str] | None = None, pos: str = "noun") -> WordNet:
        """Reads the database of one part of speech (cached by :func:`load_wordnet`).

        Args:
            path: WordNet ``dict`` directory (default :func:`wordnet_dir`).
            pos: ``"noun"`` (default) or ``"verb"``; the suffix rules of :meth:`morphy` are
                the noun rules either way (verb inflections come from ``verb.exc`` only).

        Raises:
            WordNetError: A file is missing (names it and the package that installs it).
        """
        if pos not in ("noun", "verb"):
            raise WordNetError(f"pos must be 'noun' or 'verb', got {pos!r}")
        root = wordnet_dir(path)
        files = {
            kind: root / f"{prefix}.{pos}" if prefix != "exc" else root / f"{pos}.exc"
            for kind, prefix in (
                ("data.noun", "data"),
                ("index.noun", "index"),
                ("noun.exc", "exc"),
            )
        }
        for file in files.values():
            if not file.is_file():
                raise WordNetError(
                    f"WordNet file {file} not found: install Debian's WordNet data "
                    f"(apt-get install wordnet-base) or set ${ENV_WORDNET} to a WordNet 3.0 "
                    f"dict directory holding {file.name}"
                )
        synsets = dict(_read_data(files["data.noun"], pos[0]))
        index = dict(_read_index(files["index.noun"]))
        exceptions: dict[str, list[str]] = {}
        for line in files["noun.exc"].read_text(encoding="utf-8").splitlines():
            form, *bases = line.split()
            if bases:
                exceptions.setdefault(form, []).extend(bases)
        return cls(synsets, index, {k: tuple(v) for k, v in exceptions.items()}, root)

    def lemma_synsets(self, lemma: str) -> tuple[Synset, ...]:
        """The synsets of ``lemma`` exactly as written (lower case, ``_`` or spaces)."""
        key = lemma.strip().lower().replace(" ", "_")
        return tuple(self.synsets[o] for o in self.index.get(key, ()) if o in self.synsets)

    def morphy(self, word: str) -> tuple[str, ...]:
        """Base forms of a noun that WordNet knows (WordNet's ``morphy``, nouns only).

        The word itself if it is a lemma, then exception-list bases, then the bases that the
        suffix rules of :data:`NOUN_SUFFIXES` give; for a compound (``tea_bags``) the rules
        apply to its last part. Empty if none is a lemma.
        """
        key = word.strip().lower().replace(" ", "_")
        out: list[str] = []
        candidates = [key, *self.exceptions.get(key, ())]
        for suffix, ending in NOUN_SUFFIXES:
            if key.endswith(suffix) and len(key) > len(suffix):
                candidates.append(key[: len(key) - len(suffix)] + ending)
        for cand in candidates:
            if cand in self.index and cand not in out:
                out.append(cand)
        return tuple(out)

    def synonyms(self, word: str) -> tuple[str, ...]:
        """Lemmas sharing the first (most frequent) sense of ``word``'s base form, word last.

        Returns:
            The other lemmas of that synset in file order, then the base form itself; empty
            if WordNet does not know the word.
        """
        bases = self.morphy(word)
        if not bases:
            return ()
        senses = self.lemma_synsets(bases[0])
        if not senses:
            return ()
        others = tuple(lemma for lemma in senses[0].lemmas if lemma != bases[0])
        return (*others, bases[0])

    def hypernyms(self, word: str) -> tuple[str, ...]:
        """First lemmas of the hypernyms of ``word``'s first sense (empty if unknown)."""
        bases = self.morphy(word)
        senses = self.lemma_synsets(bases[0]) if bases else ()
        if not senses:
            return ()
        return tuple(self.synsets[o].lemmas[0] for o in senses[0].hypernyms if o in self.synsets)


@functools.lru_cache(maxsize=4)
def load_wordnet(path: str | None = None, pos: str = "noun") -> WordNet:
    """:meth:`WordNet.load`, cached per directory and part of speech."""
    return WordNet.load(path, pos)


def _read_data(path: Path, pos: str = "n"):  # -> Iterator[tuple[str, Synset]]
    with path.open(encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.startswith("  "):  # the licence header
                continue
            head, _, gloss = line.partition(" | ")
            parts = head.split()
            offset, words = parts[0], int(parts[3], 16)
            lemmas = tuple(parts[4 + 2 * k].lower() for k in range(words))
            lemmas = tuple(_strip_marker(lemma) for lemma in lemmas)
            at = 4 + 2 * words
            count = int(parts[at])
            ptrs = parts[at + 1 : at + 1 + 4 * count]
            hyper = tuple(
                ptrs[4 * k + 1]
                for k in range(count)
                if ptrs[4 * k] in HYPERNYM_POINTERS and ptrs[4 * k + 2] == pos
            )
            yield offset, Synset(offset, lemmas, hyper, gloss.strip())


def _strip_marker(lemma: str) -> str:
    # Adjective markers such as "(a)" never occur on nouns, but keep lemmas clean anyway.
    return lemma.split("(", 1)[0]


def _read_index(path: Path):  # -> Iterator[tuple[str, tuple[str, ...]]]
    with path.open(encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.startswith("  "):
                continue
            parts = line.split()
            lemma, synset_count, ptr_count = parts[0], int(parts[2]), int(parts[3])
            offsets = parts[4 + ptr_count + 2 : 4 + ptr_count + 2 + synset_count]
            yield lemma, tuple(offsets)
