"""Bad input files: every error names the file and the 1-based line."""

from __future__ import annotations

from pathlib import Path

import pytest

from kg.datasets import load_skillkg
from kg.errors import ArgumentError, DataFormatError, DataNotFoundError

from .conftest import write


def lines_of(path: Path) -> list[str]:
    return path.read_text(encoding="utf-8").splitlines()


def replace_line(path: Path, number: int, text: str) -> None:
    """Replace 1-based line ``number`` of ``path``."""
    lines = lines_of(path)
    lines[number - 1] = text
    write(path, lines)


def check(folder: Path, file: str, line: int, *words: str) -> DataFormatError:
    with pytest.raises(DataFormatError) as caught:
        load_skillkg(folder)
    error = caught.value
    assert error.path.name == file
    assert error.line == line
    assert f"{file}:{line}:" in str(error)
    for word in words:
        assert word in str(error)
    return error


@pytest.mark.parametrize(
    ("file", "line", "text", "words"),
    [
        ("train.txt", 3, "take.a\tobject", ["3 tab-separated", "found 2"]),
        ("train.txt", 2, "take.a\tobject\tcup.o\textra", ["found 4"]),
        ("valid.txt", 1, "take.a\t\tcup.o", ["empty relation"]),
        ("test.txt", 1, "take.a\ton\tsaucer.o", ["unknown entity 'saucer.o'", "entities.dict"]),
        ("train.txt", 4, "take.a\tbelow\tcup.o", ["unknown relation 'below'"]),
        ("train.txt", 5, "take.a\ttypeof\tcup.o", ["relation 'typeof'", "relations.dict"]),
        ("relations.dict", 2, "1\tbelow", ["unknown relation 'below'"]),
        ("entities.dict", 3, "2\tcup.x", ["unknown suffix '.x'"]),
        ("entities.dict", 4, "3\ttable", ["no layer suffix"]),
        ("entities.dict", 2, "x\thuman.i", ["id 'x'"]),
        ("entities.dict", 5, "0\tMake_Tea.t", ["duplicate id 0", "line 1"]),
        ("entities.dict", 6, "5\ttake.a", ["duplicate name 'take.a'"]),
    ],
)
def test_split_layout_errors(
    split_dir: Path, file: str, line: int, text: str, words: list[str]
) -> None:
    replace_line(split_dir / file, line, text)
    check(split_dir, file, line, *words)


@pytest.mark.parametrize(
    ("file", "line", "text", "words"),
    [
        ("gt2id.txt", 2, "0\tobject", ["found 2"]),
        ("gt2id.txt", 3, "0\ton\t99", ["unknown entity id 99", "entity2text.txt"]),
        ("gt2id.txt", 1, "0\tbelow\t1", ["unknown relation 'below'"]),
        ("gt2id.txt", 4, "0\tcategory\t1", ["relation 'category'", "relations.txt"]),
        ("gt2id.txt", 5, "a\tin\t5", ["id 'a'"]),
        ("entity2text.txt", 3, "2\tcup.q", ["unknown suffix '.q'"]),
        ("entity2text.txt", 2, "1", ["found 1"]),
        ("entity2textlong.txt", 2, "77\tA text.", ["unknown entity id 77"]),
        ("entity2textlong.txt", 3, "2\t ", ["empty description"]),
        ("entity2textlong.txt", 4, "0\tAgain.", ["duplicate id 0"]),
        ("relations.txt", 2, "object\textra", ["found 2"]),
        ("relations.txt", 3, "near", ["unknown relation 'near'"]),
        ("relations.txt", 4, "subject", ["duplicate relation 'subject'"]),
    ],
)
def test_meta_layout_errors(
    meta_dir: Path, file: str, line: int, text: str, words: list[str]
) -> None:
    replace_line(meta_dir / file, line, text)
    check(meta_dir, file, line, *words)


def test_description_may_hold_tabs(meta_dir: Path) -> None:
    replace_line(meta_dir / "entity2textlong.txt", 1, "0\tTake\tthings.")
    assert load_skillkg(meta_dir).descriptions["take.a"] == "Take\tthings."


def test_blank_lines_and_crlf_are_accepted(split_dir: Path) -> None:
    path = split_dir / "train.txt"
    path.write_bytes(path.read_bytes().replace(b"\n", b"\r\n") + b"\n\n")
    assert len(load_skillkg(split_dir).triples["train"]) == 6


def test_blank_lines_keep_line_numbers(split_dir: Path) -> None:
    write(split_dir / "valid.txt", ["", "take.a\tsubject\thuman.i", "", "take.a"])
    check(split_dir, "valid.txt", 4, "found 1")


def test_not_utf8(meta_dir: Path) -> None:
    path = meta_dir / "entity2textlong.txt"
    path.write_bytes(path.read_bytes() + b"9\tcaf\xe9\n")
    check(meta_dir, "entity2textlong.txt", 7, "UTF-8")


@pytest.mark.parametrize("missing", ["test.txt", "relations.dict"])
def test_missing_split_file(split_dir: Path, missing: str) -> None:
    (split_dir / missing).unlink()
    with pytest.raises(DataNotFoundError, match=f"lacks {missing}"):
        load_skillkg(split_dir)


@pytest.mark.parametrize("missing", ["entity2textlong.txt", "relations.txt", "gt2id.txt"])
def test_missing_meta_file(meta_dir: Path, missing: str) -> None:
    (meta_dir / missing).unlink()
    with pytest.raises(DataNotFoundError, match=f"lacks {missing}"):
        load_skillkg(meta_dir)


@pytest.mark.parametrize("file", ["gt2id.txt", "entity2text.txt", "relations.txt"])
def test_an_empty_meta_file_is_an_error(meta_dir: Path, file: str) -> None:
    (meta_dir / file).write_text("\n  \n", encoding="utf-8")
    with pytest.raises(DataFormatError, match="holds no") as caught:
        load_skillkg(meta_dir)
    assert caught.value.path.name == file and "empty" in str(caught.value)


@pytest.mark.parametrize("file", ["train.txt", "entities.dict", "relations.dict"])
def test_an_empty_split_file_is_an_error(split_dir: Path, file: str) -> None:
    (split_dir / file).write_text("", encoding="utf-8")
    with pytest.raises(DataFormatError, match="holds no") as caught:
        load_skillkg(split_dir)
    assert caught.value.path.name == file


def test_an_empty_valid_or_test_split_is_allowed(split_dir: Path) -> None:
    (split_dir / "valid.txt").write_text("", encoding="utf-8")
    assert load_skillkg(split_dir).stats()["splits"]["valid"] == {"lines": 0, "unique": 0}


def test_an_unknown_variant_is_an_argument_error(meta_dir: Path) -> None:
    with pytest.raises(ArgumentError, match="split, meta, skillkg"):
        load_skillkg(meta_dir.parent, variant="bogus")
    assert issubclass(ArgumentError, ValueError)
