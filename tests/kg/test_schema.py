from __future__ import annotations

import pytest

from kg.errors import SchemaError
from kg.schema import (
    RELATION_IDS,
    RELATIONS,
    SKILLKG_RELATIONS,
    KnowledgeType,
    Layer,
    check_relation,
    default_knowledge_type,
    layer_of,
    parse_name,
    template_action_name,
)


def test_six_layers_three_types() -> None:
    assert [layer.value for layer in Layer] == [
        "object",
        "agent",
        "scene",
        "task",
        "skill",
        "action",
    ]
    assert [k.value for k in KnowledgeType] == ["ontology", "template", "instance"]
    assert [layer.is_static for layer in Layer] == [True, True, True, False, False, False]


@pytest.mark.parametrize(
    ("name", "layer"),
    [
        ("cup.o", Layer.OBJECT),
        ("human.i", Layer.AGENT),
        ("kitchen.l", Layer.SCENE),
        ("Make_Coffee_a.t", Layer.TASK),
        ("Pour_From_Container.s", Layer.SKILL),
        ("place_UWBL3G.a", Layer.ACTION),
        ("baker's_yeast.o", Layer.OBJECT),
        ("Prepare_Ca(oh)2.t", Layer.TASK),
    ],
)
def test_layer_of(name: str, layer: Layer) -> None:
    assert layer_of(name) is layer


def test_template_name_parsing() -> None:
    parsed = parse_name("place_UWBL3G.a")
    assert (parsed.stem, parsed.identifier, parsed.concept) == ("place", "UWBL3G", "place.a")
    assert parse_name("turn_over_t2PnSY.a").concept == "turn_over.a"
    assert parse_name("turn_over.a").identifier is None
    # Only actions carry identifiers: a task ending in six letters is just a name.
    assert parse_name("Make_Coffee.t").identifier is None
    assert parse_name("Pour_Coffee_a.t").concept == "Pour_Coffee_a.t"
    assert template_action_name("pour.a", "X1Y2Z3") == "pour_X1Y2Z3.a"


@pytest.mark.parametrize("name", ["cup", "cup.x", ".o", "cup."])
def test_bad_suffix_named(name: str) -> None:
    with pytest.raises(SchemaError, match="suffix"):
        parse_name(name)


def test_bad_template_action_name() -> None:
    with pytest.raises(SchemaError, match="not an action concept"):
        template_action_name("cup.o", "X1Y2Z3")
    with pytest.raises(SchemaError, match="6 letters"):
        template_action_name("pour.a", "X1")


def test_relations() -> None:
    assert len(SKILLKG_RELATIONS) == 18
    assert {"category", "form", "packaging", "executes"} <= set(RELATIONS)
    assert RELATION_IDS["instanceof"] == 0 and len(RELATION_IDS) == len(RELATIONS)
    assert check_relation("next") == "next"
    with pytest.raises(SchemaError, match="unknown relation 'holds'"):
        check_relation("holds")


def test_default_knowledge_type() -> None:
    assert default_knowledge_type("take_0fof1g.a") is KnowledgeType.TEMPLATE
    assert default_knowledge_type("take.a") is KnowledgeType.ONTOLOGY
    assert default_knowledge_type("Brew_Drip_Tea.t") is KnowledgeType.TEMPLATE
    assert default_knowledge_type("cup.o") is KnowledgeType.ONTOLOGY
