"""Extraction scored on wikiHow-FG: the actions, objects and destinations each extractor finds.

Each step (one sentence in this corpus) is parsed, and its predictions are compared with the
gold of :mod:`kg.update.wikihow_fg` by token position: an action is its token, an object or a
destination the ``(action token, entity token, Targ|Dest)`` triple of an edge. Scores are
micro-averaged over steps, for the development articles, the held-out ones and all.

Predictors:

* ``rules``: :func:`kg.update.text.parse`; each clause's verb is an action, its objects are
  ``Targ``, its phrases after a destination preposition (``into``, ``onto``, ``to``, ...)
  ``Dest``. Two conventions of flow graphs join them: in ``cook and stir the noodles`` the
  first verb takes the object and the second the first's result (``Targ`` from action to
  action), and a later clause with no object of its own acts on the previous action's result;
  across steps, a step's first action with no object acts on the last action of the step
  before (``Serve.``), and ``add`` / ``mix`` with no destination put their object into it;
  destinations must name a physical thing (WordNet: under ``physical entity``), so ``over
  medium heat`` is none;
* ``first_word``: the issue's baseline, each sentence's first word as its action and the next
  content word as its object;
* ``llm``: the LLM extractor's answer per article; its words are placed on the step's tokens
  (the first matching token after the previous action).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from kg.update.lexicon import Lexicon, default_lexicon
from kg.update.text import Clause, parse
from kg.update.wikihow_fg import (
    Article,
    Score,
    Step,
    gold_actions,
    gold_pairs,
    raw_actions,
    score,
)

Prediction = tuple[set[str], set[tuple[str, str, str]]]
#: Verbs whose first clause in a step adds its object to what the step before made (a
#: ``Dest`` edge to that step's last action), chosen on the development articles over a longer
#: list (add, mix, combine, stir, pour) that scored lower there.
CARRY_VERBS = frozenset({"add", "mix"})
#: Relations an LLM answer may give that put the object somewhere (``Dest``).
DEST_RELATIONS = frozenset({"into", "in", "on", "to", "under", "beside"})


def flow_pairs(
    clauses: Sequence[Clause],
    words: Sequence[str],
    destinations: frozenset[str],
    physical: Callable[[str], bool] | None = None,
) -> list[tuple[int, int, str]]:
    """``(action index, entity index, label)`` of a sentence's clauses (see the module)."""
    out: list[tuple[int, int, str]] = []
    for k, clause in enumerate(clauses):
        objects = [o.start for o in clause.objects]
        previous = clauses[k - 1] if k else None
        following = clauses[k + 1] if k + 1 < len(clauses) else None
        if (
            not objects
            and following is not None
            and following.verb == clause.end + 1
            and words[clause.end] in ("and", "or")
            and following.objects
        ):
            objects = [o.start for o in following.objects]  # "cook and stir the noodles"
        elif (
            previous is not None
            and not previous.objects
            and clause.verb == previous.end + 1
            and words[previous.end] in ("and", "or")
            and objects
        ):
            objects = []
            out.append((clause.verb, previous.verb, "Targ"))  # stir acts on what cook made
        elif not objects and previous is not None:
            out.append((clause.verb, previous.verb, "Targ"))
        out += [(clause.verb, o, "Targ") for o in objects]
        out += [
            (clause.verb, phrase.start, "Dest")
            for prep, phrase in clause.complements
            if prep in destinations and (physical is None or physical(phrase.words[-1]))
        ]
    return out


def rules_predictor(lexicon: Lexicon | None = None) -> Callable[[Article], list[Prediction]]:
    """The rules extractor's predictions, one per step."""
    lex = lexicon or default_lexicon()

    def predict(article: Article) -> list[Prediction]:
        out = []
        previous: str | None = None  # the last action of the step before
        for step in article.steps:
            clauses = parse(step.tokens, lex)
            words = [t.lower() for t in step.tokens]
            pairs = flow_pairs(clauses, words, lex.destinations, lex.is_physical)
            found = {(step.ids[a], step.ids[b], label) for a, b, label in pairs}
            if clauses and previous is not None:
                first = clauses[0]
                verb = step.ids[first.verb]
                if not first.objects and not any(p[0] == verb for p in found):
                    found.add((verb, previous, "Targ"))  # "Serve.": what the last step made
                elif first.lemma.split()[0] in CARRY_VERBS and not any(
                    p[0] == verb and p[2] == "Dest" for p in found
                ):
                    found.add((verb, previous, "Dest"))  # "Add the noodles": to the pot
            actions = {step.ids[c.verb] for c in clauses if not c.negated}
            out.append((actions, found))
            if clauses:
                previous = step.ids[clauses[-1].verb]
        return out

    return predict


def first_word_predictor(lexicon: Lexicon | None = None) -> Callable[[Article], list[Prediction]]:
    """The baseline: first word = action, next content word = its object (``Targ``)."""
    lex = lexicon or default_lexicon()
    function_words = lex.closed | lex.preverbs

    def predict(article: Article) -> list[Prediction]:
        out = []
        for step in article.steps:
            words = [t.lower() for t in step.tokens]
            if not words:
                out.append((set(), set()))
                continue
            action = step.ids[0]
            pairs = set()
            for index, word in enumerate(words[1:], 1):
                if any(c.isalpha() for c in word) and word not in function_words:
                    pairs.add((action, step.ids[index], "Targ"))
                    break
            out.append(({action}, pairs))
        return out

    return predict


def _place(words: Sequence[str], text: str | None, start: int, lex: Lexicon) -> int | None:
    """The first token at or after ``start`` that begins ``text``'s content words."""
    if not text:
        return None
    skip = lex.determiners | lex.states
    wanted = [w for w in text.lower().split() if w not in skip] or text.lower().split()
    for index in range(start, len(words)):
        if words[index] == wanted[0] or lex.noun_lemma(words[index]) == lex.noun_lemma(wanted[0]):
            return index
    return None


def llm_predictor(extractor: Any, lexicon: Lexicon | None = None) -> Callable:
    """Predictions from an LLM extractor's answers (one request per article)."""
    from kg.update.howto import HowTo, HowToStep

    lex = lexicon or default_lexicon()

    def predict(article: Article) -> list[Prediction]:
        steps = tuple(HowToStep(" ".join(s.tokens)) for s in article.steps)
        readings = extractor.read(HowTo(article.title, steps, str(article.path)))
        return [
            _llm_step(step, reading, lex)
            for step, reading in zip(article.steps, readings, strict=True)
        ]

    return predict


def _llm_step(step: Step, reading: Any, lex: Lexicon) -> Prediction:
    words = [t.lower() for t in step.tokens]
    actions: set[str] = set()
    pairs: set[tuple[str, str, str]] = set()
    cursor = 0
    for mention in reading.mentions:
        verb = next(
            (
                i
                for i in range(cursor, len(words))
                if lex.verb_lemma(words[i]) == mention.verb.split()[0]
            ),
            None,
        )
        if verb is None:
            continue
        actions.add(step.ids[verb])
        cursor = verb + 1
        target = _place(words, mention.object, cursor, lex)
        if target is not None:
            pairs.add((step.ids[verb], step.ids[target], "Targ"))
        for relation, phrase in mention.complements:
            where = _place(words, phrase, cursor, lex)
            if where is not None and relation in DEST_RELATIONS:
                pairs.add((step.ids[verb], step.ids[where], "Dest"))
    return actions, pairs


def score_articles(
    articles: Sequence[Article], predict: Callable[[Article], list[Prediction]]
) -> dict[str, dict[str, Any]]:
    """Scores per split (``dev``, ``heldout``, ``all``): actions, pairs, objects, destinations."""
    rows: dict[str, list[tuple[str, Prediction, Prediction, set[str]]]] = {}
    for article in articles:
        actions, pairs, raw = gold_actions(article), gold_pairs(article), raw_actions(article)
        for step, prediction in zip(article.steps, predict(article), strict=True):
            ids = set(step.ids)
            gold = (actions & ids, {p for p in pairs if p[0] in ids})
            rows.setdefault(article.split, []).append((article.split, prediction, gold, raw & ids))
    out = {}
    for split in ("dev", "heldout", "all"):
        chosen = [r for s, rs in rows.items() for r in rs if split in ("all", s)]
        out[split] = _scores(chosen)
    return out


def _scores(rows) -> dict[str, Any]:
    def by_label(label: str | None) -> Score:
        return score(
            (
                {p for p in pred[1] if label in (None, p[2])},
                {g for g in gold[1] if label in (None, g[2])},
            )
            for _, pred, gold, _ in rows
        )

    return {
        "actions": score((pred[0], gold[0]) for _, pred, gold, _ in rows).as_dict(),
        "pairs": by_label(None).as_dict(),
        "objects": by_label("Targ").as_dict(),
        "destinations": by_label("Dest").as_dict(),
        "actions_raw_tokens": score((pred[0], raw) for _, pred, _, raw in rows).as_dict(),
        "steps": len(rows),
    }
