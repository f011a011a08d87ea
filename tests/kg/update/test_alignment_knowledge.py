"""The knowledge aligner: WordNet readings of names, description features, the fitted model."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from kg.update.alignment import AlignmentError, AlignmentTask, rank_metrics
from kg.update.alignment.knowledge import (
    FEATURES,
    KnowledgeModel,
    feature_matrices,
    fit_model,
    knowledge_scores,
    select_model,
)
from kg.update.alignment.lexical import LEXICAL_FEATURES, NameReader, lexical_features
from kg.update.alignment.scorers import Scores
from kg.update.alignment.text import TEXT_FEATURES, first_sentence, text_features


@pytest.fixture(scope="module")
def reader(wordnet) -> NameReader:
    return NameReader(wordnet)


def test_reading_drops_packaging_and_finds_base_forms(reader):
    bottled = reader.read("bottled_soy_sauce.o")
    assert bottled.packaged and bottled.core == ("soy", "sauce") and bottled.compound
    assert reader.read("canned_beans.o").core == ("bean",)
    teas = reader.read("teas.o")
    assert teas.core == ("tea",) and not teas.packaged and teas.synsets
    # a participle that is no packaging stays a modifier
    assert not reader.read("sliced_lemon.o").packaged


def test_lexical_features_tell_head_from_modifier_and_follow_wordnet(reader):
    queries = ["bottled soy sauce", "watermelon juice", "icebox", "milk powder can"]
    candidates = ["soy sauce", "juice", "watermelon", "refrigerator", "container", "napkin"]
    f = lexical_features(reader, queries, candidates)
    assert set(f) == set(LEXICAL_FEATURES)
    for matrix in f.values():
        assert matrix.shape == (4, 6) and matrix.min() >= 0.0 and matrix.max() <= 1.0
    assert f["same"][0, 0] == 1.0  # packaging dropped
    assert f["head"][1, 1] == 0.5 and f["modifier"][1, 1] == 0.0  # juice is the head
    assert f["modifier"][1, 2] == 1.0 and f["head"][1, 2] == 0.0  # watermelon modifies
    assert f["synonym"][2, 3] == 1.0  # icebox ~ refrigerator (one WordNet synset)
    assert f["hypernym"][3, 4] > 0.0  # a can is a container
    assert f["hyponym"][:, 4].sum() == 0.0 and not f["same"][:, 5].any()  # napkin: nothing


def test_text_features_cosine_and_genus_mention():
    descriptions = {
        "q1": "Milk powder cans are containers for powdered milk. They are made of tin.",
        "q2": "A reaction solution is a mixture of reactants.",
        "container": "A container holds things, such as milk or powder.",
        "mixture": "A mixture is a material made of two or more substances.",
    }
    f = text_features(
        ["q1", "q2", "q3"],
        ["container", "mixture", "tin"],
        descriptions,
        base=lambda w: w[:-1] if w.endswith("s") and len(w) > 3 else w,
        phrase=lambda name: (name,),
    )
    assert set(f) == set(TEXT_FEATURES)
    assert f["mention"][0, 0] == 1.0 and f["mention"][1, 1] == 1.0
    assert f["mention"][0, 2] == 0.0  # "tin" is named, but after the first sentence
    assert f["description"][0, 0] > f["description"][0, 1] > 0.0
    assert not f["description"][2].any() and not f["mention"][2].any()  # q3: no description
    assert first_sentence("One. Two.") == "One."


def _task() -> AlignmentTask:
    triples = tuple((f"q{k}.o", "with", f"c{k}.o") for k in range(8))
    return AlignmentTask(
        "toy",
        triples,
        queries=tuple(f"q{k}.o" for k in range(8)),
        candidates=tuple(f"c{k}.o" for k in range(8)),
        targets=(*(f"c{k}.o" for k in range(6)), None, None),
    )


def _features(noise: int = 0) -> dict[str, np.ndarray]:
    """``good`` marks the target; ``bad`` marks a wrong candidate; q6, q7 have no target."""
    rng = np.random.default_rng(noise)
    good, bad = np.zeros((8, 8)), np.zeros((8, 8))
    good[np.arange(6), np.arange(6)] = 1.0
    bad[np.arange(8), (np.arange(8) + 1) % 8] = 1.0
    return {"same": good, "modifier": bad, "string": rng.uniform(0, 0.1, (8, 8))}


def test_fit_model_learns_which_feature_matters():
    task = _task()
    x = _features()
    model = fit_model(x, task.target_index().numpy(), task.self_mask().numpy(), list(x), 0.01)
    weights = dict(zip(model.features, model.weights, strict=True))
    assert weights["same"] > 2.0 and weights["modifier"] < weights["same"]
    assert model.bias < 0.0  # queries without a counterpart teach that *none* wins
    scores = knowledge_scores(task, model, x)
    assert rank_metrics(scores.similarity, task.target_index())["hits_at_1"] == 1.0
    sim = scores.similarity
    assert sim[np.arange(6), np.arange(6)].min() > sim[6:].max()  # ranked above the unmatched


def test_select_model_is_seeded_and_cross_validated():
    task, x = _task(), _features()
    a = select_model(task, x, seed=3, l2s=(0.01, 1.0), folds=4)
    b = select_model(task, x, seed=3, l2s=(0.01, 1.0), folds=4)
    assert a.model == b.model and a.cv == b.cv
    assert set(a.cv) == {"0.01", "1"} and a.model.l2 in (0.01, 1.0)
    assert a.out_of_fold is not None and a.out_of_fold.shape == (8, 8)
    assert 0.0 <= a.model.threshold <= 1.0 and a.decision is not None


def test_model_round_trip_and_checks():
    model = KnowledgeModel(("string", "same"), (1.5, 3.0), -2.0, threshold=0.4, l2=0.1)
    assert KnowledgeModel.from_dict(model.as_dict()) == model
    assert not model.uses_line_bfs
    with pytest.raises(AlignmentError, match="unknown"):
        KnowledgeModel(("colour",), (1.0,), 0.0)
    with pytest.raises(AlignmentError, match="weights"):
        KnowledgeModel(("string",), (1.0, 2.0), 0.0)
    with pytest.raises(AlignmentError, match="needs the features"):
        model.logits({"string": np.zeros((2, 2))})
    task = _task()
    with pytest.raises(AlignmentError, match="counterpart"):
        fit_model(_features(), [-1] * 8, task.self_mask().numpy(), ["same"], 0.1)


def test_feature_matrices_of_a_task(reader):
    task = _task()
    wrong = Scores("line-bfs", torch.zeros(3, 3))
    with pytest.raises(AlignmentError, match="another task"):
        feature_matrices(task, reader, wrong)
    f = feature_matrices(task, reader, Scores("line-bfs", torch.full((8, 8), 0.5)))
    assert set(f) == set(FEATURES)
    assert all(m.shape == (8, 8) and np.isfinite(m).all() for m in f.values())
    assert not f["description"].any()  # the toy task has no descriptions
