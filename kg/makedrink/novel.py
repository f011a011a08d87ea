"""Novel-object catalogues: the base catalogue's priors and new beverages, at a difficulty level.

:func:`generate_novel` writes a valid catalogue (``skillkg data novel-catalogue``): the base's
prior templates and their beverages unchanged, and ``beverages`` new ones drawn from the
vocabulary (:mod:`kg.makedrink.vocabulary`): new keys and labels (``<category>_<variety>``,
never a base beverage's), in the base's categories and new ones, with the forms and packagings
recombined, a size drawn from the packaging's ranges and the mass that follows from its shape,
material and content (:mod:`kg.makedrink.physical`). Each new beverage gets a test template of
every task type a rule covers it for (Make_Drink for dry forms only, with the packaged rules),
and only beverages whose every test some prior of its task type solves are kept (the oracle
bound is 100 %). The ``[rules]`` are the base's, so the ground truth follows from the full
attributes whatever the graph shows. Levels:

* ``recombined``: as above; the category is drawn among those whose forms include the drawn
  form; the label names variety, category, form and packaging ("canned sparkling cherry soda");
* ``distractors``: every new beverage copies the category, material (when its packaging can
  be made of it) and colour of a *decoy*, a prior beverage whose category's priors all fail at
  least one of its tests, and its label names only variety and category ("jasmine tea" for a
  powder in a sachet, where the tea prior is a tea bag);
* ``text-only``: as recombined, but for a share of the beverages (``[levels] text_only_share``
  of the vocabulary) the form and packaging edges are not in the graph (``not_in_graph``), so
  neither are the packaging's affordances; the description states all three and the label none;
* ``partial``: as recombined, and a share (``partial_share``) of all the new beverages'
  attribute edges (category, form, packaging, material), drawn at random, are not in the graph
  and not in the text (the label drops the form or packaging it would name).

Same arguments, same file, byte for byte: every random draw comes from one
``numpy.random.default_rng(seed)`` and the writer is deterministic.
"""

from __future__ import annotations

import copy
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from kg.errors import KGError
from kg.makedrink.catalogue import default_path, load_catalogue, parse_catalogue, read_text
from kg.makedrink.model import GRAPH_ATTRIBUTES, Beverage, Catalogue
from kg.makedrink.novel_draw import Draft, Drawer, finish
from kg.makedrink.oracle import oracle_bound
from kg.makedrink.toml_writer import dumps
from kg.makedrink.vocabulary import Vocabulary, check_vocabulary, load_vocabulary

LEVELS: tuple[str, ...] = ("recombined", "distractors", "text-only", "partial")
#: Seeds of the committed evaluation catalogues (``data/novel/<level>-<seed>.toml``); training
#: catalogues (of RL baselines, of selection on generated data) must use other seeds.
EVALUATION_SEEDS: tuple[int, ...] = (0, 1, 2, 3, 4)
EVALUATION_BEVERAGES = 10  # new beverages per committed catalogue (25-27 tests)
TEXT_ONLY_EDGES: tuple[str, ...] = ("form", "packaging")


class NovelCatalogueError(KGError, ValueError):
    """A generator request that cannot be met (bad level, too many beverages, no prior)."""


@dataclass(frozen=True)
class NovelCatalogue:
    """A generated catalogue.

    Attributes:
        text: The TOML text to write.
        catalogue: It, parsed and validated.
        level, seed: How it was made.
        beverages: The new beverages' keys.
        tests: The new test templates' keys.
    """

    text: str
    catalogue: Catalogue
    level: str
    seed: int
    beverages: tuple[str, ...]
    tests: tuple[str, ...]


def novel_dir() -> Path:
    """The folder of the committed novel catalogues, ``kg/makedrink/data/novel``."""
    return Path(str(resources.files("kg.makedrink").joinpath("data/novel")))


def committed_catalogues(level: str | None = None) -> list[Path]:
    """The committed evaluation catalogues (of one level, if given), by level then seed.

    Raises:
        NovelCatalogueError: For an unknown level.
    """
    if level is not None and level not in LEVELS:
        raise NovelCatalogueError(f"unknown level {level!r}; choose one of {', '.join(LEVELS)}")
    levels = [level] if level else list(LEVELS)
    return [novel_dir() / f"{lv}-{seed}.toml" for lv in levels for seed in EVALUATION_SEEDS]


def require_priors(catalogue: Catalogue) -> None:
    """Fail unless every task type has at least one prior template.

    Raises:
        NovelCatalogueError: Naming the task types without one.
    """
    missing = [t for t in catalogue.task_types if not catalogue.priors(t)]
    if missing:
        raise NovelCatalogueError(
            f"catalogue {catalogue.path} has no prior template of task type "
            f"{', '.join(missing)}: a test of that type has nothing to transfer from. Add a "
            '[templates.<Name>] entry with that task_type and role = "prior"'
        )


def capacity(vocabulary: Vocabulary, base: Catalogue, level: str) -> int:
    """How many new beverages the vocabulary can name at ``level``."""
    return len(vocabulary.names(_categories(vocabulary, base, level)))


def _categories(vocabulary: Vocabulary, base: Catalogue, level: str) -> list[str]:
    if level != "distractors":
        return list(vocabulary.categories)
    decoys = {base.beverages[b].category for t in base.priors() for b in t.beverages}
    return [c for c in vocabulary.categories if c in decoys]


def _extend_rules(node: Any, like: str, new: str) -> None:
    """Add packaging ``new`` wherever a ``when`` names packaging ``like``."""
    if isinstance(node, dict):
        when = node.get("when")
        packagings = when.get("packaging", []) if isinstance(when, dict) else []
        if like in packagings and new not in packagings:
            when["packaging"] = [*packagings, new]  # type: ignore[index]
        for value in node.values():
            _extend_rules(value, like, new)
    elif isinstance(node, list):
        for value in node:
            _extend_rules(value, like, new)


def _working_data(base_data: dict[str, Any], base: Catalogue, vocabulary: Vocabulary) -> dict:
    """The base's sections with only its priors, and the vocabulary's new concepts added."""
    data = copy.deepcopy(base_data)
    priors = {t.key for t in base.priors()}
    kept = {b for t in base.priors() for b in t.beverages}
    data["templates"] = {k: v for k, v in base_data["templates"].items() if k in priors}
    data["beverages"] = {k: v for k, v in base_data["beverages"].items() if k in kept}
    for key, material in vocabulary.materials.items():
        if key not in base.materials:
            entry = {"label": material.label}
            if material.description:
                entry["description"] = material.description
            data["materials"][key] = entry
    for key, spec in vocabulary.categories.items():
        if key not in base.categories:
            entry = {"label": spec.label, "relations": {"typeof": ["beverage.o"]}}
            data["categories"][key] = entry | {"description": spec.description}
    for key, spec in vocabulary.packagings.items():
        if key not in base.packagings and spec.catalogue is not None:
            data["packagings"][key] = dict(spec.catalogue)
            _extend_rules(data.setdefault("rules", {}), str(spec.handled_like), key)
            _extend_rules(data.setdefault("task_types", {}), str(spec.handled_like), key)
    return data


def _bev_table(bev: Beverage) -> dict[str, Any]:
    table: dict[str, Any] = {
        "label": bev.label,
        "description": bev.description,
        "category": bev.category,
        "form": bev.form,
        "packaging": bev.packaging,
        "material": bev.material,
        "size": list(bev.size),
        "mass": bev.mass,
        "shape": bev.shape,
        "colour": list(bev.colour),
    }
    if bev.not_in_graph:
        table["not_in_graph"] = list(bev.not_in_graph)
    return table


def _hidden(
    level: str, drafts: list[Draft], vocabulary: Vocabulary, rng: np.random.Generator
) -> list[tuple[str, ...]]:
    """Per draft, the attribute edges the graph leaves out at ``level``."""
    hidden: list[tuple[str, ...]] = [() for _ in drafts]
    if level == "text-only":
        count = max(1, round(vocabulary.text_only_share * len(drafts)))
        for index in sorted(int(i) for i in rng.permutation(len(drafts))[:count]):
            hidden[index] = TEXT_ONLY_EDGES
    elif level == "partial":
        pairs = [(i, a) for i in range(len(drafts)) for a in GRAPH_ATTRIBUTES]
        count = max(1, round(vocabulary.partial_share * len(pairs)))
        chosen = {pairs[int(j)] for j in rng.permutation(len(pairs))[:count]}
        for i in range(len(drafts)):
            hidden[i] = tuple(a for a in GRAPH_ATTRIBUTES if (i, a) in chosen)
    return hidden


def _used_only(data: dict[str, Any], base: Catalogue, beverages: list[Beverage]) -> None:
    """Drop the vocabulary's new categories and materials no beverage uses."""
    for section, field in (("categories", "category"), ("materials", "material")):
        used = {getattr(b, field) for b in beverages}
        table = data[section]
        base_keys = getattr(base, section)
        data[section] = {k: v for k, v in table.items() if k in base_keys or k in used}


def command_line(seed: int, beverages: int, level: str, base: str | None, vocab: str | None) -> str:
    """The ``skillkg data novel-catalogue`` command that makes the file (for its header)."""
    line = f"skillkg data novel-catalogue --seed {seed} --beverages {beverages} --level {level}"
    if base:
        line += f" --catalogue {base}"
    if vocab:
        line += f" --vocabulary {vocab}"
    return line + " --out FILE"


def generate_novel(
    seed: int,
    beverages: int,
    level: str = "recombined",
    catalogue: str | Path | None = None,
    vocabulary: str | Path | None = None,
) -> NovelCatalogue:
    """Generate a novel-object catalogue (see the module docstring).

    Args:
        seed: Seed of every random draw.
        beverages: How many new beverages (at least 1).
        level: One of :data:`LEVELS`.
        catalogue: The base catalogue whose priors are kept; the packaged one when omitted.
        vocabulary: The vocabulary file; the packaged one when omitted.

    Returns:
        The catalogue, as text and parsed.

    Raises:
        NovelCatalogueError: For an unknown level, a count the vocabulary cannot name, a base
            without a prior for some task type or without the physical limits.
        DataNotFoundError, DataFormatError: For a missing or malformed base or vocabulary.
    """
    if level not in LEVELS:
        raise NovelCatalogueError(f"unknown level {level!r}; choose one of {', '.join(LEVELS)}")
    base_path = Path(catalogue) if catalogue is not None else default_path()
    base = load_catalogue(base_path)
    require_priors(base)
    vocab = load_vocabulary(vocabulary)
    check_vocabulary(vocab, base)
    room = capacity(vocab, base, level)
    if not 1 <= beverages <= room:
        names = ", ".join(_categories(vocab, base, level))
        raise NovelCatalogueError(
            f"asked for {beverages} new beverages, but the vocabulary {vocab.path} names "
            f"{room} at level {level!r} (the varieties of {names}); ask for 1 to {room}, or "
            "add varieties to its [categories]"
        )
    rng = np.random.default_rng(seed)
    data = _working_data(tomllib.loads(read_text(base_path)), base, vocab)
    working = parse_catalogue(dumps(data), base_path)
    drawer = Drawer(working, vocab, rng)
    drafts = []
    for _ in range(beverages):
        draft = drawer.distractor() if level == "distractors" else drawer.recombined()
        if draft is None:
            raise NovelCatalogueError(
                f"the vocabulary {vocab.path} ran out after {len(drafts)} of {beverages} new "
                f"beverages at level {level!r}: no name and packaging left whose tests some "
                "prior solves; ask for fewer"
            )
        drafts.append(draft)
    hidden = _hidden(level, drafts, vocab, rng)
    new = [
        finish(d, vocab, working, hidden[i], text_only=level == "text-only" and bool(hidden[i]))
        for i, d in enumerate(drafts)
    ]
    return _assemble(data, base, working, vocab, new, drafts, level, seed, catalogue, vocabulary)


def _assemble(
    data: dict[str, Any],
    base: Catalogue,
    working: Catalogue,
    vocab: Vocabulary,
    new: list[Beverage],
    drafts: list[Draft],
    level: str,
    seed: int,
    catalogue: str | Path | None,
    vocabulary: str | Path | None,
) -> NovelCatalogue:
    """Check the new names, write the catalogue's TOML and validate it."""
    base_labels = {b.label for b in base.beverages.values()}
    for bev in new:
        if bev.key in base.beverages or bev.label in base_labels:
            raise NovelCatalogueError(
                f"the vocabulary {vocab.path} names {bev.key!r} ({bev.label!r}) like a beverage "
                "of the base catalogue; rename that variety"
            )
    _used_only(data, base, new)
    data["beverages"] = data["beverages"] | {b.key: _bev_table(b) for b in new}
    tests = [
        t for task in working.task_types for d in drafts for t in d.tests if t.task_type == task
    ]
    data["templates"] = data["templates"] | {
        t.key: {"task_type": t.task_type, "beverage": t.beverages[0], "role": "test"} for t in tests
    }
    data["meta"] = {
        "name": f"novel-{level}-{seed}",
        "version": 1,
        "description": (
            f"Novel-object make-drink tasks, level {level}, seed {seed}: the priors of "
            f"{base.meta.get('name', 'the base catalogue')} and {len(new)} new beverages."
        ),
        "level": level,
        "seed": seed,
        "new_beverages": len(new),
        "base": str(base.meta.get("name", "")),
        "vocabulary_sha256": vocab.sha256,
    }
    header = [
        f"A novel-object make-drink catalogue (level {level}, seed {seed}), generated: do not",
        "edit it by hand; make it again with",
        "  " + command_line(seed, len(new), level, _name(catalogue), _name(vocabulary)),
        f"The {len(base.priors())} priors of the base catalogue and their beverages are unchanged; "
        f"{len(new)} new beverages",
        f"have {len(tests)} test templates. The format is documented at the top of the packaged",
        "catalogue, kg/makedrink/data/make_drink.toml; kg/makedrink/novel.py explains the levels.",
    ]
    text = dumps(data, header)
    parsed = parse_catalogue(text, f"novel-{level}-{seed}.toml")
    bound = oracle_bound(parsed).bound
    if bound != 1.0:  # pragma: no cover - the drawer keeps only solvable beverages
        raise NovelCatalogueError(f"internal error: oracle bound {bound} < 1 for seed {seed}")
    return NovelCatalogue(
        text, parsed, level, seed, tuple(b.key for b in new), tuple(t.key for t in tests)
    )


def _name(path: str | Path | None) -> str | None:
    return Path(path).name if path is not None else None


__all__ = [
    "EVALUATION_BEVERAGES",
    "EVALUATION_SEEDS",
    "LEVELS",
    "NovelCatalogue",
    "NovelCatalogueError",
    "capacity",
    "check_vocabulary",
    "committed_catalogues",
    "generate_novel",
    "novel_dir",
    "require_priors",
]
