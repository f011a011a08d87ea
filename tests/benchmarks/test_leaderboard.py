from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from benchmarks.cli import app
from benchmarks.common.runs import reference_results
from benchmarks.leaderboard.board import resolve_out
from benchmarks.submission import validate_file

runner = CliRunner()


def test_help_lists_commands() -> None:
    result = runner.invoke(app, ["--help"])
    assert result.exit_code == 0
    for command in ("kb", "data", "leaderboard"):
        assert command in result.output


@pytest.mark.timeout(1200)  # every stage, small: about 4 min alone on 2 cores
def test_quick_leaderboard(skillkg_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "results"
    args = ["--quick", "--out", str(out), "--data", str(skillkg_root), "--resimulate", "1"]
    result = runner.invoke(app, ["leaderboard", *args])
    assert result.exit_code == 0, result.output
    page = (out / "LEADERBOARD.md").read_text()
    assert "| make-drink knowledge | done |" in page
    assert "| SkillKG statistics | done |" in page
    assert "| link prediction | done |" in page
    assert "| environment speed | done |" in page
    assert "| skill transfer (physics) | done |" in page
    assert "| RL baselines | done |" in page
    assert "| extraction | done |" in page and "| alignment | done |" in page
    assert "Make_Coffee_a" in page and "100.00%" in page
    stages = {s["name"]: s for s in json.loads((out / "leaderboard.json").read_text())["stages"]}
    assert stages["make-drink knowledge"]["data"]["templates"] == 36
    assert stages["make-drink knowledge"]["data"]["oracle_sequence_accuracy"] == 1.0
    assert stages["SkillKG statistics"]["data"]["split"]["test_in_train"] == 304
    physics = json.loads((out / "skill_transfer" / "physics.json").read_text())
    assert set(physics["agents"]) == {"pattern", "transe", "ppo"}
    for name, entry in physics["agents"].items():  # figures recomputed from the episodes
        records = entry["records"]
        assert len(records) == 3  # the quick run: 3 test templates, 1 trial, 1 seed
        assert all(r["sim_time_s"] > 0 for r in records)  # each one ran in MuJoCo
        accuracy = sum(r["execution_success"] for r in records) / len(records)
        assert entry["execution_accuracy"]["mean"] == pytest.approx(accuracy), name
        assert stages["skill transfer (physics)"]["data"][name]["execution_accuracy"][
            "mean"
        ] == pytest.approx(accuracy)
    board = json.loads((out / "leaderboard.json").read_text())
    assert board["overlap"] is True and board["seconds"] < board["stage_seconds"]
    rl, transfer = stages["RL baselines"], stages["skill transfer (physics)"]
    assert transfer["started"] <= rl["started"] < transfer["started"] + transfer["seconds"]
    validation = stages["skill transfer (physics)"]["data"]["validation"]
    assert validation["problems"] == [] and len(validation["files"]) == 3
    assert validation["rejudged"] == 9  # every episode of the three agents judged again
    assert validation["resimulated"] == 3  # one per submission (--resimulate 1)
    assert "3 submission(s) valid (9 episodes re-judged, 3 re-simulated)" in page
    submissions = sorted((out / "submissions").glob("*.json"))
    assert len(submissions) >= 3
    for path in submissions:
        assert validate_file(path) == [], path
    validated = runner.invoke(app, ["validate", str(out / "submissions")])
    assert validated.exit_code == 0, validated.output
    for suffix in (".md", ".csv", ".png"):
        assert (out / "skill_transfer" / "physics").with_suffix(suffix).exists()
    assert (out / "leaderboard.csv").exists()
    for name in ("extraction", "alignment"):  # the knowledge-update stages' reports
        assert {p.suffix for p in (out / name).iterdir()} >= {".json", ".md", ".png"}
    assert stages["extraction"]["data"]["make_drink"]["rules"]["exact"] == 36
    assert "gold_f1" in stages["alignment"]["data"]["goals"]


def test_leaderboard_without_skillkg_skips_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("SKILLKG_DATA", raising=False)
    monkeypatch.setenv("SKILLKG_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "results"
    stages = "make-drink,skillkg,kb-query"
    result = runner.invoke(app, ["leaderboard", "--quick", "--out", str(out), "--stages", stages])
    assert result.exit_code == 0, result.output
    page = (out / "LEADERBOARD.md").read_text()
    assert "| SkillKG statistics | skipped | SkillKG data not found" in page
    assert "KB query speed (make-drink) | done" in page


def test_unknown_stage_is_refused(tmp_path: Path) -> None:
    result = runner.invoke(app, ["leaderboard", "--out", str(tmp_path), "--stages", "nope"])
    assert result.exit_code == 2
    text = " ".join(result.output.replace("│", " ").split())
    assert "unknown stage 'nope'; use make-drink" in text and "skill-transfer" in text


def _reference_state() -> dict[str, bytes]:
    return {str(p): p.read_bytes() for p in sorted(reference_results().rglob("*")) if p.is_file()}


def test_a_quick_or_partial_run_never_writes_the_reference(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("SKILLKG_RUNS", str(tmp_path / "runs"))
    before = _reference_state()
    result = runner.invoke(app, ["leaderboard", "--quick", "--stages", "make-drink"])
    assert result.exit_code == 0, result.output
    (run,) = (tmp_path / "runs").iterdir()  # a run directory of its own
    assert run.name.endswith("-leaderboard")
    assert "| make-drink knowledge | done |" in (run / "LEADERBOARD.md").read_text()
    refused = {
        "--quick --update-results": "only a full run updates the reference results",
        "--stages make-drink --update-results": "drop --stages",
        f"--quick --out {reference_results()}": "holds the committed reference results",
        f"--stages make-drink --out {reference_results() / 'rl'}": "--update-results",
        f"--update-results --out {tmp_path / 'elsewhere'}": "--update-results writes",
    }
    for args, message in refused.items():
        result = runner.invoke(app, ["leaderboard", *args.split()])
        assert result.exit_code == 2, (args, result.output)
        assert message in " ".join(result.output.replace("│", " ").split()), args
    assert _reference_state() == before  # not one byte of results/ changed


def test_only_a_full_run_asked_to_updates_the_reference(tmp_path: Path) -> None:
    assert resolve_out(None, True, False, ()) == reference_results()
    assert resolve_out(reference_results(), True, False, ()) == reference_results()
    assert resolve_out(tmp_path, False, False, ()) == tmp_path
    assert resolve_out(tmp_path, False, True, ("rl",)) == tmp_path


@pytest.mark.parametrize("overlap", [True, False])
def test_rl_trains_inside_the_skill_transfer_stage(
    overlap: bool, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With overlap, the RL stage runs once the other agents' episodes are started."""
    from benchmarks.leaderboard import board
    from benchmarks.leaderboard.stages import STAGES, Options, StageResult

    calls: list[str] = []

    def fake_rl(options: Options) -> StageResult:
        calls.append("rl")
        options.rl_models["ppo:0"] = "model.zip"
        return StageResult("RL baselines", "done", "trained")

    def fake_transfer(options: Options, train_rl=None) -> StageResult:
        calls.append("episodes of the other agents started")
        models = train_rl() if train_rl is not None else dict(options.rl_models)
        calls.append(f"RL agents chose with {sorted(models)}")
        return StageResult("skill transfer (physics)", "done", "ran")

    monkeypatch.setitem(STAGES, "rl", fake_rl)
    monkeypatch.setitem(STAGES, "skill-transfer", fake_transfer)
    monkeypatch.setattr(board, "stage_skill_transfer", fake_transfer)
    options = Options(
        out=tmp_path, data=None, quick=True, workers=1, stages=("rl", "skill-transfer"),
        overlap=overlap,
    )  # fmt: skip
    results = board.run_leaderboard(options)
    assert [r.name for r in results] == ["RL baselines", "skill transfer (physics)"]
    first = ["episodes of the other agents started", "rl"] if overlap else [
        "rl", "episodes of the other agents started"
    ]  # fmt: skip
    assert calls == [*first, "RL agents chose with ['ppo:0']"]
    payload = json.loads((tmp_path / "leaderboard.json").read_text())
    assert payload["overlap"] is overlap and payload["backend"]["backend"] == "pool"
    rl, transfer = results
    if overlap:  # the RL stage's span lies inside the skill-transfer stage's
        assert transfer.started <= rl.started
        assert rl.started + rl.seconds <= transfer.started + transfer.seconds + 0.1
