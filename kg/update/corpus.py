"""The make-drink how-to corpus: one recipe-style text per catalogue template, and its check.

``data/howto/<Template>.md`` holds a how-to for each of the catalogue's 36 templates, written
the way people write recipes (``tip``, ``spoon``, ``dunk``, ``give it a swirl``, ``put the can
back``), with the catalogue's task in the front matter. They were written by the developers of
the rules extractor, alongside it: exact match on them measures coverage of the make-drink
language, not generalisation (wikiHow-FG's held-out articles measure that).

``data/howto_variants/`` holds 18 more texts for half of the templates, written afterwards in
other words (``fetch``, ``dig out a spoonful``, ``swish``, ``fish the bag out``, a drop with
no pick before it) and evaluated once before any change: 12 of 18 were exact then
(:data:`VARIANTS_FIRST_EVALUATION`). The six failures had six general causes, all fixed (a
verb known only with its particle, ``take a scoop of``, ``one`` as a number, a particle
before ``out of``, a bare repeated verb, a subordinate clause with its own subject, an
implied pick); since then these texts are development data too.

:func:`kb_for` builds the knowledge base a text is extracted into: the make-drink knowledge in
which the template is a task node only (its sequence left for the update to write), the other
priors stored as usual. :func:`check_corpus` extracts every text into its own such knowledge
base and compares the result with the catalogue's ground-truth sequence.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from kg.makedrink import Catalogue, build_make_drink_kb, ground_truth, load_catalogue
from kg.store.base import ActionStep, KnowledgeBase, signatures
from kg.update.extract import Extractor
from kg.update.howto import read_howto
from kg.update.template import TemplateExtraction, extract_template

#: The variants' one evaluation before any change made for them (see the module docstring).
VARIANTS_FIRST_EVALUATION = {"texts": 18, "exact": 12}


def corpus_paths(folder: str = "howto") -> list[Path]:
    """The packaged how-to files (``howto`` or ``howto_variants``), sorted by name."""
    found = resources.files("kg.update").joinpath(f"data/{folder}")
    return sorted(Path(str(found)).glob("*.md"))


def variant_paths() -> list[Path]:
    """The 18 variant how-to texts (see the module docstring)."""
    return corpus_paths("howto_variants")


def with_role(catalogue: Catalogue, key: str, role: str) -> Catalogue:
    """The catalogue with template ``key`` given ``role`` (``prior`` or ``test``)."""
    template = catalogue.template(key)
    templates = dict(catalogue.templates)
    templates[template.key] = dataclasses.replace(template, role=role)
    return dataclasses.replace(catalogue, templates=templates)


def kb_for(catalogue: Catalogue, key: str) -> KnowledgeBase:
    """The make-drink knowledge base with template ``key`` as a task node only (no sequence)."""
    return build_make_drink_kb(with_role(catalogue, key, "test"), include_tests="task_nodes")


@dataclass(frozen=True)
class CorpusResult:
    """One text of the corpus, extracted and compared with the catalogue.

    Attributes:
        template: The catalogue template (``Make_Coffee_a``).
        path: The how-to file.
        extracted: The extracted sequence (empty if extraction failed).
        truth: The catalogue's ground-truth sequence.
        error: Why extraction failed, or the rejections, if any.
        extraction: The full extraction (``None`` if it failed).
    """

    template: str
    path: Path
    extracted: tuple[ActionStep, ...]
    truth: tuple[ActionStep, ...]
    error: str = ""
    extraction: TemplateExtraction | None = None

    @property
    def exact(self) -> bool:
        """Whether the extracted sequence is exactly the catalogue's (hashes aside)."""
        return not self.error and signatures(self.extracted) == signatures(self.truth)


def check_corpus(
    extractor: Extractor | str = "rules",
    paths: Sequence[Path] | None = None,
    catalogue: Catalogue | None = None,
    seed: int = 0,
) -> list[CorpusResult]:
    """Extract every how-to of the corpus and compare it with the catalogue's sequence.

    Args:
        extractor: The extractor (or its name).
        paths: How-to files (the packaged corpus when ``None``); each names its catalogue
            template in the front matter.
        catalogue: The catalogue (packaged when ``None``).
        seed: Seed of the action suffixes.
    """
    from kg.errors import KGError

    cat = catalogue if catalogue is not None else load_catalogue()
    results = []
    for path in paths if paths is not None else corpus_paths():
        howto = read_howto(path)
        key = howto.task.removesuffix(".t")
        truth = tuple(ground_truth(cat, key))
        try:
            extraction = extract_template(kb_for(cat, key), howto, extractor, seed=seed)
        except KGError as error:
            results.append(CorpusResult(key, path, (), truth, str(error)))
            continue
        problems = "; ".join(r.describe() for r in extraction.rejections)
        results.append(
            CorpusResult(key, path, tuple(extraction.steps()), truth, problems, extraction)
        )
    return results
