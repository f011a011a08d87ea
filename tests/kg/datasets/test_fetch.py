"""Fetching the published files: file:// mirrors only, never the network."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from kg.datasets import fetch_skillkg, load_skillkg, resolve_data_root
from kg.datasets.fetch import (
    COMMIT,
    DEFAULT_URL,
    FILES,
    ChecksumError,
    FetchError,
    default_data_dir,
)
from kg.errors import DataNotFoundError

data = pytest.mark.skillkg_data


def tree(folder: Path) -> dict[str, bytes]:
    if not folder.exists():
        return {}
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def test_table_describes_the_pinned_commit() -> None:
    expected = f"https://raw.githubusercontent.com/tsingmr/SkillKG/{COMMIT}"
    assert expected == DEFAULT_URL
    assert len(FILES) == 19
    assert {f.local.split("/")[0] for f in FILES} == {"split", "SkillKG-meta", "SkillKG"}
    assert "Embedding/data/skillkg/train.txt" in {f.remote for f in FILES}
    assert all(len(f.sha256) == 64 for f in FILES)


@data
def test_checksums_match_the_shared_copy(data_root: Path) -> None:
    for file in FILES:
        raw = (data_root / file.local).read_bytes()
        assert (len(raw), hashlib.sha256(raw).hexdigest()) == (file.size, file.sha256), file.local


@data
def test_fetch_from_a_mirror(mirror: Path, data_root: Path, tmp_path: Path) -> None:
    dest = tmp_path / "data"
    assert fetch_skillkg(dest, base_url=mirror.as_uri(), progress=False) == dest
    assert tree(dest) == {f.local: (data_root / f.local).read_bytes() for f in FILES}
    assert load_skillkg(dest, variant="split").stats()["test_in_train"] == 304


@data
def test_valid_files_are_kept_and_force_downloads_again(mirror: Path, tmp_path: Path) -> None:
    dest = fetch_skillkg(tmp_path / "data", base_url=mirror.as_uri(), progress=False)
    # a valid copy needs no source at all
    assert fetch_skillkg(dest, base_url=(tmp_path / "gone").as_uri(), progress=False) == dest
    with pytest.raises(FetchError):
        fetch_skillkg(dest, base_url=(tmp_path / "gone").as_uri(), force=True, progress=False)
    # a damaged local file is replaced
    (dest / "split" / "test.txt").write_text("broken\n")
    fetch_skillkg(dest, base_url=mirror.as_uri(), progress=False)
    assert (dest / "split" / "test.txt").stat().st_size == 20621


@data
def test_corrupted_file_fails_and_leaves_nothing(mirror: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad-mirror"
    for file in FILES:
        target = bad / file.remote
        target.parent.mkdir(parents=True, exist_ok=True)
        raw = (mirror / file.remote).read_bytes()
        if file.local == "SkillKG-meta/gt2id.txt":
            raw = raw.replace(b"instanceof", b"instanceOf", 1)
        target.write_bytes(raw)
    dest = tmp_path / "data"
    with pytest.raises(ChecksumError, match=r"gt2id\.txt") as error:
        fetch_skillkg(dest, base_url=bad.as_uri(), progress=False)
    assert "SHA-256" in str(error.value)
    assert not dest.exists()
    # into an existing folder: it is left exactly as it was
    dest.mkdir()
    (dest / "notes.txt").write_text("mine\n")
    with pytest.raises(ChecksumError):
        fetch_skillkg(dest, base_url=bad.as_uri(), progress=False)
    assert tree(dest) == {"notes.txt": b"mine\n"}
    assert sorted(p.name for p in dest.iterdir()) == ["notes.txt"]


@data
def test_missing_remote_file_is_a_fetch_error(mirror: Path, tmp_path: Path) -> None:
    partial = tmp_path / "partial"
    for file in FILES:
        if file.local != "split/valid.txt":
            target = partial / file.remote
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes((mirror / file.remote).read_bytes())
    dest = tmp_path / "data"
    with pytest.raises(FetchError, match=r"could not download .*valid\.txt.*--url") as error:
        fetch_skillkg(dest, base_url=partial.as_uri(), progress=False)
    assert not isinstance(error.value, ChecksumError)
    assert not dest.exists()


def test_unreachable_url_is_a_fetch_error(tmp_path: Path) -> None:
    with pytest.raises(FetchError, match="could not download"):
        fetch_skillkg(tmp_path / "d", base_url="http://127.0.0.1:9", progress=False)
    assert not (tmp_path / "d").exists()


@data
def test_default_destination_is_the_cache_and_is_found(mirror: Path) -> None:
    with pytest.raises(DataNotFoundError, match="skillkg data fetch"):
        resolve_data_root(None)
    root = fetch_skillkg(base_url=mirror.as_uri(), progress=False)
    assert root == default_data_dir()
    assert root.parts[-2:] == ("data", "skillkg")
    assert resolve_data_root(None) == root
    assert load_skillkg().stats()["unique_triples"] == 13148
