"""What the SPARQL endpoint holds: the SkillKG authors' DBpedia retrievals, and WordNet's nouns.

Nothing here is a DBpedia fact that the published files do not hold. Two named graphs:

``http://dbpedia.org`` (from ``<SkillKG>/construction/``)
    * ``rdfs:label`` for every resource the authors found (``first_search/obj_desc.txt``,
      ``second_search/obj_desc.txt``, the ``obj_no_desc.txt`` lists, the heads and tails of the
      kept triples, the names of ``descs_final.txt``), ``dbr:Name`` being the object name
      without its layer suffix, first letter capitalised (``soy_sauce.o`` -> ``dbr:Soy_sauce``).
    * ``dbo:abstract`` (``@en``) from the ``obj_desc.txt`` files, else ``descs_final.txt``;
      the objects listed in ``obj_not_in_wiki.txt`` and ``obj_no_desc.txt`` get none from
      ``descs_final.txt`` (their text there was not retrieved from DBpedia) and the former are
      no resources at all: string matching must miss them here as it did there.
    * The kept triples as published (``first_search/db_triple_list.txt`` and
      ``second_search/db_triple_list2.txt``; not the hand-cleaned ``-v1`` file): ``hypernym``
      as ``gold:hypernym`` (DBpedia's predicate), ``ingredient`` as ``dbo:ingredient``,
      ``region`` as ``dbo:region``. Malformed lines are skipped (and counted).
    * ``dbo:wikiPageRedirects`` derived from the abstracts: an alternative name in the
      parenthesis that follows the title words, before the first verb ("A cutting board (or
      chopping board) is ..." gives ``dbr:Chopping_board -> dbr:Cutting_board``). These are
      redirects Wikipedia typically has, derived by that rule: they are marked as derived in
      the README and carry no other claim.

``urn:skillkg:wordnet`` (WordNet 3.0 nouns, :mod:`kg.wordnet`)
    ``wn:synset-n-OFFSET a wn:Synset``, ``rdfs:label`` per lemma (spaces, ``@en``),
    ``wn:hypernym`` (hypernym and instance hypernym pointers), ``wn:gloss``.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from kg.errors import KGError

DBR = "http://dbpedia.org/resource/"
DBO = "http://dbpedia.org/ontology/"
GOLD = "http://purl.org/linguistics/gold/"
RDF_TYPE = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type"
RDFS_LABEL = "http://www.w3.org/2000/01/rdf-schema#label"
WN = "urn:skillkg:wordnet:"
#: Named graph of the DBpedia stand-in (DBpedia's own default graph IRI).
DBPEDIA_GRAPH = "http://dbpedia.org"
#: Named graph of WordNet.
WORDNET_GRAPH = "urn:skillkg:wordnet"
#: Predicate of each relation name of the kept-triple files.
PREDICATES = {
    "hypernym": GOLD + "hypernym",
    "ingredient": DBO + "ingredient",
    "region": DBO + "region",
    "typeof": RDF_TYPE,
}
#: Changes whenever the contents built from the same files would change.
BUILD_VERSION = "1"

_ENTRY = re.compile(r"^([^\s\t]+\.[a-z])\t(.*)$")
_ALT_LEAD = re.compile(
    r"^(?:also|or|sometimes|often|commonly)?\s*(?:also\s+)?"
    r"(?:called|known as|spelled|spelt|referred to as|simply called)?\s*(?:simply\s+)?",
)
_ALT_WORD = re.compile(r"^[A-Za-z][A-Za-z'\-]*$")
_SKIP_LEAD = frozenset({"a", "an", "the", "as", "simply"})
_NOT_NAMES = frozenset({"or", "and", "english", "british", "american", "less", "frequently"})
_VERB = re.compile(r"\b(?:is|are|was|were|refers|means)\b")


class ConstructionDataError(KGError, FileNotFoundError):
    """The construction files of SkillKG are missing or malformed."""


@dataclass
class Contents:
    """What :func:`dbpedia_quads` loaded, counted (for the README and the status line)."""

    resources: int = 0
    abstracts: int = 0
    triples: int = 0
    redirects: int = 0
    skipped_lines: int = 0
    missed: list[str] = field(default_factory=list)


def strip_layer(name: str) -> str:
    """``soy_sauce.o`` -> ``soy_sauce`` (a name without a layer suffix is returned as is)."""
    return name[:-2] if len(name) > 2 and name[-2] == "." else name


def resource_name(name: str) -> str:
    """DBpedia's resource name of an object name: no suffix, ``_`` for spaces, first capital."""
    base = strip_layer(name.strip()).replace(" ", "_")
    return base[:1].upper() + base[1:]


def resource_iri(name: str) -> str:
    """``soy_sauce.o`` -> ``http://dbpedia.org/resource/Soy_sauce``."""
    return DBR + resource_name(name)


def read_descriptions(path: Path) -> dict[str, str]:
    """Reads a ``name<TAB>description`` file whose descriptions may run over several lines."""
    out: dict[str, str] = {}
    current: str | None = None
    for line in path.read_text(encoding="utf-8").splitlines():
        match = _ENTRY.match(line)
        if match:
            current = match.group(1)
            out[current] = match.group(2).strip()
        elif current is not None and line.strip():
            out[current] += "\n" + line.strip()
    return out


def read_abstracts(root: Path) -> dict[str, str]:
    """Name -> the abstract the endpoint serves (``dbo:abstract``), from a construction folder.

    ``obj_desc.txt`` of both searches, else ``descs_final.txt`` for names that string matching
    found with a description (not those of ``obj_not_in_wiki.txt`` or ``obj_no_desc.txt``:
    their text there was not retrieved from DBpedia).
    """
    skip: set[str] = set()
    for search in ("first_search", "second_search"):
        for listing in ("obj_not_in_wiki.txt", "obj_no_desc.txt"):
            skip |= set(read_names(root / search / listing))
    out: dict[str, str] = {}
    final = root / "descs_final.txt"
    if final.is_file():
        out.update({k: v for k, v in read_descriptions(final).items() if k not in skip})
    for search in ("first_search", "second_search"):
        path = root / search / "obj_desc.txt"
        if path.is_file():
            out.update(read_descriptions(path))
    return out


def read_names(path: Path) -> list[str]:
    """The non-empty lines of a one-name-per-line file (missing file: empty)."""
    if not path.is_file():
        return []
    return [ln.strip() for ln in path.read_text(encoding="utf-8").splitlines() if ln.strip()]


def read_triples(path: Path) -> tuple[list[tuple[str, str, str]], int]:
    """Reads a kept-triple file: ``(head, relation, tail)`` rows and the count of bad lines."""
    rows, bad = [], 0
    for line in path.read_text(encoding="utf-8").splitlines():
        parts = line.strip().split("\t")
        if not line.strip():
            continue
        if len(parts) != 3 or any(" " in p or not p for p in parts) or parts[1] not in PREDICATES:
            bad += 1
            continue
        rows.append((parts[0], parts[1], parts[2]))
    return rows, bad


def derived_redirects(abstract: str) -> list[str]:
    """Alternative names in the parenthesis after an abstract's title words (see module doc).

    Returns:
        Names of one to three words (letters, ``'``, ``-``), as written (spaces kept).
    """
    first = abstract.split("\n", 1)[0]
    start = first.find("(")
    if start < 0 or _VERB.search(first[:start]) or start > 80:
        return []
    end = first.find(")", start)
    if end < 0:
        return []
    inner = first[start + 1 : end]
    inner = re.split(r"[:;]", inner, maxsplit=1)[0]
    lead = _ALT_LEAD.match(inner)
    if lead is None or lead.end() == 0:
        return []
    inner = inner[lead.end() :]
    inner = re.sub(r"\bin (?:American|British|North American|\w+) English\b", "", inner)
    out = []
    for part in re.split(r",\s*(?:or\s+|and\s+)?|\s+or\s+|\s+and\s+", inner):
        words = part.strip().strip('"').split()
        while words and words[0].lower() in _SKIP_LEAD:
            words = words[1:]
        if (
            1 <= len(words) <= 3
            and all(_ALT_WORD.match(w) for w in words)
            and not _NOT_NAMES.intersection(w.lower() for w in words)
        ):
            out.append(" ".join(words))
    return out


def _literal(text: str, lang: str | None = "en"):  # -> pyoxigraph.Literal
    import pyoxigraph as ox

    return ox.Literal(text, language=lang) if lang else ox.Literal(text)


def construction_dir(data: Path) -> Path:
    """``data`` itself if it holds ``first_search/``, else ``data/construction``.

    Raises:
        ConstructionDataError: Neither holds the construction files.
    """
    for cand in (data, data / "construction"):
        if (cand / "first_search" / "db_triple_list.txt").is_file():
            return cand
    raise ConstructionDataError(
        f"no SkillKG construction files under {data} (expected first_search/db_triple_list.txt "
        "there or in construction/); pass the SkillKG dataset root or set SKILLKG_DATA"
    )


def dbpedia_quads(data: Path, contents: Contents | None = None) -> Iterator[object]:
    """The quads of the DBpedia stand-in graph (see the module docstring).

    Args:
        data: The SkillKG dataset root or its ``construction/`` directory.
        contents: Receives the counts.
    """
    import pyoxigraph as ox

    root = construction_dir(data)
    stats = contents if contents is not None else Contents()
    graph = ox.NamedNode(DBPEDIA_GRAPH)
    missed = set(read_names(root / "first_search" / "obj_not_in_wiki.txt"))
    missed |= set(read_names(root / "second_search" / "obj_not_in_wiki.txt"))
    no_desc = set(read_names(root / "first_search" / "obj_no_desc.txt"))
    no_desc |= set(read_names(root / "second_search" / "obj_no_desc.txt"))
    abstracts = read_abstracts(root)
    triples, bad = read_triples(root / "first_search" / "db_triple_list.txt")
    second = root / "second_search" / "db_triple_list2.txt"
    if second.is_file():
        more, bad2 = read_triples(second)
        triples, bad = triples + more, bad + bad2
    stats.skipped_lines += bad
    stats.missed = sorted(missed)
    names = set(abstracts) | no_desc | {h for h, _, _ in triples} | {t for _, _, t in triples}
    resources = {resource_name(n): n for n in sorted(names - missed)}
    label = ox.NamedNode(RDFS_LABEL)
    for res in sorted(resources):
        stats.resources += 1
        yield ox.Quad(ox.NamedNode(DBR + res), label, _literal(res.replace("_", " ")), graph)
    abstract_p = ox.NamedNode(DBO + "abstract")
    redirect_p = ox.NamedNode(DBO + "wikiPageRedirects")
    redirects: dict[str, str] = {}
    for name, text in sorted(abstracts.items()):
        if name in missed:
            continue
        stats.abstracts += 1
        yield ox.Quad(ox.NamedNode(resource_iri(name)), abstract_p, _literal(text), graph)
        for alt in derived_redirects(text):
            alt_res = resource_name(alt)
            if alt_res not in resources and alt_res != resource_name(name):
                redirects.setdefault(alt_res, resource_name(name))
    for alt_res, target in sorted(redirects.items()):
        stats.redirects += 1
        yield ox.Quad(ox.NamedNode(DBR + alt_res), redirect_p, ox.NamedNode(DBR + target), graph)
    seen = set()
    for head, rel, tail in triples:
        key = (resource_name(head), rel, resource_name(tail))
        if key in seen:
            continue
        seen.add(key)
        stats.triples += 1
        yield ox.Quad(
            ox.NamedNode(DBR + key[0]),
            ox.NamedNode(PREDICATES[rel]),
            ox.NamedNode(DBR + key[2]),
            graph,
        )


def _nq_literal(text: str, lang: str | None = "en") -> str:
    escaped = (
        text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\r", "\\r")
    )
    return f'"{escaped}"@{lang}' if lang else f'"{escaped}"'


def wordnet_nquads(wordnet_path: Path | None = None) -> bytes:
    """The WordNet graph as N-Quads (nouns of the WordNet 3.0 database; about 400k quads).

    Written as text for :meth:`pyoxigraph.Store.bulk_load`, several times faster than building
    a Python object per quad.
    """
    from kg.wordnet import load_wordnet

    wn = load_wordnet(str(wordnet_path) if wordnet_path is not None else None)
    graph = f"<{WORDNET_GRAPH}>"
    kind, label = f"<{RDF_TYPE}>", f"<{RDFS_LABEL}>"
    synset_class, hyper, gloss = (f"<{WN}{k}>" for k in ("Synset", "hypernym", "gloss"))
    lines: list[str] = []
    for synset in wn.iter_synsets("n"):
        node = f"<{WN}synset-n-{synset.id}>"
        lines.append(f"{node} {kind} {synset_class} {graph} .")
        lines.extend(
            f"{node} {label} {_nq_literal(lemma.replace('_', ' '))} {graph} ."
            for lemma in synset.lemmas
        )
        lines.extend(f"{node} {hyper} <{WN}synset-n-{t:08d}> {graph} ." for t in synset.hypernyms)
        lines.append(f"{node} {gloss} {_nq_literal(synset.gloss, None)} {graph} .")
    return ("\n".join(lines) + "\n").encode("utf-8")


def source_digest(data: Path, wordnet_path: Path | None, wordnet: bool = True) -> str:
    """A hash of every input file (contents) and :data:`BUILD_VERSION`: the build's cache key."""
    from kg.wordnet import wordnet_dir

    digest = hashlib.sha256(f"{BUILD_VERSION} wordnet={wordnet}".encode())
    root = construction_dir(data)
    files = sorted(p for p in root.rglob("*") if p.is_file())
    if wordnet:
        wn = wordnet_dir(wordnet_path)
        files += [wn / n for n in ("data.noun", "index.noun", "noun.exc")]
    for path in files:
        digest.update(str(path.name).encode())
        digest.update(path.read_bytes() if path.is_file() else b"-")
    return digest.hexdigest()[:16]


def build_store(
    data: Path,
    location: Path | None = None,
    wordnet_path: Path | None = None,
    *,
    wordnet: bool = True,
) -> tuple[object, Contents]:
    """Builds the endpoint's contents into a pyoxigraph store (in memory, or at ``location``).

    Args:
        data: The SkillKG dataset root or its ``construction/`` directory.
        location: Directory of an on-disk store (must not exist yet); ``None``: in memory.
        wordnet_path: WordNet ``dict`` directory (default: :func:`kg.wordnet.wordnet_dir`).
        wordnet: Also load the WordNet graph (about 400k quads, a few seconds).

    Returns:
        The store and the counts of the DBpedia graph.
    """
    import pyoxigraph as ox

    store = ox.Store(str(location)) if location is not None else ox.Store()
    contents = Contents()
    store.bulk_extend(dbpedia_quads(Path(data), contents))
    if wordnet:
        store.bulk_load(wordnet_nquads(wordnet_path), format=ox.RdfFormat.N_QUADS)
    store.flush()
    return store, contents
