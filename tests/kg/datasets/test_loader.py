"""Loading the published SkillKG layouts: counts, layout detection, data resolution."""

from __future__ import annotations

import time
from pathlib import Path

import pandas as pd
import pytest

from kg.datasets import load_skillkg, resolve_data_root
from kg.datasets.skillkg import SkillKGData, detect_layout
from kg.errors import DataNotFoundError
from kg.schema import KnowledgeType, Layer
from kg.store.memory import MemoryStore

from .conftest import ENTITIES, make_meta_dir, make_split_dir

data = pytest.mark.skillkg_data


@data
def test_paper_split_statistics(paper: SkillKGData) -> None:
    assert paper.layout == "split"
    assert len(paper.entities) == 946
    assert len(paper.relations) == 18
    assert "category" in paper.relations
    assert paper.descriptions == {}
    lines = {name: len(frame) for name, frame in paper.triples.items()}
    assert lines == {"train": 9228, "valid": 770, "test": 770}
    unique = {name: len(paper.unique_triples(name)) for name in paper.splits}
    assert unique == {"train": 3767, "valid": 512, "test": 498}
    assert paper.stats() == {
        "entities": 946,
        "relations": 18,
        "triples": 10768,
        "unique_triples": 4182,
        "splits": {
            "train": {"lines": 9228, "unique": 3767},
            "valid": {"lines": 770, "unique": 512},
            "test": {"lines": 770, "unique": 498},
        },
        "test_in_train": 304,
    }


@data
def test_paper_split_keeps_the_unsuffixed_erratum(paper: SkillKGData) -> None:
    assert paper.entities[941] == "soybean_oil"
    assert paper.entities[82] == "soybean_oil.o"
    assert any("entities.dict:942" in note for note in paper.notes)


@data
def test_meta_statistics(meta: SkillKGData) -> None:
    assert meta.layout == "meta"
    assert meta.path.name == "SkillKG-meta"
    assert meta.stats() == {
        "entities": 3064,
        "relations": 18,
        "triples": 13154,
        "unique_triples": 13148,
    }
    assert meta.entities[:3] == ("take_0fof1g.a", "take.a", "human.i")
    assert meta.relations[0] == "instanceof"
    assert len(meta.descriptions) == 3064
    assert meta.descriptions["take.a"].startswith("Take (as a verb)")
    assert meta.notes == ()


@data
def test_skillkg_variant(data_root: Path) -> None:
    plain = load_skillkg(data_root, variant="skillkg")
    assert plain.path.name == "SkillKG"
    assert plain.stats() == {
        "entities": 3005,
        "relations": 17,
        "triples": 11074,
        "unique_triples": 11068,
    }


@data
def test_meta_loads_fast(data_root: Path) -> None:
    load_skillkg(data_root)  # warm the file cache
    start = time.perf_counter()
    load_skillkg(data_root)
    assert time.perf_counter() - start < 1.0


@data
def test_frames_are_categorical_with_ids_as_codes(meta: SkillKGData, paper: SkillKGData) -> None:
    frame = paper.frame()
    assert list(frame.columns) == ["head", "relation", "tail", "split"]
    assert all(isinstance(frame[c].dtype, pd.CategoricalDtype) for c in frame.columns)
    assert frame["split"].value_counts().to_dict() == {"train": 9228, "valid": 770, "test": 770}
    assert list(frame["head"].cat.categories) == list(paper.entities)
    first = meta.triples["all"].iloc[0]
    assert tuple(first) == ("take_0fof1g.a", "instanceof", "take.a")
    codes = meta.triples["all"]["tail"].cat.codes
    assert int(codes.iloc[0]) == 1  # take.a has id 1 in entity2text.txt
    assert len(meta.frame("all")) == 13154


def test_unknown_split_lists_choices(split_dir: Path) -> None:
    loaded = load_skillkg(split_dir)
    with pytest.raises(ValueError, match="all, train, valid, test"):
        loaded.frame("dev")


@data
def test_meta_to_knowledge_base(meta: SkillKGData) -> None:
    kb = meta.to_knowledge_base()
    assert isinstance(kb, MemoryStore)
    stats = kb.stats()
    assert (stats.entities, stats.triples) == (3064, 13148)
    cup = kb.get_entity("take_0fof1g.a")
    assert cup.layer is Layer.ACTION and cup.ktype is KnowledgeType.TEMPLATE
    concept = kb.get_entity("take.a")
    assert concept.ktype is KnowledgeType.ONTOLOGY
    assert concept.description.startswith("Take (as a verb)")


@data
def test_paper_to_knowledge_base_merges_the_erratum(paper: SkillKGData) -> None:
    kb = paper.to_knowledge_base(MemoryStore())
    assert kb.stats().entities == 945
    assert not kb.has_entity("soybean_oil")
    assert ("hypernym", "oil.o") in kb.out_edges("soybean_oil.o")


def test_to_knowledge_base_is_one_atomic_add(meta_dir: Path) -> None:
    calls = []

    class Recording(MemoryStore):
        def add(self, entities=(), triples=()):
            calls.append((list(entities), list(triples)))
            super().add(calls[-1][0], calls[-1][1])

    kb = load_skillkg(meta_dir).to_knowledge_base(Recording())
    assert len(calls) == 1
    assert [e.name for e in calls[0][0]] == list(ENTITIES)
    assert kb.get_entity("cup.o").description == "About cup.o."


# ------------------------------------------------------------- layout detection
def test_detects_layout_of_a_single_folder(split_dir: Path, meta_dir: Path) -> None:
    assert detect_layout(split_dir) == "split"
    assert detect_layout(meta_dir) == "meta"
    assert detect_layout(split_dir.parent) is None
    # a layout folder is read as what it is, whatever the variant
    assert load_skillkg(split_dir, variant="meta").layout == "split"
    assert load_skillkg(meta_dir, variant="split").layout == "meta"


def test_root_chooses_folder_by_variant(tmp_path: Path) -> None:
    make_split_dir(tmp_path / "split")
    make_meta_dir(tmp_path / "SkillKG-meta")
    make_meta_dir(tmp_path / "SkillKG")
    assert load_skillkg(tmp_path).path == tmp_path / "SkillKG-meta"
    assert load_skillkg(tmp_path, variant="split").path == tmp_path / "split"
    assert load_skillkg(tmp_path, variant="skillkg").path == tmp_path / "SkillKG"


def test_bad_variant_lists_choices(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="split, meta, skillkg"):
        load_skillkg(tmp_path, variant="full")


def test_root_without_the_variant_folder(tmp_path: Path) -> None:
    make_split_dir(tmp_path / "split")
    with pytest.raises(DataNotFoundError, match="SkillKG-meta/"):
        load_skillkg(tmp_path)


# ------------------------------------------------------------- data resolution
def test_explicit_path_wins(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SKILLKG_DATA", str(tmp_path / "elsewhere"))
    assert resolve_data_root(tmp_path) == tmp_path


def test_env_var_names_the_root(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    make_meta_dir(tmp_path / "SkillKG-meta")
    monkeypatch.setenv("SKILLKG_DATA", str(tmp_path))
    assert resolve_data_root(None) == tmp_path
    assert load_skillkg().path == tmp_path / "SkillKG-meta"


def test_env_var_to_a_missing_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SKILLKG_DATA", str(tmp_path / "nope"))
    with pytest.raises(DataNotFoundError, match=r"SKILLKG_DATA=.*does not exist"):
        resolve_data_root(None)


def test_missing_explicit_path(tmp_path: Path) -> None:
    with pytest.raises(DataNotFoundError, match="--data DIR"):
        load_skillkg(tmp_path / "nope")


def test_nothing_found_says_how_to_fix() -> None:
    with pytest.raises(DataNotFoundError) as error:
        resolve_data_root(None)
    message = str(error.value)
    for hint in ("--data DIR", "SKILLKG_DATA", "skillkg data fetch"):
        assert hint in message
