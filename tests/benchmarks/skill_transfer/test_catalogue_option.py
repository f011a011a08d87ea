"""``--catalogue FILE``: the benchmarks run on a user's catalogue and name it; a bad one exits 2."""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

import agents.registry
from benchmarks.cli import app
from benchmarks.common.catalogue import describe
from benchmarks.skill_transfer.physics import PhysicsConfig, choose_all
from kg.makedrink import default_path, load_catalogue
from kg.makedrink.novel import committed_catalogues

runner = CliRunner()


def _text(output: str) -> str:
    return " ".join(re.sub(r"[│╭╮╰╯─]", " ", output).split())


@pytest.fixture
def bad_catalogue(tmp_path: Path) -> Path:
    """The packaged catalogue with one beverage's form misspelt."""
    text = default_path().read_text().replace('form = "liquid"', 'form = "liquidd"', 1)
    path = tmp_path / "bad.toml"
    path.write_text(text)
    return path


@pytest.fixture
def no_agent(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("an agent was made before the catalogue was checked")

    monkeypatch.setattr(agents.registry, "make_agent", refuse)


@pytest.mark.parametrize(
    "args",
    [
        ["bench", "skill-transfer", "--agents", "pattern"],
        ["bench", "skill-transfer", "--agents", "pattern", "--execution", "physics"],
        ["bench", "link-prediction", "--agents", "transe", "--seeds", "1"],
        ["bench", "oracle", "--templates", "Pour_Tea_e"],
        ["leaderboard", "--stages", "make-drink"],
    ],
)
def test_a_bad_catalogue_exits_2_with_the_loaders_message_and_writes_nothing(
    args: list[str], bad_catalogue: Path, tmp_path: Path, no_agent: None,
    monkeypatch: pytest.MonkeyPatch,
) -> None:  # fmt: skip
    monkeypatch.setenv("SKILLKG_RUNS", str(tmp_path / "runs"))
    out = tmp_path / "out" / ("x.json" if args[0] == "bench" else "")
    result = runner.invoke(app, [*args, "--catalogue", str(bad_catalogue), "--out", str(out)])
    assert result.exit_code == 2, result.output
    text = _text(result.output)
    assert "liquidd" in text and "bad.toml" in text, text
    assert "Traceback" not in result.output
    assert not (tmp_path / "out").exists() and not (tmp_path / "runs").exists()


def test_a_missing_catalogue_exits_2(tmp_path: Path, no_agent: None) -> None:
    result = runner.invoke(
        app, ["bench", "skill-transfer", "--catalogue", str(tmp_path / "nope.toml")]
    )
    assert result.exit_code == 2, result.output
    assert "nope.toml" in _text(result.output)


def test_symbolic_skill_transfer_runs_on_a_novel_catalogue_and_names_it(tmp_path: Path) -> None:
    path = committed_catalogues("distractors")[0]
    out = tmp_path / "st.json"
    result = runner.invoke(
        app,
        ["bench", "skill-transfer", "--agents", "pattern,handling", "--seeds", "1",
         "--catalogue", str(path), "--out", str(out)],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    report = json.loads(out.read_text())
    assert report["catalogue"] == {
        "path": str(path),
        "sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
    }
    assert report["tests"] == [t.key for t in load_catalogue(path).tests()]
    assert report["catalogue"]["sha256"] in out.with_suffix(".md").read_text()
    assert set(report["agents"]) == {"pattern", "handling"}


def test_the_packaged_catalogue_is_named_by_default() -> None:
    named = describe(None)
    assert named["path"] == str(default_path())
    assert named["sha256"] == hashlib.sha256(default_path().read_bytes()).hexdigest()


def test_physics_choices_use_the_catalogues_tests() -> None:
    path = committed_catalogues("recombined")[0]
    test = load_catalogue(path).tests()[0].key
    config = PhysicsConfig(agents=("pattern",), seeds=1, trials=1, tasks=(test,),
                           catalogue=str(path))  # fmt: skip
    choices = choose_all(config, progress=lambda _: None, oracle=False)
    assert [c["template"] for c in choices] == [test]
    with pytest.raises(ValueError, match="unknown test template"):
        choose_all(PhysicsConfig(agents=("pattern",), seeds=1, trials=1, tasks=(test,)),
                   progress=lambda _: None, oracle=False)  # fmt: skip


def test_leaderboard_refuses_a_catalogue_with_update_results(tmp_path: Path) -> None:
    path = committed_catalogues("recombined")[0]
    result = runner.invoke(app, ["leaderboard", "--update-results", "--catalogue", str(path)])
    assert result.exit_code == 2, result.output
    assert "packaged catalogue" in _text(result.output)


def test_leaderboard_refuses_other_priors_when_the_rl_stage_runs(tmp_path: Path) -> None:
    text = default_path().read_text()
    prior = '[templates.Pour_Tea_a]\ntask_type = "Pour_Drink"\nbeverage = "tea_a"\nrole = "prior"'
    assert prior in text
    path = tmp_path / "fewer_priors.toml"
    path.write_text(text.replace(prior, prior.replace('"prior"', '"test"')))
    result = runner.invoke(app, ["leaderboard", "--catalogue", str(path), "--out",
                                 str(tmp_path / "lb")])  # fmt: skip
    assert result.exit_code == 2, result.output
    assert "RL stage trains on the packaged priors" in _text(result.output)
    assert not (tmp_path / "lb").exists()


def test_leaderboard_make_drink_stage_reports_the_catalogue(tmp_path: Path) -> None:
    from benchmarks.leaderboard.stages import Options, stage_make_drink

    path = committed_catalogues("partial")[0]
    result = stage_make_drink(Options(out=tmp_path, data=None, quick=True, catalogue=path))
    assert result.data["catalogue"] == describe(path)
    assert result.data["tests"] == len(load_catalogue(path).tests())
    assert str(path) in result.markdown


def test_the_oracle_benchmark_resolves_the_catalogues_templates() -> None:
    from benchmarks.skill_transfer.oracle_execution import resolve_templates

    path = committed_catalogues("text-only")[1]
    assert resolve_templates(None, str(path)) == list(load_catalogue(path).templates)
    with pytest.raises(ValueError, match="unknown template"):
        resolve_templates(["Pour_Tea_e"], str(path))
