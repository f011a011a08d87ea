"""The WordNet reader on Debian's wordnet-base data."""

from __future__ import annotations

import pytest

from kg.wordnet import WordNetError, load_wordnet


@pytest.fixture(scope="module")
def nouns():
    try:
        return load_wordnet()
    except WordNetError as e:  # the project's setup installs wordnet-base; CI must have it
        pytest.fail(str(e))


def test_synonyms_hypernyms_and_plurals(nouns):
    assert "refrigerator" in nouns.synonyms("icebox")
    assert nouns.morphy("teas") == ("tea",)
    assert nouns.morphy("mattresses") == ("mattress",)
    assert nouns.morphy("tea_bags") == ("tea_bag",)
    assert "condiment" in nouns.hypernyms("soy_sauce")
    assert nouns.synonyms("no_such_word_here") == ()


def test_verbs():
    verbs = load_wordnet(pos="verb")
    assert "rinse" in verbs.synonyms("wash")


def test_missing_database_names_the_package(tmp_path):
    from kg.wordnet import WordNet

    with pytest.raises(WordNetError, match="wordnet-base"):
        WordNet.load(tmp_path)
    with pytest.raises(WordNetError, match="pos"):
        WordNet.load(tmp_path, pos="adjective")
