"""No goal check reads a name: renaming the category, form, packaging and template changes nothing.

The catalogue is rewritten with every key of the soda category, the sparkling-liquid form, the
can packaging and the soda beverages and templates renamed (their physical fields kept); the
same sequence on the same seed must then give the same physics and the same verdict, check by
check. Only the declared rule's input (the form's ``carbonated`` field) is a catalogue field.
"""

from __future__ import annotations

from kg.makedrink import default_path, load_catalogue
from kg.makedrink.oracle import ground_truth
from skillkg_env.execution import ExecutorContext
from skillkg_env.sim.executor import PhysicsExecutor
from skillkg_env.sim.world import NOMINAL

RENAMES = (
    ("_Soda_", "_Qux_"),  # template names (Stir_Soda_c, ...)
    ("soda", "qux"),  # the category and the beverage keys
    ("sparkling_liquid", "form_q"),  # the form
    ('"can"', '"pack_q"'),  # the packaging, where named
    ("packagings.can]", "packagings.pack_q]"),
    ("packagings.can.", "packagings.pack_q."),
)


def renamed_text() -> str:
    text = default_path().read_text(encoding="utf-8")
    for pattern, new in RENAMES:
        text = text.replace(pattern, new)
    return text


def outcome(catalogue, task: str):
    executor = PhysicsExecutor(ExecutorContext(catalogue, None), randomization=NOMINAL)
    try:
        template = catalogue.template(task)
        result = executor.execute(template.name, ground_truth(catalogue, template), seed=0)
        return result, executor.last_goal
    finally:
        executor.close()


def test_renaming_category_form_packaging_and_template_changes_nothing(tmp_path) -> None:
    path = tmp_path / "make_drink.toml"
    path.write_text(renamed_text(), encoding="utf-8")
    renamed = load_catalogue(path)
    assert "qux_c" in renamed.beverages and "pack_q" in renamed.packagings
    assert "form_q" in renamed.forms and "Stir_Qux_c" in renamed.templates
    before, goal_before = outcome(load_catalogue(), "Stir_Soda_c")
    after, goal_after = outcome(renamed, "Stir_Qux_c")
    assert before.success == after.success
    assert before.sim_time_s == after.sim_time_s
    assert [(c.name, c.kind, c.passed) for c in before.checks] == [
        (c.name, c.kind, c.passed) for c in after.checks
    ]
    strip = {"particles", "unmet", "lifted"}
    assert {k: v for k, v in goal_before.measures.items() if k not in strip} == {
        k: v for k, v in goal_after.measures.items() if k not in strip
    }
