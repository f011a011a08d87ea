from __future__ import annotations

from kg.schema import RELATION_IDS
from kg.store import KnowledgeBase
from kg.store.export import KTYPES, LAYERS, entities_frame, to_hetero_pyg, to_pyg, triples_frame
from tests.kg.store.test_contract import ENTITIES, TRIPLES


def _kb(empty_kb: KnowledgeBase) -> KnowledgeBase:
    empty_kb.add(ENTITIES, TRIPLES)
    return empty_kb


def test_frames(empty_kb: KnowledgeBase) -> None:
    kb = _kb(empty_kb)
    frame = triples_frame(kb)
    assert len(frame) == len(TRIPLES)
    assert all(str(frame[c].dtype) == "category" for c in ("head", "relation", "tail"))
    assert set(frame["relation"].cat.categories) >= {"next", "category"}
    entities = entities_frame(kb)
    assert len(entities) == len(ENTITIES)
    assert entities.set_index("name").loc["cup.o", "layer"] == "object"


def test_pyg(empty_kb: KnowledgeBase) -> None:
    kb = _kb(empty_kb)
    data = to_pyg(kb)
    assert data.num_nodes == len(ENTITIES)
    assert tuple(data.edge_index.shape) == (2, len(TRIPLES))
    names = data.node_names
    edges = {
        (names[h], data.relation_names[r], names[t])
        for (h, t), r in zip(data.edge_index.T.tolist(), data.edge_type.tolist(), strict=True)
    }
    assert edges == {(t.head, t.relation, t.tail) for t in TRIPLES}
    assert data.edge_type.max().item() < len(RELATION_IDS)
    assert sorted(names) == sorted(e.name for e in ENTITIES)  # every entity, once
    for entity in ENTITIES:  # layer and knowledge type of every node, by its id
        node = names.index(entity.name)
        assert LAYERS[data.node_layer[node].item()] is entity.layer, entity.name
        assert KTYPES[data.node_ktype[node].item()] is entity.ktype, entity.name


def test_hetero(empty_kb: KnowledgeBase) -> None:
    kb = _kb(empty_kb)
    data = to_hetero_pyg(kb)
    assert set(data.node_types) == {"object", "agent", "scene", "task", "action"}
    total_edges = sum(store.edge_index.shape[1] for store in data.edge_stores)
    assert total_edges == len(TRIPLES)
    nxt = data["action", "next", "action"].edge_index
    names = data["action"].node_names
    pairs = {(names[a], names[b]) for a, b in nxt.T.tolist()}
    assert pairs == {("pick_AAAAA1.a", "scoop_AAAAA2.a"), ("scoop_AAAAA2.a", "pour_AAAAA3.a")}
    tasks = {e.name: e.ktype for e in ENTITIES if e.layer.value == "task"}
    ktypes = data["task"].node_ktype.tolist()  # by local id, beside node_names
    assert dict(zip(data["task"].node_names, (KTYPES[k] for k in ktypes), strict=True)) == tasks
