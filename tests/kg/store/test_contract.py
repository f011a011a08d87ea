"""The store contract: every backend must give these answers."""

from __future__ import annotations

import pytest

from kg.errors import EntityExistsError, SchemaError, StoreError, UnknownEntityError
from kg.schema import MAX_NAME_LENGTH, KnowledgeType, Layer
from kg.store import Entity, KnowledgeBase, Triple

E = Entity.from_name

ENTITIES = [
    E("ur5.i"),
    E("robot.i"),
    E("cup.o", properties={"height_m": 0.09, "colour": "white"}),
    E("coffee_a.o", description="instant coffee granules in a jar"),
    E("coffee.o"),
    E("spoon.o"),
    E("production_area.l"),
    E("Make_Drink.t", KnowledgeType.ONTOLOGY),
    E("Make_Coffee_a.t"),
    E("Make_Tea_b.t"),
    E("pick.a"),
    E("scoop.a"),
    E("pour.a"),
    E("pick_AAAAA1.a"),
    E("scoop_AAAAA2.a"),
    E("pour_AAAAA3.a"),
]
TRIPLES = [
    Triple("ur5.i", "typeof", "robot.i"),
    Triple("coffee_a.o", "category", "coffee.o"),
    Triple("cup.o", "on", "production_area.l"),
    Triple("Make_Coffee_a.t", "instanceof", "Make_Drink.t"),
    Triple("Make_Tea_b.t", "instanceof", "Make_Drink.t"),
    Triple("Make_Coffee_a.t", "object", "coffee_a.o"),
    Triple("Make_Coffee_a.t", "start", "pick_AAAAA1.a"),
    Triple("Make_Coffee_a.t", "end", "pour_AAAAA3.a"),
    *(
        Triple("Make_Coffee_a.t", "contain", a)
        for a in ("pick_AAAAA1.a", "scoop_AAAAA2.a", "pour_AAAAA3.a")
    ),
    Triple("pick_AAAAA1.a", "next", "scoop_AAAAA2.a"),
    Triple("scoop_AAAAA2.a", "next", "pour_AAAAA3.a"),
    Triple("pick_AAAAA1.a", "instanceof", "pick.a"),
    Triple("scoop_AAAAA2.a", "instanceof", "scoop.a"),
    Triple("pour_AAAAA3.a", "instanceof", "pour.a"),
    *(Triple(a, "subject", "ur5.i") for a in ("pick_AAAAA1.a", "scoop_AAAAA2.a", "pour_AAAAA3.a")),
    Triple("pick_AAAAA1.a", "object", "spoon.o"),
    Triple("pick_AAAAA1.a", "from", "production_area.l"),
    Triple("scoop_AAAAA2.a", "object", "coffee_a.o"),
    Triple("scoop_AAAAA2.a", "with", "spoon.o"),
    Triple("pour_AAAAA3.a", "object", "spoon.o"),
    Triple("pour_AAAAA3.a", "into", "cup.o"),
]


@pytest.fixture
def kb(empty_kb: KnowledgeBase) -> KnowledgeBase:
    empty_kb.add(ENTITIES, TRIPLES)
    return empty_kb


def test_entities_round_trip(kb: KnowledgeBase) -> None:
    cup = kb.get_entity("cup.o")
    assert cup.layer is Layer.OBJECT and cup.ktype is KnowledgeType.ONTOLOGY
    assert cup.properties == {"height_m": 0.09, "colour": "white"}
    assert kb.get_entity("coffee_a.o").description == "instant coffee granules in a jar"
    assert kb.get_entity("pick_AAAAA1.a").ktype is KnowledgeType.TEMPLATE
    assert [e.name for e in kb.entities(Layer.AGENT)] == ["robot.i", "ur5.i"]
    assert len(kb.entities(ktype=KnowledgeType.TEMPLATE)) == 5
    assert kb.has_entity("cup.o") and not kb.has_entity("mug.o")
    with pytest.raises(UnknownEntityError, match=r"mug\.o"):
        kb.get_entity("mug.o")


def test_stats_and_set_semantics(kb: KnowledgeBase) -> None:
    kb.add(triples=TRIPLES[:3])  # already present: ignored
    stats = kb.stats()
    assert stats.entities == len(ENTITIES) and stats.triples == len(TRIPLES)
    assert stats.by_layer["action"] == 6 and stats.by_layer["skill"] == 0
    assert stats.by_relation["subject"] == 3
    assert sum(stats.by_ktype.values()) == len(ENTITIES)


def test_update_merges_properties(kb: KnowledgeBase) -> None:
    kb.add([E("cup.o", properties={"mass_kg": 0.25})])
    assert kb.get_entity("cup.o").properties == {
        "height_m": 0.09,
        "colour": "white",
        "mass_kg": 0.25,
    }
    assert kb.get_entity("cup.o").description == ""


def test_neighbours(kb: KnowledgeBase) -> None:
    assert kb.neighbours("pour_AAAAA3.a") == ["cup.o", "pour.a", "spoon.o", "ur5.i"]
    assert kb.neighbours("pour_AAAAA3.a", "into") == ["cup.o"]
    assert kb.neighbours("spoon.o", direction="in") == [
        "pick_AAAAA1.a",
        "pour_AAAAA3.a",
        "scoop_AAAAA2.a",
    ]
    assert kb.neighbours("spoon.o", "with", direction="in") == ["scoop_AAAAA2.a"]
    assert kb.neighbours("scoop_AAAAA2.a", "next", "both") == ["pick_AAAAA1.a", "pour_AAAAA3.a"]
    assert kb.neighbours("robot.i") == []
    with pytest.raises(StoreError, match="direction"):
        kb.neighbours("cup.o", direction="sideways")  # type: ignore[arg-type]
    with pytest.raises(SchemaError, match="unknown relation 'holds'"):
        kb.neighbours("cup.o", "holds")
    with pytest.raises(UnknownEntityError):
        kb.neighbours("mug.o")


def test_k_hop(kb: KnowledgeBase) -> None:
    zero = kb.k_hop("coffee_a.o", 0)
    assert zero.nodes == ("coffee_a.o",) and zero.triples == ()
    one = kb.k_hop("coffee_a.o", 1)
    assert one.nodes == ("coffee_a.o", "Make_Coffee_a.t", "coffee.o", "scoop_AAAAA2.a")
    assert Triple("coffee_a.o", "category", "coffee.o") in one.triples
    assert all(t.head in one.hops and t.tail in one.hops for t in one.triples)
    out = kb.k_hop("coffee_a.o", 3, direction="out")
    assert set(out.nodes) == {"coffee_a.o", "coffee.o"}
    two = kb.k_hop("coffee_a.o", 2)
    assert two.hops["spoon.o"] == 2 and two.hops["Make_Drink.t"] == 2
    with pytest.raises(StoreError):
        kb.k_hop("coffee_a.o", -1)


def test_shortest_path(kb: KnowledgeBase) -> None:
    assert kb.shortest_path("cup.o", "cup.o") == ["cup.o"]
    assert kb.shortest_path_length("Make_Coffee_a.t", "Make_Tea_b.t") == 2
    assert kb.shortest_path("Make_Coffee_a.t", "Make_Tea_b.t") == [
        "Make_Coffee_a.t",
        "Make_Drink.t",
        "Make_Tea_b.t",
    ]
    # Two shortest paths of length 2 from spoon.o to ur5.i: the smaller names win.
    assert kb.shortest_path("spoon.o", "ur5.i") == ["spoon.o", "pick_AAAAA1.a", "ur5.i"]
    assert kb.shortest_path_length("cup.o", "robot.i", directed=True) is None
    assert kb.shortest_path_length("ur5.i", "robot.i", directed=True) == 1
    assert kb.shortest_path_length("robot.i", "ur5.i", directed=True) is None
    assert kb.shortest_path_length("coffee.o", "cup.o") == 4


def test_follow(kb: KnowledgeBase) -> None:
    assert kb.follow("Make_Coffee_a.t", ["start", "next", "object"]) == ["coffee_a.o"]
    assert kb.follow("Make_Coffee_a.t", ["contain", "subject"]) == ["ur5.i"]
    assert kb.follow("Make_Coffee_a.t", ["start", "typeof"]) == []
    assert kb.follow("cup.o", []) == ["cup.o"]
    with pytest.raises(SchemaError, match="unknown relation 'holds'"):
        kb.follow("cup.o", ["typeof", "holds"])  # checked even where the path ends early


def test_templates_and_action_sequence(kb: KnowledgeBase) -> None:
    assert kb.templates("Make_Drink.t") == ["Make_Coffee_a.t", "Make_Tea_b.t"]
    assert kb.templates("Make_Coffee_a.t") == ["Make_Coffee_a.t"]
    with pytest.raises(StoreError, match="not a task or skill"):
        kb.templates("cup.o")
    steps = kb.action_sequence("Make_Coffee_a.t")
    assert [s.name for s in steps] == ["pick_AAAAA1.a", "scoop_AAAAA2.a", "pour_AAAAA3.a"]
    assert steps[1].concept == "scoop.a"
    assert steps[1].subject == "ur5.i" and steps[1].object == "coffee_a.o"
    assert steps[1].complements == (("with", "spoon.o"),)
    assert steps[2].describe() == "pour(ur5.i, spoon.o, into cup.o)"
    with pytest.raises(StoreError, match="no 'start' action"):
        kb.action_sequence("Make_Tea_b.t")


def test_instances(kb: KnowledgeBase) -> None:
    assert kb.instances("Make_Coffee_a.t") == []
    first = kb.add_instance(
        "Make_Coffee_a.t",
        {"seed": 3, "cup_xy_m": [0.4, 0.1]},
        {"success": True},
        timestamp="2026-12-14T10:00:00+00:00",
    )
    second = kb.add_instance(
        "Make_Coffee_a.t",
        {"seed": 4},
        {"success": False, "failure_reason": "spilled"},
        timestamp="2026-12-14T09:00:00+00:00",
    )
    assert first.name != second.name
    records = kb.instances("Make_Coffee_a.t")
    assert [r.name for r in records] == [second.name, first.name]  # oldest first
    assert records[1].parameters == {"seed": 3, "cup_xy_m": [0.4, 0.1]}
    assert records[0].outcome == {"success": False, "failure_reason": "spilled"}
    assert kb.get_entity(first.name).ktype is KnowledgeType.INSTANCE
    steps = kb.action_sequence(first.name)
    template_steps = kb.action_sequence("Make_Coffee_a.t")
    assert [s.signature for s in steps] == [s.signature for s in template_steps]
    executed = [kb.neighbours(a, "executes") for a in first.actions]
    assert executed == [[s.name] for s in template_steps]
    # Instances are not templates of the task.
    assert kb.templates("Make_Drink.t") == ["Make_Coffee_a.t", "Make_Tea_b.t"]


def test_instance_errors(kb: KnowledgeBase) -> None:
    before = kb.stats()
    with pytest.raises(StoreError, match="not a template"):
        kb.add_instance("cup.o", {}, {"success": True})
    with pytest.raises(StoreError, match=r"property 'param\.pose'"):
        kb.add_instance("Make_Coffee_a.t", {"pose": {"x": 1}}, {"success": True})
    with pytest.raises(UnknownEntityError):
        kb.add_instance("Make_Milk_z.t", {}, {})
    assert kb.stats() == before


def test_failed_write_leaves_store_unchanged(kb: KnowledgeBase) -> None:
    before = (kb.stats(), kb.triples(), kb.entities())
    bad_batches = [
        ([E("mug.o")], [Triple("mug.o", "on", "table.o")]),  # missing end
        ([E("mug.o")], [Triple("mug.o", "holds", "cup.o")]),  # unknown relation
        ([E("mug.o"), Entity("cup.o", Layer.OBJECT, KnowledgeType.INSTANCE)], []),
        ([E("mug.o"), "plate.o"], []),  # not an Entity
    ]
    for entities, triples in bad_batches:
        with pytest.raises(StoreError):
            kb.add(entities, triples)
        assert (kb.stats(), kb.triples(), kb.entities()) == before
        assert not kb.has_entity("mug.o")


def test_entity_validation() -> None:
    with pytest.raises(SchemaError, match=r"unknown suffix '\.x'"):
        E("cup.x")
    with pytest.raises(StoreError, match="suffix names layer 'object'"):
        Entity("cup.o", Layer.SCENE, KnowledgeType.ONTOLOGY)
    with pytest.raises(StoreError, match="not finite"):
        E("cup.o", properties={"mass_kg": float("nan")})
    with pytest.raises(StoreError, match="mixes types"):
        E("cup.o", properties={"size": [1, "a"]})


def test_triples_listing(kb: KnowledgeBase) -> None:
    assert kb.triples("typeof") == [Triple("ur5.i", "typeof", "robot.i")]
    assert kb.triples() == sorted(TRIPLES)
    assert kb.out_edges("scoop_AAAAA2.a") == [
        ("instanceof", "scoop.a"),
        ("next", "pour_AAAAA3.a"),
        ("object", "coffee_a.o"),
        ("subject", "ur5.i"),
        ("with", "spoon.o"),
    ]


def test_instances_can_be_left_out_of_a_walk(kb: KnowledgeBase) -> None:
    before = kb.k_hop("Make_Coffee_a.t", 2)
    into_spoon = kb.k_hop("spoon.o", 2, direction="in")
    record = kb.add_instance("Make_Coffee_a.t", {"seed": 1}, {"success": True})
    assert record.name in kb.k_hop("Make_Coffee_a.t", 2).hops
    assert set(record.actions) & set(kb.k_hop("spoon.o", 1, direction="in").hops)
    assert kb.k_hop("Make_Coffee_a.t", 2, instances=False) == before
    assert kb.k_hop("spoon.o", 2, direction="in", instances=False) == into_spoon
    around = kb.k_hop(record.name, 1, instances=False)  # the center itself is kept
    assert around.hops[record.name] == 0 and "Make_Coffee_a.t" in around.hops
    assert all(kb.get_entity(n).ktype is not KnowledgeType.INSTANCE for n in around.nodes[1:])
    assert Triple(record.name, "instanceof", "Make_Coffee_a.t") in around.triples


def test_a_write_of_new_entities_refuses_taken_names(kb: KnowledgeBase) -> None:
    before = (kb.stats(), kb.triples())
    with pytest.raises(EntityExistsError, match=r"cup\.o"):
        kb.add([E("mug.o"), E("cup.o")], [Triple("mug.o", "on", "cup.o")], new=["cup.o"])
    assert (kb.stats(), kb.triples()) == before and not kb.has_entity("mug.o")
    kb.add([E("mug.o")], [Triple("mug.o", "on", "cup.o")], new=["mug.o"])
    assert kb.neighbours("mug.o", "on") == ["cup.o"]


def test_same_time_instances_get_distinct_names(kb: KnowledgeBase) -> None:
    stamp = "2026-12-14T10:00:00+00:00"
    first = kb.add_instance("Make_Coffee_a.t", {"seed": 1}, {"success": True}, timestamp=stamp)
    second = kb.add_instance("Make_Coffee_a.t", {"seed": 2}, {"success": True}, timestamp=stamp)
    assert first.name != second.name and set(first.actions).isdisjoint(second.actions)
    records = kb.instances("Make_Coffee_a.t")
    assert sorted(r.parameters["seed"] for r in records) == [1, 2]
    assert [r.name for r in records] == sorted([first.name, second.name])


def test_fill_if_empty_fills_once(empty_kb: KnowledgeBase) -> None:
    assert empty_kb.is_empty()
    with pytest.raises(StoreError, match="does not exist"):
        empty_kb.fill_if_empty([E("mug.o")], [Triple("mug.o", "on", "table.o")])
    assert empty_kb.is_empty()
    assert empty_kb.fill_if_empty(ENTITIES, TRIPLES) is True
    assert not empty_kb.is_empty() and empty_kb.stats().triples == len(TRIPLES)
    assert empty_kb.fill_if_empty([E("mug.o")], []) is False
    assert not empty_kb.has_entity("mug.o")


def test_names_longer_than_the_schema_allows_are_refused(kb: KnowledgeBase) -> None:
    longest = "a" * (MAX_NAME_LENGTH - 2) + ".o"
    kb.add([E(longest)])
    assert kb.get_entity(longest).name == longest
    with pytest.raises(SchemaError, match=f"limited to {MAX_NAME_LENGTH}"):
        E("a" * 10_000 + ".o")
