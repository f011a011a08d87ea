"""The wikiHow-FG corpus (flow graphs of wikiHow articles): loading, gold actions and pairs.

The layout (``DIR/data/<domain>/<id>_<slug>.json``, see the corpus README): each article has
``steps`` (per step a list of tokens ``{token_id, token, ne_tag}``, ``token_id`` being
``step-sentence-word``) and ``flows`` (labelled edges ``[from_token_id, to_token_id, label]``
between the first tokens of entities).

Gold used for scoring extraction, by token position:

* **actions**: the first token of each action entity (tag ``Ae``). An entity's first token is
  a token that starts a run of its tag (the previous token has another tag) or an end of a flow
  edge. In the published JSON an ``Ae-B`` tag is also carried by the tokens that follow an
  action up to the next entity (``Cover/Ae-B the/Ae-B area/I-B``): of the 1,415 ``Ae-B`` tokens
  of the 90 articles, 618 are such continuations, every one right after another ``Ae-B`` token
  and none the end of any edge; :func:`raw_actions` keeps every ``Ae-B`` token for comparison;
* **pairs**: ``(action, entity, label)`` for every ``Targ`` edge (the object an action acts on)
  and ``Dest`` edge (where the action puts it); an edge runs from the entity to the action.

Articles are split into a fixed **development** subset, the first 20% of each domain's files in
sorted order (18 of 90: 6 + 6 + 3 + 3), and the **held-out** rest (:func:`split_of`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from kg.errors import DataFormatError, DataNotFoundError

#: Share of each domain's articles (in sorted order) in the development subset.
DEV_FRACTION = 0.2
PAIR_LABELS: tuple[str, ...] = ("Targ", "Dest")


@dataclass(frozen=True)
class Step:
    """One step of an article (one sentence in this corpus): tokens with ids and tags."""

    ids: tuple[str, ...]
    tokens: tuple[str, ...]
    tags: tuple[str, ...]


@dataclass(frozen=True)
class Article:
    """One annotated article.

    Attributes:
        path: Its file.
        domain: Its domain folder (``Food-and-Entertaining``, ...).
        split: ``dev`` or ``heldout`` (:func:`split_of`).
        steps: Its steps.
        flows: Its labelled edges ``(from_id, to_id, label)``.
    """

    path: Path
    domain: str
    split: str
    steps: tuple[Step, ...]
    flows: tuple[tuple[str, str, str], ...]

    @property
    def title(self) -> str:
        """A title from the file name (``make-green-tea`` -> ``Make Green Tea``)."""
        slug = self.path.stem.split("_", 1)[-1]
        return slug.replace("-", " ").title()


def _type(tag: str) -> str:
    return "O" if tag == "O" else tag.rsplit("-", 1)[0]


def entity_starts(article: Article) -> dict[str, str]:
    """The first token of every entity, mapped to its type (``Ae``, ``I``, ``T``, ...)."""
    ends = {a for a, _, _ in article.flows} | {b for _, b, _ in article.flows}
    starts: dict[str, str] = {}
    for step in article.steps:
        previous = "O"
        for token_id, tag in zip(step.ids, step.tags, strict=True):
            kind = _type(tag)
            if kind != "O" and (kind != previous or token_id in ends):
                starts[token_id] = kind
            previous = kind
    return starts


def gold_actions(article: Article) -> set[str]:
    """Token ids of the first tokens of the article's action entities (``Ae``)."""
    return {t for t, kind in entity_starts(article).items() if kind == "Ae"}


def raw_actions(article: Article) -> set[str]:
    """Token ids of every ``Ae-B`` token, continuations included (see the module docstring)."""
    return {i for s in article.steps for i, tag in zip(s.ids, s.tags, strict=True) if tag == "Ae-B"}


def gold_pairs(article: Article) -> set[tuple[str, str, str]]:
    """``(action id, entity id, label)`` for every ``Targ`` and ``Dest`` edge."""
    return {(b, a, label) for a, b, label in article.flows if label in PAIR_LABELS}


def split_of(index: int, count: int) -> str:
    """``dev`` for the first ``ceil(20%)`` of a domain's ``count`` files, else ``heldout``."""
    return "dev" if index < math.ceil(DEV_FRACTION * count) else "heldout"


def _files(root: Path) -> list[Path]:
    data = root / "data" if (root / "data").is_dir() else root
    return sorted(data.glob("*/*.json"))


def load_articles(root: str | Path) -> list[Article]:
    """Read every article of a directory in wikiHow-FG's layout, sorted by domain and file.

    Args:
        root: The corpus directory (holding ``data/<domain>/*.json``) or its ``data`` folder.

    Raises:
        DataNotFoundError: If the directory holds no article.
        DataFormatError: If a file is not an article of this layout.
    """
    root = Path(root)
    files = _files(root)
    if not files:
        raise DataNotFoundError(
            f"no wikiHow-FG articles (data/<domain>/*.json) under {root}; pass the corpus "
            "directory, e.g. --wikihow-fg ../shared/datasets/wikihow-fg"
        )
    by_domain: dict[str, list[Path]] = {}
    for path in files:
        by_domain.setdefault(path.parent.name, []).append(path)
    articles = []
    for domain, paths in sorted(by_domain.items()):
        for index, path in enumerate(paths):
            articles.append(_read(path, domain, split_of(index, len(paths))))
    return articles


def _read(path: Path, domain: str, split: str) -> Article:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        steps = tuple(
            Step(
                tuple(str(t["token_id"]) for t in step),
                tuple(str(t["token"]) for t in step),
                tuple(str(t["ne_tag"]) for t in step),
            )
            for step in data["steps"]
        )
        flows = tuple((str(a), str(b), str(label)) for a, b, label in data["flows"])
    except (json.JSONDecodeError, KeyError, TypeError, ValueError) as error:
        raise DataFormatError(path, f"not a wikiHow-FG article: {error}") from None
    return Article(path, domain, split, steps, flows)


@dataclass(frozen=True)
class Score:
    """Micro-averaged precision, recall and F1 of predicted against gold items."""

    true_positives: int
    predicted: int
    gold: int

    @property
    def precision(self) -> float:
        """TP / predicted (0 when nothing was predicted)."""
        return self.true_positives / self.predicted if self.predicted else 0.0

    @property
    def recall(self) -> float:
        """TP / gold (0 when there is no gold item)."""
        return self.true_positives / self.gold if self.gold else 0.0

    @property
    def f1(self) -> float:
        """Harmonic mean of precision and recall."""
        p, r = self.precision, self.recall
        return 2 * p * r / (p + r) if p + r else 0.0

    def as_dict(self) -> dict[str, float | int]:
        """``{precision, recall, f1}`` and the counts."""
        return {
            "precision": round(self.precision, 4),
            "recall": round(self.recall, 4),
            "f1": round(self.f1, 4),
            "true_positives": self.true_positives,
            "predicted": self.predicted,
            "gold": self.gold,
        }


def score(pairs: Iterable[tuple[set, set]]) -> Score:
    """Sum TP, predicted and gold over ``(predicted, gold)`` sets (one pair per step)."""
    tp = predicted = gold = 0
    for p, g in pairs:
        tp += len(p & g)
        predicted += len(p)
        gold += len(g)
    return Score(tp, predicted, gold)


def by_step(items: Iterable, ids: Sequence[str]) -> dict[str, set]:
    """Group token-id items (ids or tuples starting with an id) by their step number."""
    out: dict[str, set] = {}
    for item in items:
        token = item if isinstance(item, str) else item[0]
        out.setdefault(token.split("-")[0], set()).add(item)
    return out
