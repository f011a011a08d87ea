"""The leakage-free split of SkillKG-meta and the named splits."""

from __future__ import annotations

import hashlib
import json
import subprocess
from pathlib import Path

import pytest

from kg.datasets import load_named_split, load_skillkg, make_clean_split, write_split
from kg.datasets.skillkg import SkillKGData, triple_keys
from kg.datasets.split import CleanSplit, split_names, verify_manifest

from .conftest import make_meta_dir, make_split_dir

data = pytest.mark.skillkg_data


def read_all(folder: Path) -> dict[str, bytes]:
    return {path.name: path.read_bytes() for path in sorted(folder.iterdir())}


@data
def test_counts_follow_the_ratios(clean0: CleanSplit, meta: SkillKGData) -> None:
    counts = clean0.counts()
    assert sum(counts.values()) == 13148
    assert counts == {"train": 11270, "valid": 939, "test": 939}
    for name, share in (("train", 12 / 14), ("valid", 1 / 14), ("test", 1 / 14)):
        assert counts[name] / 13148 == pytest.approx(share, abs=0.005)
    assert clean0.entities == meta.entities and clean0.relations == meta.relations


@data
def test_no_overlap_and_no_duplicates(clean0: CleanSplit) -> None:
    train, valid, test = (triple_keys(frame) for frame in clean0.frames())
    assert not train & valid and not train & test and not valid & test
    assert [len(s) for s in (train, valid, test)] == list(clean0.counts().values())


@data
def test_train_covers_every_entity_and_relation(clean0: CleanSplit) -> None:
    train = clean0.train
    entities = set(train["head"]) | set(train["tail"])
    relations = set(train["relation"])
    assert len(entities) == 3064
    for frame in (clean0.valid, clean0.test):
        assert set(frame["head"]) | set(frame["tail"]) <= entities
        assert set(frame["relation"]) <= relations


@data
def test_same_seed_same_bytes(meta: SkillKGData, clean0: CleanSplit, tmp_path: Path) -> None:
    write_split(clean0, tmp_path / "a")
    write_split(make_clean_split(meta, seed=0), tmp_path / "b")
    assert read_all(tmp_path / "a") == read_all(tmp_path / "b")


@data
def test_other_seed_other_split(meta: SkillKGData, clean0: CleanSplit) -> None:
    other = make_clean_split(meta, seed=1)
    assert triple_keys(other.test) != triple_keys(clean0.test)
    assert other.counts() == clean0.counts()


@data
def test_written_split_reads_back(clean0: CleanSplit, tmp_path: Path) -> None:
    manifest = write_split(clean0, tmp_path / "clean")
    assert manifest == tmp_path / "clean" / "MANIFEST.sha256"
    back = load_skillkg(tmp_path / "clean")
    assert back.layout == "split"
    assert back.entities == clean0.entities and back.relations == clean0.relations
    stats = back.stats()
    assert stats["test_in_train"] == 0
    assert stats["splits"] == {
        "train": {"lines": 11270, "unique": 11270},
        "valid": {"lines": 939, "unique": 939},
        "test": {"lines": 939, "unique": 939},
    }
    for name, frame in zip(("train", "valid", "test"), clean0.frames(), strict=True):
        assert triple_keys(back.triples[name]) == triple_keys(frame)
    lines = (tmp_path / "clean" / "train.txt").read_text().splitlines()
    assert lines == sorted(lines)


@data
def test_manifest_and_split_json(clean0: CleanSplit, tmp_path: Path) -> None:
    folder = tmp_path / "clean"
    write_split(clean0, folder)
    entries = [line.split("  ") for line in (folder / "MANIFEST.sha256").read_text().splitlines()]
    names = [name for _, name in entries]
    assert names == sorted(
        ["entities.dict", "relations.dict", "train.txt", "valid.txt", "test.txt", "split.json"]
    )
    for digest, name in entries:
        assert hashlib.sha256((folder / name).read_bytes()).hexdigest() == digest
    info = json.loads((folder / "split.json").read_text())
    assert info["seed"] == 0 and info["source"] == "SkillKG-meta"
    assert info["ratios"] == [12, 1, 1]
    assert info["counts"] == {
        "train": 11270,
        "valid": 939,
        "test": 939,
        "entities": 3064,
        "relations": 18,
    }
    assert info["sha256"] == {name: d for d, name in entries if name != "split.json"}
    assert verify_manifest(folder) == []
    with (folder / "test.txt").open("a") as stream:
        stream.write("x.o\tto\ty.o\n")
    assert verify_manifest(folder) == ["test.txt"]


@data
def test_manifest_is_sha256sum_compatible(clean0: CleanSplit, tmp_path: Path) -> None:
    write_split(clean0, tmp_path)
    try:
        result = subprocess.run(
            ["sha256sum", "--check", "--quiet", "MANIFEST.sha256"],
            cwd=tmp_path,
            capture_output=True,
            check=False,
        )
    except FileNotFoundError:
        pytest.skip("sha256sum is not installed")
    assert result.returncode == 0, result.stdout + result.stderr


def test_small_source_split_keeps_coverage(tmp_path: Path) -> None:
    tiny = load_skillkg(make_meta_dir(tmp_path / "meta"))
    clean = make_clean_split(tiny, seed=3)
    # every triple of the tiny graph is the only one of its relation: nothing can be held out
    assert clean.counts() == {"train": 5, "valid": 0, "test": 0}
    write_split(clean, tmp_path / "out")
    assert load_skillkg(tmp_path / "out").stats()["triples"] == 5


@pytest.mark.parametrize("ratios", [(0, 1, 1), (12, -1, 1), (12, 1)])
def test_bad_ratios(tmp_path: Path, ratios: tuple) -> None:
    tiny = load_skillkg(make_meta_dir(tmp_path / "meta"))
    with pytest.raises(ValueError, match="ratios"):
        make_clean_split(tiny, ratios=ratios)


# ----------------------------------------------------------------- named splits
@data
def test_named_paper_split(data_root: Path) -> None:
    assert split_names == ("paper", "clean")
    train, valid, test = load_named_split("paper", data_root)
    assert (len(train), len(valid), len(test)) == (9228, 770, 770)


@data
def test_named_clean_split_and_cache(data_root: Path, tmp_path: Path, clean0: CleanSplit) -> None:
    fresh = load_named_split("clean", data_root)
    assert [len(f) for f in fresh] == [11270, 939, 939]
    cache = tmp_path / "cache"
    built = load_named_split("clean", data_root, cache=cache)
    assert verify_manifest(cache) == []
    first = read_all(cache)
    cached = load_named_split("clean", data_root, cache=cache)
    assert read_all(cache) == first
    for a, b in zip(built, cached, strict=True):
        assert triple_keys(a) == triple_keys(b)
    # a cache written for another seed is rebuilt
    other = load_named_split("clean", data_root, seed=5, cache=cache)
    assert json.loads((cache / "split.json").read_text())["seed"] == 5
    assert triple_keys(other.test) != triple_keys(clean0.test)


def test_named_split_from_a_path(tmp_path: Path) -> None:
    folder = make_split_dir(tmp_path / "mine")
    frames = load_named_split(folder)
    assert [len(f) for f in frames] == [6, 2, 1]
    assert len(load_named_split(str(folder)).train) == 6
    root = tmp_path / "root"
    make_split_dir(root / "split")
    assert len(load_named_split(root).valid) == 2  # a data root: its split/ folder


def test_unknown_split_name(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="paper, clean"):
        load_named_split("leaky", tmp_path)


def test_meta_folder_is_not_a_split(tmp_path: Path) -> None:
    folder = make_meta_dir(tmp_path / "meta")
    with pytest.raises(ValueError, match="meta layout"):
        load_named_split(folder)
