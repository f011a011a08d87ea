"""Generated ground truths succeed in physics: the scripted oracle on novel catalogues.

Each test template's ground truth (:func:`kg.makedrink.ground_truth`, from the full attributes)
runs in the MuJoCo simulation through the stable entry ``make_executor("physics", ...)`` and
must reach its goal. The default run executes a few templates of a freshly generated
catalogue (one seed); the slow run executes every test template of the committed
``recombined`` and ``distractors`` catalogues (``text-only`` and ``partial`` catalogues of a seed
hold the same beverages, sizes, masses and ground truths as ``recombined``: see
``test_novel.py`` and ``test_novel_committed.py``).

Measure: ``pytest -m slow tests/kg/makedrink/test_novel_physics.py -s`` prints one line per
catalogue.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from kg.makedrink import Catalogue, ground_truth, load_catalogue
from kg.makedrink.novel import committed_catalogues, generate_novel

os.environ.setdefault("MUJOCO_GL", "egl")


def _execute(catalogue: Catalogue, templates: list[str], seed: int = 0) -> dict[str, str | None]:
    """Each template's failure reason (``None``: success) when its ground truth runs."""
    from skillkg_env.execution import ExecutorContext, make_executor

    executor = make_executor("physics", ExecutorContext(catalogue, None))
    try:
        outcomes = {}
        for name in templates:
            result = executor.execute(
                catalogue.template(name).name, ground_truth(catalogue, name), seed=seed
            )
            outcomes[name] = None if result.success else result.failure_reason
        return outcomes
    finally:
        executor.close()


def test_a_few_generated_templates_succeed_in_physics() -> None:
    cat = generate_novel(0, 10, "recombined").catalogue
    # one test of each task type, on three different packagings
    chosen: list[str] = []
    packagings: set[str] = set()
    for task_type in cat.task_types:
        for name in (t.key for t in cat.tests()):
            bev = cat.beverages[cat.templates[name].beverages[0]]
            if cat.templates[name].task_type == task_type and bev.packaging not in packagings:
                chosen.append(name)
                packagings.add(bev.packaging)
                break
    assert len(chosen) == 3
    assert _execute(cat, chosen) == dict.fromkeys(chosen)


SLOW_FILES = [
    p for p in committed_catalogues() if p.stem.split("-")[0] in ("recombined", "distractors")
]


@pytest.mark.slow
@pytest.mark.timeout(3600)  # s, ~26 executions of 3-15 s CPU each, slower on a busy machine
@pytest.mark.parametrize("path", SLOW_FILES, ids=[p.stem for p in SLOW_FILES])
def test_every_committed_ground_truth_succeeds_in_physics(path: Path) -> None:
    cat = load_catalogue(path)
    tests = [t.key for t in cat.tests()]
    begin = time.perf_counter()
    outcomes = _execute(cat, tests)
    failed = {name: why for name, why in outcomes.items() if why is not None}
    print(
        f"\n{path.name}: {len(tests) - len(failed)}/{len(tests)} ground truths succeed in physics "
        f"(seed 0, {time.perf_counter() - begin:.0f} s); failed: {failed or 'none'}"
    )
    assert not failed
