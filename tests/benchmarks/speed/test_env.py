from __future__ import annotations

import json
from pathlib import Path

from benchmarks import env_speed


def test_every_registered_id_is_timed(tmp_path: Path) -> None:
    out = tmp_path / "env_speed.json"
    assert env_speed.main(["--episodes", "20", "--no-physics", "--out", str(out)]) == 0
    report = json.loads(out.read_text())
    assert set(report["symbolic"]) == set(env_speed.registered_ids())
    assert {"SkillKG/AllTasks-v0", "SkillKG/MakeDrinkPrimitives-v0"} <= set(report["symbolic"])
    for row in report["symbolic"].values():
        assert row["episodes"] >= 1 and row["steps"] >= row["episodes"]
        assert row["episodes_per_s"] > 0


def test_bad_arguments() -> None:
    assert env_speed.main(["--episodes", "0"]) == 2


def test_a_physics_episode_is_timed_through_gym_make() -> None:
    row = env_speed.time_physics_episode("SkillKG/Stir-v0")
    assert row["task"] == "Stir_Coffee_e"
    assert row["execution_success"] is True, row["failure_reason"]
    assert row["sim_time_s"] > 1.0 and row["wall_time_s"] > 0
