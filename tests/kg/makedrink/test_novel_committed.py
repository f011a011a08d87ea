"""The committed novel catalogues (``kg/makedrink/data/novel``) are what their commands make."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from kg.makedrink import ground_truth, load_catalogue
from kg.makedrink.novel import (
    EVALUATION_BEVERAGES,
    EVALUATION_SEEDS,
    LEVELS,
    command_line,
    committed_catalogues,
    generate_novel,
    novel_dir,
)
from kg.makedrink.oracle import oracle_bound

FILES = committed_catalogues()


def test_one_file_per_level_and_seed() -> None:
    assert len(FILES) == len(LEVELS) * len(EVALUATION_SEEDS) >= 20
    assert sorted(p.name for p in novel_dir().glob("*.toml")) == sorted(p.name for p in FILES)
    readme = (novel_dir() / "README.md").read_text(encoding="utf-8")
    for path in FILES:
        level, seed = path.stem.rsplit("-", 1)
        command = command_line(int(seed), EVALUATION_BEVERAGES, level, None, None)
        assert command.replace("FILE", f"kg/makedrink/data/novel/{path.name}") in readme


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_committed_catalogue_is_valid(path) -> None:
    level, seed = path.stem.rsplit("-", 1)
    cat = load_catalogue(path)
    assert (cat.meta["level"], cat.meta["seed"]) == (level, int(seed))
    assert cat.meta["new_beverages"] == EVALUATION_BEVERAGES
    assert 24 <= len(cat.tests()) <= 28 and len(cat.priors()) == 9
    assert oracle_bound(cat).bound == 1.0


@pytest.mark.parametrize("level", LEVELS)
def test_seed_0_regenerates_byte_for_byte(level: str) -> None:
    path = novel_dir() / f"{level}-0.toml"
    assert generate_novel(0, EVALUATION_BEVERAGES, level).text == path.read_text(encoding="utf-8")


@pytest.mark.slow
@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_every_file_regenerates_byte_for_byte(path) -> None:
    level, seed = path.stem.rsplit("-", 1)
    made = generate_novel(int(seed), EVALUATION_BEVERAGES, level)
    assert made.text == path.read_text(encoding="utf-8")


@pytest.mark.parametrize("seed", EVALUATION_SEEDS)
def test_text_only_and_partial_hold_recombined_physics(seed: int) -> None:
    """What physics sees (packaging, form, size, mass) and the ground truths are recombined's."""
    plain = load_catalogue(novel_dir() / f"recombined-{seed}.toml")
    for level in ("text-only", "partial"):
        other = load_catalogue(novel_dir() / f"{level}-{seed}.toml")
        assert list(other.templates) == list(plain.templates)
        for key, bev in plain.beverages.items():
            mine = other.beverages[key]
            assert (mine.packaging, mine.form, mine.size, mine.mass, mine.shape) == (
                bev.packaging, bev.form, bev.size, bev.mass, bev.shape
            )  # fmt: skip
        for test in plain.tests():
            assert ground_truth(other, test.key) == ground_truth(plain, test.key)


def test_another_process_makes_the_same_bytes(tmp_path) -> None:
    """A fresh interpreter (another hash seed) writes the committed file through the CLI."""
    out = tmp_path / "distractors-1.toml"
    code = (
        "import sys; from kg.datasets.cli import data_app; "
        "sys.argv = ['skillkg', 'novel-catalogue', '--seed', '1', '--beverages', '10', "
        f"'--level', 'distractors', '--out', {str(out)!r}]; data_app()"
    )
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert out.read_bytes() == (novel_dir() / "distractors-1.toml").read_bytes()
