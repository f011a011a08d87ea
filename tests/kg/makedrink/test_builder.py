from __future__ import annotations

import re
from collections import Counter

import pytest

from kg.errors import StoreError
from kg.makedrink import build_make_drink_kb, ground_truth, make_drink_graph
from kg.schema import KnowledgeType, Layer, default_knowledge_type
from kg.store import Entity, MemoryStore, Triple
from kg.store.base import signatures


@pytest.fixture(scope="module")
def kb(catalogue):
    return build_make_drink_kb(catalogue)


def _counts(kb) -> Counter:
    return Counter((e.layer.value, e.ktype.value) for e in kb.entities())


def test_deterministic(catalogue, kb) -> None:
    again = build_make_drink_kb(catalogue)
    assert again.entities() == kb.entities()
    assert again.triples() == kb.triples()
    assert make_drink_graph(catalogue) == make_drink_graph(catalogue)


def test_counts(kb) -> None:
    stats = kb.stats()
    assert (stats.entities, stats.triples) == (175, 581)
    assert _counts(kb) == {
        ("object", "ontology"): 58,  # 10 affordances, 4+5+7+7 concepts, 5 objects, 20 beverages
        ("agent", "ontology"): 4,
        ("scene", "ontology"): 6,
        ("action", "ontology"): 7,
        ("skill", "ontology"): 7,
        ("task", "ontology"): 3,
        ("task", "template"): 45,  # 9 priors + 9 sub-tasks + 27 test task nodes
        ("action", "template"): 45,  # the priors' actions
    }
    assert stats.by_ktype["instance"] == 0


def test_ontology(kb) -> None:
    assert kb.neighbours("coffee_c.o", "category") == ["coffee.o"]
    assert kb.neighbours("coffee_c.o", "packaging") == ["tea_bag.o"]
    assert kb.neighbours("coffee_c.o", "form") == ["powder.o"]
    assert kb.neighbours("coffee.o", "typeof") == ["beverage.o"]
    assert kb.neighbours("tea_bag.o", "affords") == ["dippable.o", "droppable.o", "graspable.o"]
    assert kb.neighbours("ur5.i", "typeof") == ["robot.i"]
    assert kb.neighbours("production_area.l", "on") == ["platform.l"]
    assert kb.neighbours("platform.l", "in") == ["kitchen.l"]
    assert kb.neighbours("cup.o", "on") == ["production_area.l"]
    props = kb.get_entity("coffee_a.o").properties
    assert props["size"] == [0.075, 0.075, 0.11] and props["mass"] == 0.35
    assert kb.get_entity("ur5.i").properties == {
        "label": "UR5 arm", "reach": 0.85, "payload": 5.0, "dof": 6,
    }  # fmt: skip
    assert kb.get_entity("powder.o").properties["particle_radius"] == 0.003
    pour = kb.get_entity("pour.a").properties
    assert pour["complements"] == ["into"] and "affords(?object, pourable)" in pour["pre"]
    assert kb.get_entity("place.a").properties["pre_in"] == [
        "affords(?object, droppable)", "affords(?complement, receptacle)",
    ]  # fmt: skip
    assert kb.neighbours("Scoop_Into_Cup.s", "contain") == [
        "pick.a",
        "place.a",
        "pour.a",
        "scoop.a",
    ]
    assert kb.get_entity("Pour_Drink.t").ktype is KnowledgeType.ONTOLOGY


def test_prior_templates(catalogue, kb) -> None:
    assert kb.neighbours("Pour_Coffee_a.t", "instanceof") == ["Pour_Drink.t", "Scoop_Into_Cup.s"]
    assert kb.neighbours("Pour_Coffee_a.t", "object") == ["coffee_a.o"]
    for prior in catalogue.priors():
        assert signatures(kb.action_sequence(prior.name)) == signatures(
            ground_truth(catalogue, prior)
        )
        assert [s.name for s in kb.action_sequence(prior.name)] == [
            s.name for s in ground_truth(catalogue, prior)
        ]
    step = kb.action_sequence("Pour_Soda_a.t")[1]
    assert kb.neighbours(step.name, "instanceof") == ["pour.a"]
    assert kb.get_entity(step.name).ktype is KnowledgeType.TEMPLATE
    assert len(kb.action_sequence("Make_Coffee_a.t")) == 10
    assert len(kb.action_sequence("Pour_Soda_a.t")) == 3


def test_make_subtasks(kb) -> None:
    parts = [n for n in kb.neighbours("Make_Coffee_a.t", "contain") if n.endswith(".t")]
    assert parts == [
        "Make_Coffee_a__Pour_Coffee_a.t",
        "Make_Coffee_a__Pour_Water_Coffee_a.t",
        "Make_Coffee_a__Stir_Coffee_a.t",
    ]
    assert kb.neighbours("Make_Coffee_a.t", "instanceof") == ["Make_Drink.t"]
    assert kb.neighbours("Make_Coffee_a__Pour_Water_Coffee_a.t", "instanceof") == ["Pour_Water.s"]
    water = kb.action_sequence("Make_Coffee_a__Pour_Water_Coffee_a.t")
    assert [s.describe() for s in water] == [
        "pick(ur5.i, kettle.o, from material_area_2.l)",
        "pour(ur5.i, kettle.o, into cup.o)",
        "place(ur5.i, kettle.o, on material_area_2.l)",
    ]
    full = kb.action_sequence("Make_Coffee_a.t")
    assert [s.name for s in water] == [s.name for s in full[4:7]]
    # sub-tasks are not templates of the task type: Pour_Drink keeps its 12 templates
    assert len(kb.templates("Pour_Drink.t")) == 12


def test_test_tasks_have_no_actions(catalogue, kb) -> None:
    for test in catalogue.tests():
        assert kb.has_entity(test.name)
        assert kb.get_entity(test.name).properties["role"] == "test"
        out = kb.out_edges(test.name)
        assert out == sorted(
            [("instanceof", f"{test.task_type}.t"), *[("object", f"{b}.o") for b in test.beverages]]
        )
    assert kb.get_entity("Pour_Coffee_e.t").properties["goal"] == [
        "contains(cup.o, coffee_e.o)",
        "hand_empty",
    ]


def test_include_tests_modes(catalogue) -> None:
    none = build_make_drink_kb(catalogue, include_tests="none")
    assert not none.has_entity("Pour_Coffee_e.t") and none.has_entity("Pour_Coffee_a.t")
    full = build_make_drink_kb(catalogue, include_tests="full")
    for test in catalogue.tests():
        assert signatures(full.action_sequence(test.name)) == signatures(
            ground_truth(catalogue, test)
        )
    assert (
        _counts(full)[("task", "template")] == 36 + 12 * 3
    )  # templates + sub-tasks of the 12 Make templates
    with pytest.raises(ValueError, match="include_tests='some'; use one of"):
        build_make_drink_kb(catalogue, include_tests="some")


def test_layers_agree_with_skillkg_inference(kb) -> None:
    """Names SkillKG would infer (objects, agents, scenes, actions) get the same layer/ktype."""
    for entity in kb.entities():
        if entity.layer is not Layer.TASK:
            assert entity.ktype is default_knowledge_type(entity.name), entity.name


def _fake_skillkg() -> MemoryStore:
    store = MemoryStore()
    names = ["cup.o", "water.o", "coffee.o", "tea.o", "milk.o", "kettle.o", "human.i",
             "robot.i", "kitchen.l", "pour.a", "pour_Ab12Cd.a", "Pour_Boiling_Water.t"]  # fmt: skip
    store.add(
        [Entity.from_name(n, description=f"SkillKG {n}") for n in names],
        [
            Triple("pour_Ab12Cd.a", "instanceof", "pour.a"),
            Triple("pour_Ab12Cd.a", "object", "water.o"),
            Triple("pour_Ab12Cd.a", "into", "cup.o"),
            Triple("Pour_Boiling_Water.t", "contain", "pour_Ab12Cd.a"),
            Triple("Pour_Boiling_Water.t", "start", "pour_Ab12Cd.a"),
            Triple("Pour_Boiling_Water.t", "end", "pour_Ab12Cd.a"),
        ],
    )
    return store


def test_fusion_with_skillkg(catalogue, kb) -> None:
    store = _fake_skillkg()
    before = store.stats()
    fused = build_make_drink_kb(catalogue, fuse_skillkg=store)
    assert fused is store
    stats = fused.stats()
    shared = 11  # all fake names but the hashed action and the task merge
    assert stats.entities == before.entities + kb.stats().entities - (shared - 1)
    assert stats.triples == before.triples + kb.stats().triples
    assert fused.get_entity("cup.o").description == "SkillKG cup.o"  # kept
    assert fused.get_entity("cup.o").properties["capacity"] == 0.0003  # added
    assert fused.get_entity("pour.a").properties["complements"] == ["into"]
    # SkillKG's task and ours now meet at the cup
    assert fused.shortest_path_length("Pour_Boiling_Water.t", "Pour_Soda_a.t") == 4


def test_fusion_refuses_conflicting_types(catalogue) -> None:
    store = MemoryStore()
    store.add([Entity.from_name("Pour_Drink.t")])  # SkillKG-style: tasks are templates
    with pytest.raises(StoreError, match=re.escape("cannot fuse: 'Pour_Drink.t' is task/template")):
        build_make_drink_kb(catalogue, fuse_skillkg=store)
    assert store.stats().entities == 1  # nothing written
    with pytest.raises(ValueError, match="not both"):
        build_make_drink_kb(catalogue, kb=MemoryStore(), fuse_skillkg=store)


def test_into_given_store(catalogue) -> None:
    store = MemoryStore()
    assert build_make_drink_kb(catalogue, kb=store) is store
    assert store.stats().entities == 175


@pytest.mark.skillkg_data
def test_fusion_with_published_skillkg(catalogue, skillkg_root) -> None:
    from kg.datasets.skillkg import load_skillkg

    store = load_skillkg(skillkg_root / "SkillKG-meta").to_knowledge_base()
    before = store.stats()
    ours = make_drink_graph(catalogue)[0]
    shared = [e.name for e in ours if store.has_entity(e.name)]
    assert {"cup.o", "kettle.o", "water.o", "pour.a", "kitchen.l", "robot.i"} <= set(shared)
    build_make_drink_kb(catalogue, fuse_skillkg=store)
    assert store.stats().entities == before.entities + len(ours) - len(shared)
    assert store.shortest_path("Pour_Canned_Cola.t", "Pour_Soda_a.t") is not None
