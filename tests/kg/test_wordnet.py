"""The one WordNet reader (Debian's wordnet-base): look-ups, the whole database, morphy."""

from __future__ import annotations

import random

import pytest

from kg.errors import DataNotFoundError
from kg.wordnet import POS_FILES, WordNet, WordNetError, load_wordnet


@pytest.fixture(scope="module")
def wn():
    try:
        return load_wordnet()
    except WordNetError as e:  # the project's setup installs wordnet-base; CI must have it
        pytest.fail(str(e))


def test_lookups(wn):
    assert wn.has("spoon", "n") and wn.has("pour", "v") and not wn.has("zzqx", "n")
    assert "spoon" in wn.hypernym_lemmas("teaspoon", "n")
    assert "dip" in wn.synonyms("dunk", "v")
    assert "refrigerator" in wn.synonyms("icebox", "n")
    assert "rinse" in wn.synonyms("wash", "v", senses=3)
    assert "condiment" in wn.hypernym_lemmas("soy_sauce", "n", 1, 1)
    assert wn.tagged_count("place", "v") > 0
    synset = wn.synsets("kettle", "n")[0]
    assert "kettle" in synset.lemmas and synset.hypernyms and len(synset.id) == 8
    assert wn.synset(synset.offset, "n") == synset


def test_morphy_per_part_of_speech(wn):
    assert wn.morphy("teas") == ("tea",)
    assert wn.morphy("mattresses") == ("mattress",)
    assert wn.morphy("tea_bags") == ("tea_bag",)
    assert wn.morphy("mice") == ("mouse",)
    assert wn.morphy("no_such_word_here") == ()
    assert "pour" in wn.morphy("poured", "v") and "stir" in wn.morphy("stirring", "v")
    assert "take" in wn.morphy("took", "v")  # verb.exc
    assert "big" in wn.morphy("biggest", "a")


@pytest.mark.parametrize("pos", sorted(POS_FILES))
def test_binary_search_agrees_with_reading_the_whole_index(wn, pos):
    with open(wn.root / f"index.{POS_FILES[pos]}", encoding="latin-1") as handle:
        lemmas = [line.split()[0] for line in handle if not line.startswith(" ")]
    sample = random.Random(0).sample(lemmas, 300) + lemmas[:3] + lemmas[-3:]
    assert all(wn.entry(lemma, pos) is not None for lemma in sample)
    assert wn.entry("aaaaa0", pos) is None and wn.entry("zzzzzz", pos) is None


def test_whole_database_agrees_with_seeking(wn):
    synsets = list(wn.iter_synsets("v"))
    assert len(synsets) == 13767  # WordNet 3.0's verb synsets
    for s in random.Random(1).sample(synsets, 200):
        assert wn.synset(s.offset, "v") == s


def test_a_missing_database_says_how_to_install_it(tmp_path):
    with pytest.raises(DataNotFoundError, match="wordnet-base"):
        WordNet(tmp_path)


def test_an_unknown_part_of_speech_is_named(wn):
    with pytest.raises(WordNetError, match="part of speech"):
        wn.entry("cup", "adjective")
