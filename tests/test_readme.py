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
