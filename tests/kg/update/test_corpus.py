"""The make-drink how-to corpus: every catalogue template has a text, and they extract right."""

from __future__ import annotations

import pytest

from kg.makedrink import load_catalogue
from kg.update.corpus import check_corpus, corpus_paths, kb_for, with_role
from kg.update.howto import read_howto


def test_one_text_per_catalogue_template():
    catalogue = load_catalogue()
    tasks = [read_howto(p).task for p in corpus_paths()]
    assert sorted(tasks) == sorted(t.name for t in catalogue.templates.values())


def test_kb_for_leaves_only_that_template_without_its_sequence():
    catalogue = load_catalogue()
    kb = kb_for(catalogue, "Pour_Soda_a")
    assert kb.has_entity("Pour_Soda_a.t") and not kb.neighbours("Pour_Soda_a.t", "start")
    assert kb.neighbours("Pour_Coffee_a.t", "start")
    assert with_role(catalogue, "Pour_Coffee_e", "prior").template("Pour_Coffee_e").role == "prior"


@pytest.mark.usefixtures("wordnet")
def test_the_corpus_gives_the_catalogue_sequences():
    results = check_corpus("rules")
    exact = [r.template for r in results if r.exact]
    assert len(exact) / len(results) >= 0.95, [r.template for r in results if not r.exact]


@pytest.mark.usefixtures("wordnet")
def test_the_variants_too():
    from kg.update.corpus import variant_paths

    results = check_corpus("rules", variant_paths())
    assert len(results) == 18
    assert sum(r.exact for r in results) / len(results) >= 0.95
