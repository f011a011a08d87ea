"""Export a knowledge base to pandas and to PyTorch Geometric.

The exports work through the :class:`~kg.store.base.KnowledgeBase` interface, so every
backend exports the same way. Node ids follow the sorted entity names; relation ids follow
:data:`kg.schema.RELATION_IDS`, so exports of two stores holding the same knowledge are equal.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from kg.schema import RELATION_IDS, RELATIONS, KnowledgeType, Layer
from kg.store.base import KnowledgeBase

if TYPE_CHECKING:  # torch and torch_geometric are imported lazily: they are slow to import
    from torch_geometric.data import Data, HeteroData

LAYERS: tuple[Layer, ...] = tuple(Layer)
KTYPES: tuple[KnowledgeType, ...] = tuple(KnowledgeType)


def triples_frame(kb: KnowledgeBase) -> pd.DataFrame:
    """Return the triples as a DataFrame with categorical ``head``, ``relation``, ``tail``.

    The ``relation`` categories are all relations of the schema, in schema order.
    """
    triples = kb.triples()
    names = [entity.name for entity in kb.entities()]
    return pd.DataFrame(
        {
            "head": pd.Categorical([t.head for t in triples], categories=names),
            "relation": pd.Categorical([t.relation for t in triples], categories=list(RELATIONS)),
            "tail": pd.Categorical([t.tail for t in triples], categories=names),
        }
    )


def entities_frame(kb: KnowledgeBase) -> pd.DataFrame:
    """Return the entities as a DataFrame: name, layer, knowledge type, description."""
    entities = kb.entities()
    return pd.DataFrame(
        {
            "name": [e.name for e in entities],
            "layer": pd.Categorical([e.layer.value for e in entities], [x.value for x in LAYERS]),
            "ktype": pd.Categorical([e.ktype.value for e in entities], [x.value for x in KTYPES]),
            "description": [e.description for e in entities],
        }
    )


@dataclass(frozen=True)
class GraphIndex:
    """Integer ids of a knowledge base's entities and relations.

    Attributes:
        names: Entity names; position = node id.
        node_layer: Layer id of each node (index into :data:`LAYERS`).
        node_ktype: Knowledge-type id of each node (index into :data:`KTYPES`).
        edge_index: ``[2, E]`` head and tail node ids.
        edge_type: ``[E]`` relation ids (:data:`kg.schema.RELATION_IDS`).
    """

    names: tuple[str, ...]
    node_layer: np.ndarray
    node_ktype: np.ndarray
    edge_index: np.ndarray
    edge_type: np.ndarray

    @classmethod
    def build(cls, kb: KnowledgeBase) -> GraphIndex:
        """Index the entities and triples of ``kb``."""
        entities = kb.entities()
        ids = {entity.name: index for index, entity in enumerate(entities)}
        triples = kb.triples()
        edge_index = np.array(
            [[ids[t.head] for t in triples], [ids[t.tail] for t in triples]], dtype=np.int64
        ).reshape(2, len(triples))
        return cls(
            names=tuple(ids),
            node_layer=np.array([LAYERS.index(e.layer) for e in entities], dtype=np.int64),
            node_ktype=np.array([KTYPES.index(e.ktype) for e in entities], dtype=np.int64),
            edge_index=edge_index,
            edge_type=np.array([RELATION_IDS[t.relation] for t in triples], dtype=np.int64),
        )


def to_pyg(kb: KnowledgeBase) -> Data:
    """Export to a homogeneous PyG ``Data``.

    Returns:
        ``Data`` with ``edge_index`` ``[2, E]``, ``edge_type`` ``[E]``, ``node_layer`` ``[N]``,
        ``node_ktype`` ``[N]``, ``num_nodes``, and the lists ``node_names`` and
        ``relation_names`` (relation id -> name).
    """
    import torch
    from torch_geometric.data import Data

    index = GraphIndex.build(kb)
    return Data(
        edge_index=torch.from_numpy(index.edge_index),
        edge_type=torch.from_numpy(index.edge_type),
        node_layer=torch.from_numpy(index.node_layer),
        node_ktype=torch.from_numpy(index.node_ktype),
        num_nodes=len(index.names),
        node_names=list(index.names),
        relation_names=list(RELATIONS),
    )


def to_hetero_pyg(kb: KnowledgeBase) -> HeteroData:
    """Export to a PyG ``HeteroData`` with one node type per layer.

    Node type ``layer`` holds ``num_nodes``, ``node_ktype`` and ``node_names`` (local ids are
    positions in ``node_names``); edge type ``(head_layer, relation, tail_layer)`` holds
    ``edge_index`` in local ids.
    """
    import torch
    from torch_geometric.data import HeteroData

    index = GraphIndex.build(kb)
    data = HeteroData()
    local = np.zeros(len(index.names), dtype=np.int64)
    for layer_id, layer in enumerate(LAYERS):
        members = np.flatnonzero(index.node_layer == layer_id)
        if members.size == 0:
            continue
        local[members] = np.arange(members.size)
        store = data[layer.value]
        store.num_nodes = int(members.size)
        store.node_ktype = torch.from_numpy(index.node_ktype[members])
        store.node_names = [index.names[i] for i in members]
    heads, tails = index.edge_index
    keys = np.stack([index.node_layer[heads], index.edge_type, index.node_layer[tails]], axis=1)
    for key in np.unique(keys, axis=0) if len(keys) else []:
        mask = np.all(keys == key, axis=1)
        edge_key = (LAYERS[key[0]].value, RELATIONS[key[1]], LAYERS[key[2]].value)
        data[edge_key].edge_index = torch.from_numpy(
            np.stack([local[heads[mask]], local[tails[mask]]])
        )
    return data
