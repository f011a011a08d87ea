"""The WordNet reader (Debian's wordnet-base): binary-searched index, synsets, hypernyms."""

from __future__ import annotations

import random

import pytest

from kg.errors import DataNotFoundError
from kg.update.wordnet import POS_FILES, WordNet


def test_lookups(wordnet):
    assert wordnet.has("spoon", "n") and wordnet.has("pour", "v") and not wordnet.has("zzqx", "n")
    assert "spoon" in wordnet.hypernym_lemmas("teaspoon", "n")
    assert "dip" in wordnet.synonyms("dunk", "v")
    assert wordnet.tagged_count("place", "v") > 0
    synset = wordnet.synsets("kettle", "n")[0]
    assert "kettle" in synset.lemmas and synset.hypernyms


@pytest.mark.parametrize("pos", sorted(POS_FILES))
def test_binary_search_agrees_with_reading_the_whole_index(wordnet, pos):
    lemmas = []
    with open(wordnet.root / f"index.{POS_FILES[pos]}", encoding="latin-1") as handle:
        lemmas = [line.split()[0] for line in handle if not line.startswith(" ")]
    sample = random.Random(0).sample(lemmas, 300) + lemmas[:3] + lemmas[-3:]
    assert all(wordnet.entry(lemma, pos) is not None for lemma in sample)
    assert wordnet.entry("aaaaa0", pos) is None and wordnet.entry("zzzzzz", pos) is None


def test_a_missing_database_says_how_to_install_it(tmp_path):
    with pytest.raises(DataNotFoundError, match="wordnet-base"):
        WordNet(tmp_path)
