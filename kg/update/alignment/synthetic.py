"""A synthetic two-view alignment benchmark at SkillKG scale (seeded).

The knowledge graph (SkillKG-meta: 3,064 entities, 13k triples) is split into two overlapping
views, and one view is renamed, so that the true alignment is known:

1. **Entities.** Each entity is *shared* (probability ``overlap``), or in view A only, or in
   view B only (half the rest each): those have no counterpart.
2. **Triples.** Each view keeps each triple whose two entities it holds with probability
   ``keep``, independently of the other view; an entity left without a triple in a view is
   not in it (if it was shared, its other copy has no counterpart either).
3. **Names.** View B renames every entity the way another knowledge base might: WordNet
   synonyms of the words (nouns for objects, verbs for actions; :mod:`kg.wordnet`) with
   probability ``synonym``, a flipped plural, a hyphen for an underscore, a dropped modifier;
   template actions get a new random hash (``take_0fof1g.a`` -> ``get_Qx8a2L.a``), as any KB
   minting its own ids would. Layer suffixes stay (they are the schema).
4. **Seeds and splits.** The counterpart pairs are split into ``seeds`` (merged into one node
   in the joint graph, as entity-alignment benchmarks give training links), ``valid`` and
   ``test`` (OpenEA's 20/10/70 with more seeds: 30/10/60 by default). Unmatched entities of
   view A are queries too, shared between valid and test in the same ratio.

The joint graph (view A, view B, seeds merged) is what LINE-BFS embeds; candidates are view
B's entities that are not seeds; string similarity compares the plain names.
"""

from __future__ import annotations

import string as _string
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from kg.schema import parse_name
from kg.update.alignment.task import AlignmentError, AlignmentTask
from kg.wordnet import WordNet, load_wordnet

_HASH_CHARS = _string.ascii_letters + _string.digits


@dataclass(frozen=True)
class SyntheticConfig:
    """Parameters of the two views.

    Attributes:
        overlap: Probability that an entity is in both views.
        keep: Probability that a view keeps a triple it can hold.
        synonym: Probability that a word of a view-B name is replaced by a WordNet synonym.
        plural: Probability that a view-B object name's last word flips number.
        hyphen: Probability that a view-B name uses ``-`` instead of ``_``.
        drop: Probability that a view-B name of two or more words loses its first word.
        seeds: Fraction of the counterpart pairs given as seeds.
        valid: Fraction of the counterpart pairs (and of the unmatched) for validation.
    """

    overlap: float = 0.8
    keep: float = 0.9
    synonym: float = 0.5
    plural: float = 0.2
    hyphen: float = 0.1
    drop: float = 0.1
    seeds: float = 0.3
    valid: float = 0.1

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not 0.0 <= value <= 1.0:
                raise AlignmentError(f"synthetic {name} must lie in [0, 1], got {value}")
        if self.seeds + self.valid >= 1.0:
            raise AlignmentError("seeds + valid must leave test pairs (sum below 1)")


@dataclass(frozen=True)
class TwoViews:
    """The benchmark: a validation task, a test task and what they were made from."""

    valid: AlignmentTask
    test: AlignmentTask
    seed_pairs: int
    renamed: float
    stats: dict[str, int]


def _synonyms(wn: WordNet, word: str, pos: str) -> list[str]:
    """Other lemmas of the first two senses of ``word`` as ``pos`` (single words, sorted)."""
    bases = wn.morphy(word, pos)
    out: set[str] = set()
    for synset in wn.synsets(bases[0], pos)[:2] if bases else ():
        out.update(lemma for lemma in synset.lemmas if lemma != bases[0] and "_" not in lemma)
    return sorted(out)


class Renamer:
    """Renames names of view B (deterministic given the generator's state)."""

    def __init__(self, config: SyntheticConfig, rng: np.random.Generator) -> None:
        self.config, self.rng = config, rng
        self.wordnet = load_wordnet()

    def _word(self, word: str, pos: str) -> str:
        low = word.lower()
        if self.rng.random() < self.config.synonym:
            pool = _synonyms(self.wordnet, low, pos)
            if pool:
                new = pool[int(self.rng.integers(len(pool)))]
                return new.capitalize() if word[:1].isupper() else new
        return word

    def _flip_number(self, word: str) -> str:
        """A plural's singular (WordNet's morphy), else the English plural of ``word``."""
        bases = self.wordnet.morphy(word, "n")
        if bases and bases[0] != word.lower():
            return bases[0]
        if word.endswith(("s", "x", "z", "ch", "sh")):
            return word + "es"
        if len(word) > 1 and word.endswith("y") and word[-2] not in "aeiou":
            return word[:-1] + "ies"
        return word + "s"

    def rename(self, name: str) -> str:
        """A view-B name for ``name`` (same layer suffix)."""
        stem, suffix = (name[:-2], name[-2:]) if name[-2:-1] == "." else (name, "")
        parsed = parse_name(name) if suffix == ".a" else None
        if parsed is not None and parsed.identifier is not None:  # template action
            digest = "".join(_HASH_CHARS[i] for i in self.rng.integers(len(_HASH_CHARS), size=6))
            verb = "_".join(self._word(w, "v") for w in parsed.stem.split("_"))
            return f"{verb}_{digest}{suffix}"
        words = stem.split("_")
        pos = "v" if suffix == ".a" else "n"
        if suffix == ".t":  # task: a verb, then nouns
            words = [self._word(words[0], "v")] + [self._word(w, "n") for w in words[1:]]
        else:
            whole = _synonyms(self.wordnet, stem, pos) if len(words) > 1 else []
            if whole and self.rng.random() < self.config.synonym:
                words = whole[int(self.rng.integers(len(whole)))].split("_")
            else:
                words = [self._word(w, pos) for w in words]
        if suffix == ".o" and self.rng.random() < self.config.plural:
            words[-1] = self._flip_number(words[-1])
        if len(words) > 1 and self.rng.random() < self.config.drop:
            words = words[1:]
        sep = "-" if self.rng.random() < self.config.hyphen else "_"
        return sep.join(words) + suffix


def _split(
    items: list[str], fractions: Sequence[float], rng: np.random.Generator
) -> list[list[str]]:
    order = [items[i] for i in rng.permutation(len(items))]
    cuts = np.cumsum([round(f * len(order)) for f in fractions])
    return [order[a:b] for a, b in zip([0, *cuts], [*cuts, len(order)], strict=True)]


def two_views(
    triples: Sequence[tuple[str, str, str]],
    seed: int = 0,
    config: SyntheticConfig | None = None,
) -> TwoViews:
    """Builds the two views of ``triples`` and their valid and test alignment tasks.

    Args:
        triples: The knowledge graph (e.g. SkillKG-meta's triples).
        seed: Seed of every random choice.
        config: The view parameters (default :class:`SyntheticConfig`).
    """
    config = config or SyntheticConfig()
    rng = np.random.default_rng(seed)
    entities = sorted({n for h, _, t in triples for n in (h, t)})
    roll = rng.random(len(entities))
    rest = (1.0 - config.overlap) / 2
    in_a = {e for e, r in zip(entities, roll, strict=True) if r < config.overlap + rest}
    in_b = {e for e, r in zip(entities, roll, strict=True) if r < config.overlap or r >= 1 - rest}
    view_a = [t for t in triples if t[0] in in_a and t[2] in in_a and rng.random() < config.keep]
    view_b = [t for t in triples if t[0] in in_b and t[2] in in_b and rng.random() < config.keep]
    nodes_a = sorted({n for h, _, t in view_a for n in (h, t)})
    nodes_b = sorted({n for h, _, t in view_b for n in (h, t)})
    renamer, names_b, used = Renamer(config, rng), {}, set()
    for e in nodes_b:
        new = renamer.rename(e)
        while new in used:  # two names renamed alike: the second gets a distinguishing digit
            new = new[:-2] + "2" + new[-2:] if new[-2:-1] == "." else new + "2"
        used.add(new)
        names_b[e] = new
    shared = sorted(set(nodes_a) & set(nodes_b))
    seeds, valid, test = _split(shared, (config.seeds, config.valid), rng)
    lonely = sorted(set(nodes_a) - set(nodes_b))
    share = config.valid / (1.0 - config.seeds)
    lonely_valid, lonely_test = _split(lonely, (share,), rng)
    seed_set = set(seeds)

    def node_a(e: str) -> str:
        return f"S:{e}" if e in seed_set else f"A:{e}"

    def node_b(e: str) -> str:
        return f"S:{e}" if e in seed_set else f"B:{names_b[e]}"

    graph = [(node_a(h), r, node_a(t)) for h, r, t in view_a]
    graph += [(node_b(h), r, node_b(t)) for h, r, t in view_b]
    graph = list(dict.fromkeys(graph))
    candidates = tuple(sorted(node_b(e) for e in nodes_b if e not in seed_set))
    labels = {node_a(e): e for e in nodes_a} | {node_b(e): names_b[e] for e in nodes_b}
    renamed = sum(names_b[e] != e for e in nodes_b) / max(len(nodes_b), 1)

    def task(name: str, pairs: list[str], unmatched: list[str]) -> AlignmentTask:
        queries = [f"A:{e}" for e in pairs] + [f"A:{e}" for e in unmatched]
        targets = [node_b(e) for e in pairs] + [None] * len(unmatched)
        return AlignmentTask(name, tuple(graph), tuple(queries), candidates, tuple(targets), labels)

    stats = {
        "entities": len(entities),
        "view_a_triples": len(view_a),
        "view_b_triples": len(view_b),
        "view_a_entities": len(nodes_a),
        "view_b_entities": len(nodes_b),
        "counterpart_pairs": len(shared),
        "seeds": len(seeds),
        "valid_pairs": len(valid),
        "test_pairs": len(test),
        "valid_unmatched": len(lonely_valid),
        "test_unmatched": len(lonely_test),
        "candidates": len(candidates),
    }
    return TwoViews(
        task("synthetic-valid", valid, lonely_valid),
        task("synthetic-test", test, lonely_test),
        len(seeds),
        renamed,
        stats,
    )
