"""The same workload through the process pool and through Ray gives the same files.

Everything that describes the run rather than the figures (the machine, the backend, wall and
CPU times) lives in the report's ``RUN_KEYS`` and in the Markdown's last line (``Run: ...``);
every other byte of the JSON, the Markdown, the CSV and the plot must agree.
"""

from __future__ import annotations

import json
from pathlib import Path

from benchmarks.common.backends import open_backend
from benchmarks.common.report import write_json
from benchmarks.skill_transfer import oracle_execution, physics
from benchmarks.skill_transfer.physics import PhysicsConfig, run_physics
from benchmarks.skill_transfer.report import write_report


def _comparable(paths: list[Path], run_keys: tuple[str, ...]) -> dict[str, bytes]:
    """Each file's bytes; the JSON without the run keys, the Markdown without its run line."""
    out = {}
    for path in paths:
        if path.suffix == ".json":
            report = json.loads(path.read_text())
            assert set(run_keys) <= set(report)
            kept = {k: v for k, v in report.items() if k not in run_keys}
            out[path.name] = write_json(kept, path.with_name("kept.json")).read_bytes()
        elif path.suffix == ".md":
            lines = path.read_text().splitlines()
            assert lines[-1].startswith("Run: ")
            out[path.name] = "\n".join(lines[:-1]).encode()
        else:
            out[path.name] = path.read_bytes()
    return out


def test_physics_skill_transfer_on_ray_matches_the_pool(
    physics_report: dict, ray_session, tmp_path: Path
) -> None:
    config = PhysicsConfig(
        agents=("pattern",), seeds=1, trials=2, workers=2, tasks=("Stir_Milk_d",)
    )
    with open_backend("ray", workers=2) as backend:
        on_ray = run_physics(config, progress=lambda _: None, backend=backend)
    assert physics_report["timing"]["backend"] == "pool"
    assert on_ray["timing"]["backend"] == "ray" and on_ray["timing"]["cpus"] == 2
    pool_files = write_report(physics_report, tmp_path / "pool" / "physics.json")
    ray_files = write_report(on_ray, tmp_path / "ray" / "physics.json")
    assert [p.name for p in pool_files] == ["physics.json", "physics.md", "physics.csv",
                                             "physics.png"]  # fmt: skip
    assert _comparable(pool_files, physics.RUN_KEYS) == _comparable(ray_files, physics.RUN_KEYS)
    for entry in (on_ray["agents"]["pattern"], on_ray["oracle"]):
        assert all("wall_time_s" not in r for r in entry["records"])  # run-dependent: timing


def test_oracle_benchmark_on_ray_matches_the_pool(ray_session, tmp_path: Path) -> None:
    args = (2, 0, ["Stir_Milk_a"], 2)
    with open_backend("pool", workers=2) as pool:
        on_pool = oracle_execution.run_benchmark(*args, backend=pool)
    with open_backend("ray", workers=2) as backend:
        on_ray = oracle_execution.run_benchmark(*args, backend=backend)
    assert [(r["template"], r["seed"]) for r in on_ray["rows"]] == [
        ("Stir_Milk_a", 0), ("Stir_Milk_a", 1)
    ]  # fmt: skip
    files = {}
    for name, report in (("pool", on_pool), ("ray", on_ray)):
        out = tmp_path / name / "oracle.json"
        files[name] = [write_json(report, out), out.with_suffix(".md")]
        files[name][1].write_text(oracle_execution.format_report(report) + "\n")
    run_keys = oracle_execution.RUN_KEYS
    assert _comparable(files["pool"], run_keys) == _comparable(files["ray"], run_keys)
    assert len(on_ray["timing"]["per_row"]) == 2 and on_ray["timing"]["backend"] == "ray"
