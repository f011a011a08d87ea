"""How-to text -> template in SkillKG's form -> one all-or-nothing write, in the make-drink KB."""

from __future__ import annotations

import re

import pytest

from kg.makedrink import build_make_drink_kb, ground_truth, load_catalogue
from kg.schema import parse_name
from kg.store.base import signatures
from kg.update import UpdateError, UpdateRejectedError, provenance_of
from kg.update.corpus import kb_for
from kg.update.howto import parse_markdown
from kg.update.template import action_identifiers, extract_template, update_from_howto

pytestmark = pytest.mark.usefixtures("wordnet")

TEA = """---
task: Make_Tea_a
---
# How to Make a Cup of Black Tea

1. Grab the black tea bag and drop it into the cup.
2. Pick up the kettle, pour the hot water over the tea bag and put the kettle back.
3. Lift the tea bag out of the cup.
4. Dunk it up and down in the water a few times.
5. Leave the used tea bag on the stirring area.
"""


def _snapshot(kb):
    return [(e.name, dict(e.properties)) for e in kb.entities()], kb.triples()


def test_template_in_skillkg_form_written_once_with_provenance():
    kb = kb_for(load_catalogue(), "Make_Tea_a")
    extraction, result = update_from_howto(kb, parse_markdown(TEA, "tea.md"), seed=3)
    truth = ground_truth(load_catalogue(), "Make_Tea_a")
    steps = kb.action_sequence("Make_Tea_a.t")
    assert signatures(steps) == signatures(truth)
    assert len(steps) == 8 and result.created == tuple(sorted(extraction.names))
    for step in steps:
        assert re.fullmatch(r"[a-z]+_[A-Za-z0-9]{6}\.a", step.name)
        assert kb.neighbours(step.name, "instanceof") == [parse_name(step.name).concept]
    assert kb.neighbours("Make_Tea_a.t", "start") == [steps[0].name]
    assert kb.neighbours("Make_Tea_a.t", "end") == [steps[-1].name]
    assert set(kb.neighbours("Make_Tea_a.t", "contain")) >= {s.name for s in steps}
    record = provenance_of(kb, steps[3].name)[0]
    assert record.provenance.source == "howto:tea.md" and record.provenance.extractor == "rules"
    assert record.provenance.locator == "step 2"
    assert "pour the hot water" in record.provenance.evidence


def test_seeded_suffixes():
    assert action_identifiers("A.t", 4, 0) == action_identifiers("A.t", 4, 0)
    assert action_identifiers("A.t", 4, 0) != action_identifiers("A.t", 4, 1)
    assert action_identifiers("A.t", 4, 0) != action_identifiers("B.t", 4, 0)
    first = action_identifiers("A.t", 1, 0)[0]
    assert first not in action_identifiers("A.t", 3, 0, taken=[first])


def test_a_new_task_from_the_title_and_its_focus():
    kb = build_make_drink_kb()
    text = (
        "# How to Pour Ginger Ale\n1. Take the bottle.\n2. Pour it into the cup.\n3. Put it back."
    )
    extraction = extract_template(kb, parse_markdown(text))
    assert extraction.task == "Pour_Ginger_Ale.t"
    assert [f.describe() for f in extraction.frames] == [
        "pick(ur5.i, soda_e.o, from material_area_1.l)",
        "pour(ur5.i, soda_e.o, into cup.o)",
        "place(ur5.i, soda_e.o, on material_area_1.l)",
    ]


def test_a_step_nobody_understands_is_rejected_with_its_reason_and_nothing_written():
    kb = build_make_drink_kb()
    before = _snapshot(kb)
    text = "# How to Pour Cola\n1. Pick up the can of cola.\n2. Enjoy the moment.\n3. Quickly."
    howto = parse_markdown(text, "cola.md")
    extraction = extract_template(kb, howto)
    assert [(r.code, r.provenance.locator) for r in extraction.rejections] == [
        ("unknown_action", "step 2"),
        ("not_understood", "step 3"),
    ]
    assert "'enjoy'" in extraction.rejections[0].reason
    with pytest.raises(UpdateRejectedError, match="2 candidate"):
        update_from_howto(kb, howto)
    assert _snapshot(kb) == before
    extraction, result = update_from_howto(kb, howto, partial=True)
    assert len(result.rejected) == 2 and len(kb.action_sequence("Pour_Cola.t")) == 1


def test_unknown_objects_are_rejected_unless_allowed():
    kb = build_make_drink_kb()
    before = _snapshot(kb)
    howto = parse_markdown("# How to Fill a Teapot\n1. Pour the water into the teapot.")
    with pytest.raises(UpdateRejectedError, match=r"teapot\.o"):
        update_from_howto(kb, howto)
    assert _snapshot(kb) == before
    _, result = update_from_howto(kb, howto, create=None)
    assert "teapot.o" in result.created


def test_an_existing_template_is_not_overwritten():
    kb = build_make_drink_kb()
    howto = parse_markdown("---\ntask: Pour_Soda_a\n---\n# Pour\n1. Pick up the can of cola.")
    with pytest.raises(UpdateError, match="already has an action sequence"):
        update_from_howto(kb, howto)
    with pytest.raises(UpdateError, match="no step could be read"):
        update_from_howto(kb, parse_markdown("# Nothing\n1. Quickly.\n2. Now."))


def test_same_seed_same_template():
    names = []
    for _ in range(2):
        kb = kb_for(load_catalogue(), "Make_Tea_a")
        names.append(update_from_howto(kb, parse_markdown(TEA, "tea.md"), seed=7)[0].names)
    assert names[0] == names[1]
