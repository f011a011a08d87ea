"""Fixtures of the dataset tests: the published SkillKG files and small hand-written layouts."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from kg.datasets.fetch import FILES
from kg.datasets.skillkg import SkillKGData, load_skillkg
from kg.datasets.split import CleanSplit, make_clean_split

REPO_ROOT = Path(__file__).resolve().parents[3]
#: Read once at import: the autouse fixture below unsets SKILLKG_DATA inside each test.
_DATA_ENV = os.environ.get("SKILLKG_DATA")


def skillkg_data_dir() -> Path:
    """The SkillKG dataset root: ``$SKILLKG_DATA`` or ``../shared/datasets/skillkg``."""
    env = _DATA_ENV
    return Path(env) if env else (REPO_ROOT / ".." / "shared" / "datasets" / "skillkg").resolve()


@pytest.fixture(scope="session")
def data_root() -> Path:
    """The published SkillKG root; skips (fails under CI) when it is missing."""
    root = skillkg_data_dir()
    if not all((root / f.local).is_file() for f in FILES):
        message = f"SkillKG data not found at {root}; set SKILLKG_DATA to the dataset root"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    return root


@pytest.fixture(scope="session")
def meta(data_root: Path) -> SkillKGData:
    return load_skillkg(data_root, variant="meta")


@pytest.fixture(scope="session")
def paper(data_root: Path) -> SkillKGData:
    return load_skillkg(data_root, variant="split")


@pytest.fixture(scope="session")
def clean0(meta: SkillKGData) -> CleanSplit:
    return make_clean_split(meta, seed=0)


@pytest.fixture(scope="session")
def mirror(data_root: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A local copy of the files laid out like the tsingmr/SkillKG repository."""
    base = tmp_path_factory.mktemp("mirror")
    for file in FILES:
        target = base / file.remote
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(data_root / file.local, target)
    return base


@pytest.fixture(autouse=True)
def _isolated_cache(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch):
    """Keep every test away from the user's real cache and data settings."""
    monkeypatch.setenv("SKILLKG_CACHE", str(tmp_path_factory.mktemp("cache")))
    monkeypatch.delenv("SKILLKG_DATA", raising=False)


# ------------------------------------------------------------------ tiny layouts
ENTITIES = ("take.a", "human.i", "cup.o", "table.o", "Make_Tea.t", "kitchen.l")
RELATIONS = ("subject", "object", "on", "contain", "in", "category")
TRIPLES = (
    ("take.a", "subject", "human.i"),
    ("take.a", "object", "cup.o"),
    ("take.a", "on", "table.o"),
    ("Make_Tea.t", "contain", "take.a"),
    ("take.a", "in", "kitchen.l"),
)


def write(path: Path, lines: list[str]) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(line + "\n" for line in lines), encoding="utf-8")
    return path


def make_split_dir(folder: Path) -> Path:
    """A small valid split-layout folder."""
    write(folder / "entities.dict", [f"{i}\t{n}" for i, n in enumerate(ENTITIES)])
    write(folder / "relations.dict", [f"{i}\t{n}" for i, n in enumerate(RELATIONS)])
    lines = ["\t".join(t) for t in TRIPLES]
    write(folder / "train.txt", [*lines, lines[0]])
    write(folder / "valid.txt", lines[:2])
    write(folder / "test.txt", lines[2:3])
    return folder


def make_meta_dir(folder: Path) -> Path:
    """A small valid meta-layout folder."""
    ids = {name: i for i, name in enumerate(ENTITIES)}
    relations = [r for r in RELATIONS if r != "category"]
    write(folder / "entity2text.txt", [f"{i}\t{n}" for n, i in ids.items()])
    write(folder / "entity2textlong.txt", [f"{i}\tAbout {n}." for n, i in ids.items()])
    write(folder / "relations.txt", relations)
    write(folder / "gt2id.txt", [f"{ids[h]}\t{r}\t{ids[t]}" for h, r, t in TRIPLES])
    return folder


@pytest.fixture
def split_dir(tmp_path: Path) -> Path:
    return make_split_dir(tmp_path / "split")


@pytest.fixture
def meta_dir(tmp_path: Path) -> Path:
    return make_meta_dir(tmp_path / "SkillKG-meta")
