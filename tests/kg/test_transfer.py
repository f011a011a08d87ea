from __future__ import annotations

import re

import pytest

from kg.errors import StoreError
from kg.makedrink import build_make_drink_kb, ground_truth, load_catalogue
from kg.store import Entity, MemoryStore, Triple
from kg.transfer import hashed_identifier, sequence_matches, task_objects, transfer


@pytest.fixture(scope="module")
def catalogue():
    return load_catalogue()


@pytest.fixture(scope="module")
def kb(catalogue):
    return build_make_drink_kb(catalogue)


def test_task_objects(kb) -> None:
    assert task_objects(kb, "Pour_Coffee_e.t") == ["coffee_e.o"]
    assert task_objects(kb, "Make_Coffee_a__Pour_Water_Coffee_a.t") == ["coffee_a.o"]
    # by name: a task that is not in the KB, or has no object edges
    assert task_objects(kb, "Stir_Soda_b.t") == ["soda_b.o"]
    assert task_objects(kb, "Pour_Water_Tea_b.t") == ["tea_b.o"]
    assert task_objects(kb, "Pour_Nothing.t") == []
    with pytest.raises(StoreError, match="not a task"):
        task_objects(kb, "cup.o")
    store = MemoryStore()
    store.add([Entity.from_name("bottled_cola.o"), Entity.from_name("Pour_Bottled_Cola.t")])
    assert task_objects(store, "Pour_Bottled_Cola.t") == ["bottled_cola.o"]


def test_transfer_can_to_can(catalogue, kb) -> None:
    steps = transfer(kb, "Pour_Soda_a.t", "Pour_Coffee_e.t")
    assert sequence_matches(steps, ground_truth(catalogue, "Pour_Coffee_e"))
    assert [s.describe() for s in steps] == [
        "pick(ur5.i, coffee_e.o, from material_area_1.l)",
        "pour(ur5.i, coffee_e.o, into cup.o)",
        "place(ur5.i, coffee_e.o, on material_area_1.l)",
    ]


def test_transfer_can_to_jar_is_wrong(catalogue, kb) -> None:
    steps = transfer(kb, "Pour_Soda_a.t", "Pour_Tea_d.t")
    assert not sequence_matches(steps, ground_truth(catalogue, "Pour_Tea_d"))
    assert sequence_matches(
        transfer(kb, "Pour_Coffee_a.t", "Pour_Tea_d.t"), ground_truth(catalogue, "Pour_Tea_d")
    )


def test_transfer_keeps_tools_and_substitutes_everywhere(catalogue, kb) -> None:
    steps = transfer(kb, "Make_Coffee_a.t", "Make_Milk_d.t")
    assert sequence_matches(steps, ground_truth(catalogue, "Make_Milk_d"))
    assert steps[1].describe() == "scoop(ur5.i, milk_d.o, with spoon.o)"
    dip = transfer(kb, "Stir_Tea_a.t", "Stir_Coffee_c.t")
    assert dip[0].describe() == "pick(ur5.i, coffee_c.o, from cup.o)"


def test_transfer_names_fresh_and_deterministic(kb) -> None:
    first = transfer(kb, "Pour_Soda_a.t", "Pour_Coffee_e.t")
    again = transfer(kb, "Pour_Soda_a.t", "Pour_Coffee_e.t")
    assert [s.name for s in first] == [s.name for s in again]
    prior = {s.name for s in kb.action_sequence("Pour_Soda_a.t")}
    assert not prior & {s.name for s in first}
    assert all(not kb.has_entity(s.name) for s in first)
    other = transfer(kb, "Pour_Soda_a.t", "Pour_Tea_e.t")
    assert not {s.name for s in first} & {s.name for s in other}
    assert len(hashed_identifier("a", 1)) == 6 and hashed_identifier("a", 1).isalnum()


def test_sequence_matches_ignores_names(kb) -> None:
    a = kb.action_sequence("Pour_Soda_a.t")
    b = transfer(kb, "Pour_Soda_a.t", "Pour_Soda_a.t")
    assert sequence_matches(a, b) and [x.name for x in a] != [x.name for x in b]
    assert not sequence_matches(a, a[:2])


def test_transfer_errors(kb) -> None:
    with pytest.raises(StoreError, match=re.escape("unknown prior template 'Pour_Juice.t'")):
        transfer(kb, "Pour_Juice.t", "Pour_Coffee_e.t")
    with pytest.raises(StoreError, match="has no action sequence"):
        transfer(kb, "Pour_Coffee_e.t", "Pour_Tea_e.t")  # a test task node
    with pytest.raises(StoreError, match=re.escape("new task 'Pour_Nothing.t' has no objects")):
        transfer(kb, "Pour_Soda_a.t", "Pour_Nothing.t")
    store = MemoryStore()
    store.add(
        [Entity.from_name(n) for n in ("a.o", "b.o", "c.o", "T_a.t", "U_x.t", "pick_AAAAAA.a")],
        [
            Triple("T_a.t", "object", "a.o"),
            Triple("T_a.t", "object", "b.o"),
            Triple("T_a.t", "start", "pick_AAAAAA.a"),
            Triple("T_a.t", "contain", "pick_AAAAAA.a"),
            Triple("U_x.t", "object", "c.o"),
        ],
    )
    with pytest.raises(
        StoreError,
        match=re.escape("prior 'T_a.t' has 2 objects (a.o, b.o) but new task 'U_x.t' has 1"),
    ):
        transfer(store, "T_a.t", "U_x.t")


def test_transfer_on_two_objects_is_role_by_role() -> None:
    store = MemoryStore()
    names = ("a.o", "b.o", "x.o", "y.o", "cup.o", "pour.a", "pour_AAAAAA.a", "T_ab.t", "T_xy.t")
    store.add(
        [Entity.from_name(n) for n in names],
        [
            Triple("T_ab.t", "object", "a.o"),
            Triple("T_ab.t", "object", "b.o"),
            Triple("T_xy.t", "object", "x.o"),
            Triple("T_xy.t", "object", "y.o"),
            Triple("T_ab.t", "start", "pour_AAAAAA.a"),
            Triple("T_ab.t", "contain", "pour_AAAAAA.a"),
            Triple("pour_AAAAAA.a", "instanceof", "pour.a"),
            Triple("pour_AAAAAA.a", "object", "a.o"),
            Triple("pour_AAAAAA.a", "into", "b.o"),
        ],
    )
    (step,) = transfer(store, "T_ab.t", "T_xy.t")
    assert (step.object, step.complements) == ("x.o", (("into", "y.o"),))
