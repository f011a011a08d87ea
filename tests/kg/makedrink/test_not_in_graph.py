"""The ``not_in_graph`` beverage field: attribute edges left out of the knowledge graph."""

from __future__ import annotations

import pytest

from kg.errors import DataFormatError
from kg.makedrink import build_make_drink_kb, ground_truth, load_catalogue, make_drink_graph
from kg.store import Triple

BEV = "[beverages.coffee_e]"
DESCRIPTION = 'description = "Coffee, a still liquid in an opened can: grasp it and pour it."'


def _edges(kb, head: str) -> dict[str, list[str]]:
    return {r: kb.neighbours(head, r) for r in ("category", "form", "packaging", "material")}


def test_listed_edges_are_left_out_and_the_rest_kept(broken, catalogue) -> None:
    path = broken(
        BEV,
        'colour = "brown"',
        'colour = "brown"\nnot_in_graph = ["form", "packaging"]\n' + DESCRIPTION,
    )
    hidden = load_catalogue(path)
    kb = build_make_drink_kb(hidden)
    assert _edges(kb, "coffee_e.o") == {
        "category": ["coffee.o"], "form": [], "packaging": [], "material": ["aluminium.o"]
    }  # fmt: skip
    assert "opened can" in kb.get_entity("coffee_e.o").description
    # the packaging's affordances are no longer reachable from the beverage
    assert "can.o" not in {tail for _, tail in kb.out_edges("coffee_e.o")}
    # everything else is as in the packaged graph; the ground truth is unchanged
    packaged_entities, packaged_triples = make_drink_graph(catalogue)
    entities, triples = make_drink_graph(hidden)
    assert set(packaged_triples) - set(triples) == {
        Triple("coffee_e.o", "form", "liquid.o"), Triple("coffee_e.o", "packaging", "can.o")
    }  # fmt: skip
    assert set(triples) <= set(packaged_triples)
    assert [e.name for e in entities] == [e.name for e in packaged_entities]
    for template in catalogue.templates:
        assert ground_truth(hidden, template) == ground_truth(catalogue, template)
    assert hidden.beverages["coffee_e"].packaging == "can"
    assert hidden.affordances_of("coffee_e.o") == catalogue.affordances_of("coffee_e.o")


def test_packaged_catalogue_hides_nothing(catalogue) -> None:
    assert all(b.not_in_graph == () for b in catalogue.beverages.values())


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ('["shape"]', "unknown attribute edge 'shape'; known: category, form, packaging"),
        ('["form", "form"]', "list each attribute once"),
        ('"form"', "expected a list of strings"),
    ],
)
def test_bad_not_in_graph(broken, value: str, message: str) -> None:
    path = broken(BEV, 'colour = "brown"', f'colour = "brown"\nnot_in_graph = {value}')
    with pytest.raises(DataFormatError, match="field 'not_in_graph'") as info:
        load_catalogue(path)
    assert info.value.entry == "beverages.coffee_e"
    assert message in str(info.value)
