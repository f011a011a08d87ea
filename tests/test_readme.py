"""The README's examples run as written."""

from __future__ import annotations

import re

from tests.conftest import REPO_ROOT


def _python_blocks() -> list[str]:
    text = (REPO_ROOT / "README.md").read_text()
    return re.findall(r"```python\n(.*?)```", text, flags=re.DOTALL)


def test_quick_start_is_two_commands() -> None:
    text = (REPO_ROOT / "README.md").read_text()
    block = re.search(r"## Quick start\n\n```bash\n(.*?)```", text, flags=re.DOTALL)
    assert block is not None
    commands = [line.split("#")[0].strip() for line in block.group(1).splitlines()]
    assert [c for c in commands if c] == ["make leaderboard", "make test"]


def test_gym_make_example_runs() -> None:
    (example,) = [block for block in _python_blocks() if "gym.make" in block]
    namespace: dict[str, object] = {}
    exec(compile(example, "README.md", "exec"), namespace)
    assert namespace["terminated"] is True
    assert set(namespace["info"]) >= {"task", "sequence_correct", "execution_success"}


def test_knowledge_base_example_runs() -> None:
    (example,) = [block for block in _python_blocks() if "build_make_drink_kb" in block]
    namespace: dict[str, object] = {}
    exec(compile(example, "README.md", "exec"), namespace)
    kb = namespace["kb"]
    assert kb.instances("Make_Coffee_a.t")  # type: ignore[attr-defined]


def _readme() -> str:
    return (REPO_ROOT / "README.md").read_text()


def test_every_bench_command_is_documented_and_every_documented_one_exists() -> None:
    from benchmarks.bench_cli import bench_app

    commands = {c.name for c in bench_app.registered_commands}
    named = set(re.findall(r"skillkg bench ([a-z-]+)", _readme())) - {"NAME"}
    assert named == commands


def test_every_python_m_entry_point_in_the_readme_exists() -> None:
    import importlib.util

    modules = re.findall(r"python -m (benchmarks(?:\.\w+)+)", _readme().replace("\n", " "))
    assert modules  # the aliases are documented
    for module in modules:
        assert importlib.util.find_spec(module) is not None, module


def test_the_leaderboard_time_is_the_committed_run_s() -> None:
    import json

    stated = re.search(r"committed run took ([\d.]+) min wall on (\d+) cores", _readme())
    assert stated is not None
    run = json.loads((REPO_ROOT / "results" / "leaderboard.json").read_text())
    assert not run["quick"]
    assert float(stated.group(1)) == round(run["seconds"] / 60, 1)
    assert int(stated.group(2)) == run["machine"]["cpus"]


def test_every_env_argument_and_result_is_one_hop_away() -> None:
    from skillkg_env.options import ARGUMENTS, DEFAULTS

    text = _readme()
    for argument in ARGUMENTS:
        assert f"`{argument}`" in text, argument
    for argument in ("k_hops", "max_nodes", "max_edges"):  # with its default
        assert f"`{argument}` ({DEFAULTS[argument]}" in text, argument
    for entry in sorted((REPO_ROOT / "results").iterdir()):
        assert f"results/{entry.name}" in text, entry.name
    assert "CONTRIBUTING" not in text
