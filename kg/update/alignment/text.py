"""Features of name pairs from the entities' descriptions (computed from the text alone).

Knowledge bases describe their entities: SkillKG's ``entity2textlong.txt`` (the store's
:attr:`~kg.store.base.Entity.description`), DBpedia's abstracts (``dbo:abstract`` of the
endpoint). Two features, no model downloaded:

* ``description``: cosine of the TF-IDF vectors of the two descriptions (words lower-cased
  and reduced to their noun base form, English function words dropped; sublinear term
  frequency, smoothed inverse document frequency over the task's descriptions).
* ``mention``: the candidate's name (its words' base forms) occurs in the first sentence of
  the query's description, where a definition names its genus ("Milk powder cans are
  *containers* ...", "A reaction solution is a *mixture* of reactants").

A pair where either side has no description scores 0 on both.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from collections.abc import Callable, Mapping, Sequence

import numpy as np
import scipy.sparse as sp

#: The features, in column order.
TEXT_FEATURES: tuple[str, ...] = ("description", "mention")
#: Longest candidate name (in words) looked for in a description.
MAX_NAME_WORDS = 4
_WORD = re.compile(r"[a-z0-9]+")
_SENTENCE_END = re.compile(r"(?<=[a-z0-9)\]])[.!?](?:\s|$)")
#: English function words (closed classes) left out of the TF-IDF vectors.
STOP_WORDS = frozenset(
    """a about above after again against all also am an and any are as at be because been
    before being below between both but by can could did do does doing down during each few
    for from further had has have having he her here hers him his how i if in into is it its
    itself just may me might more most must my no nor not of off on once only or other our
    out over own same she should so some such than that the their them then there these they
    this those through to too under until up very was we were what when where which while
    who whom why will with would you your often usually typically commonly used use such
    known called refers refer type kind""".split()  # noqa: SIM905
)


def words(text: str, base: Callable[[str], str]) -> list[str]:
    """The text's words, lower case, each reduced by ``base`` (e.g. a noun base form)."""
    return [base(w) for w in _WORD.findall(text.lower())]


def first_sentence(text: str) -> str:
    """The text up to its first sentence end (all of it when there is none)."""
    match = _SENTENCE_END.search(text.strip().lower())
    return text.strip()[: match.start() + 1] if match else text.strip()


def _tfidf(docs: Sequence[list[str]]) -> sp.csr_matrix:
    vocab: dict[str, int] = {}
    rows, cols, vals = [], [], []
    for r, doc in enumerate(docs):
        for term, count in Counter(w for w in doc if w not in STOP_WORDS).items():
            rows.append(r)
            cols.append(vocab.setdefault(term, len(vocab)))
            vals.append(1.0 + math.log(count))
    m = sp.csr_matrix((vals, (rows, cols)), shape=(len(docs), max(len(vocab), 1)))
    df = np.bincount(m.indices, minlength=m.shape[1])
    idf = np.log((1 + len(docs)) / (1 + df)) + 1.0
    m = m @ sp.diags(idf)
    norms = np.sqrt(np.asarray(m.multiply(m).sum(1)).ravel())
    return sp.diags(1.0 / np.maximum(norms, 1e-12)) @ m


def text_features(
    queries: Sequence[str],
    candidates: Sequence[str],
    descriptions: Mapping[str, str],
    base: Callable[[str], str],
    phrase: Callable[[str], tuple[str, ...]],
) -> dict[str, np.ndarray]:
    """The :data:`TEXT_FEATURES` of every (query, candidate) pair, ``[Q, C]`` float64.

    Args:
        queries: Query names (keys of ``descriptions``).
        candidates: Candidate names.
        descriptions: Name -> description (missing or empty: none).
        base: A word's base form (the same one ``phrase`` uses).
        phrase: A candidate's name as the base forms of its words.
    """
    names = list(dict.fromkeys([*queries, *candidates]))
    docs = [words(descriptions.get(n, "") or "", base) for n in names]
    matrix = _tfidf(docs)
    row = {n: i for i, n in enumerate(names)}
    q = matrix[[row[n] for n in queries]]
    c = matrix[[row[n] for n in candidates]]
    cosine = np.asarray((q @ c.T).todense())
    mention = np.zeros((len(queries), len(candidates)))
    by_phrase: dict[tuple[str, ...], list[int]] = {}
    for col, name in enumerate(candidates):
        by_phrase.setdefault(phrase(name), []).append(col)
    for r, name in enumerate(queries):
        text = words(first_sentence(descriptions.get(name, "") or ""), base)
        for start in range(len(text)):
            for end in range(start + 1, min(start + MAX_NAME_WORDS, len(text)) + 1):
                for col in by_phrase.get(tuple(text[start:end]), ()):
                    mention[r, col] = 1.0
    return {"description": cosine, "mention": mention}
