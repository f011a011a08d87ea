"""Observations: the knowledge-graph neighbourhood of the task, with candidates and positions.

The robot is told the task, the object labels and where the objects are (paper, section 6.2:
four fixed areas with known coordinates, no perception). The observation is the ``k``-hop
neighbourhood of the task's node in the knowledge base (:meth:`KnowledgeBase.k_hop`), plus the
candidate prior templates (added when farther than ``k`` hops, with hop ``k + 1``) and the
triples linking them to the neighbourhood. The instance layer (logged executions) is left out
unless the observer is built with ``instances=True`` (``observe_instances=True`` of the
environments), so that logging episodes changes neither the observation nor its cost. Nodes
keep :attr:`Subgraph.nodes` order (hop, then name; the task node first), the added candidates
follow in catalogue order; edges are ordered by their farther end's hop, nearer end's hop,
then (head, relation, tail). When there are more than ``max_nodes`` nodes the task node and
the candidates are kept and the farthest others dropped;
edges beyond ``max_edges`` are dropped from the end (``info["dropped_nodes"]``,
``info["dropped_edges"]`` count them).

Node features (``float32``, :func:`feature_names`): layer one-hot (6), knowledge-type one-hot
(3), ``is_task_node``, ``is_candidate``, ``hop`` (hop / (k + 1), in [0, 1]), ``has_position``,
``x``, ``y`` (m, platform frame: a scene area's centre, or where one of the task's objects
stands), then a one-hot of the candidate's action index (``n_candidates``).

``obs_mode="graph"``: a :class:`gymnasium.spaces.GraphInstance` (``nodes [n, F]``, ``edges [E]``
relation ids of :data:`kg.schema.RELATIONS`, ``edge_links [E, 2]`` head and tail node indices).
``obs_mode="dict"``: fixed-shape arrays (:meth:`KGObserver.dict_spaces`), padding masked out.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from gymnasium import spaces

from kg.makedrink.model import Catalogue, Template
from kg.makedrink.predicates import State
from kg.schema import RELATIONS, KnowledgeType, Layer
from kg.store.base import Entity, KnowledgeBase, Triple

LAYERS: tuple[Layer, ...] = tuple(Layer)
KTYPES: tuple[KnowledgeType, ...] = tuple(KnowledgeType)
#: Bound of the position features, m (a catalogue's scene must fit inside).
POSITION_LIMIT = 10.0
_BASE = len(LAYERS) + len(KTYPES)
IS_TASK, IS_CANDIDATE, HOP, HAS_POSITION, X, Y = range(_BASE, _BASE + 6)
CANDIDATE_START = _BASE + 6
_AT_PATTERN = re.compile(r"^at\(\s*([^,{}\s]+)\s*,")
_CONTAINS_PATTERN = re.compile(r"^contains\(\s*[^,]+,\s*([^,{}\s)]+)\s*\)$")


def feature_names(n_candidates: int) -> tuple[str, ...]:
    """The name of each node-feature column."""
    return (
        *(f"layer:{layer.value}" for layer in LAYERS),
        *(f"ktype:{ktype.value}" for ktype in KTYPES),
        "is_task_node",
        "is_candidate",
        "hop",
        "has_position",
        "x",
        "y",
        *(f"candidate:{i}" for i in range(n_candidates)),
    )


@dataclass(frozen=True)
class SceneLayout:
    """The fixed scene of a catalogue: areas, tool objects, substances and beverage slots.

    Attributes:
        areas: Scene entities objects can be put on (``support_surface``), catalogue order.
        positions: Every scene entity with a ``position`` property to its (x, y), m.
        tools: Non-beverage objects placed by the initial state (cup, kettle, spoon), in the
            order of the ``[initial_state]`` facts.
        substances: Non-beverage contents of the initial state (water).
        n_beverages: Beverage slots: the most beverages any template has.
    """

    areas: tuple[str, ...]
    positions: Mapping[str, tuple[float, float]]
    tools: tuple[str, ...]
    substances: tuple[str, ...]
    n_beverages: int

    @classmethod
    def from_catalogue(cls, catalogue: Catalogue) -> SceneLayout:
        """Read the layout from a catalogue.

        Raises:
            ValueError: If a scene position is not an (x, y) pair within
                :data:`POSITION_LIMIT`.
        """
        positions: dict[str, tuple[float, float]] = {}
        for name, entity in catalogue.scene.items():
            value = entity.properties.get("position")
            if value is None:
                continue
            if not isinstance(value, list) or len(value) != 2:
                raise ValueError(f"{catalogue.path}: scene.{name} position must be [x, y] in m")
            x, y = (float(v) for v in value)
            if max(abs(x), abs(y)) > POSITION_LIMIT:
                raise ValueError(
                    f"{catalogue.path}: scene.{name} position {value} lies beyond "
                    f"{POSITION_LIMIT} m, the bound of the observation"
                )
            positions[name] = (x, y)
        areas = tuple(
            name
            for name, entity in catalogue.scene.items()
            if "support_surface" in entity.affords and name in positions
        )
        tools = [m.group(1) for f in catalogue.initial_facts if (m := _AT_PATTERN.match(f))]
        substances = [
            m.group(1) for f in catalogue.initial_facts if (m := _CONTAINS_PATTERN.match(f))
        ]
        substances = [s for s in dict.fromkeys(substances) if s not in tools]
        n_beverages = max(len(t.beverages) for t in catalogue.templates.values())
        return cls(areas, positions, tuple(dict.fromkeys(tools)), tuple(substances), n_beverages)

    @property
    def n_objects(self) -> int:
        """Object slots: the tools, then the beverage slots."""
        return len(self.tools) + self.n_beverages

    def objects(self, task: Template) -> tuple[str | None, ...]:
        """The entity in each object slot for a task (``None``: an unused beverage slot)."""
        beverages = [f"{b}.o" for b in task.beverages]
        return (*self.tools, *beverages, *([None] * (self.n_beverages - len(beverages))))

    def locate(self, state: State, entity: str) -> tuple[float, float] | None:
        """Where ``entity`` stands in ``state`` (inside a container: the container's place).

        Returns:
            The (x, y) of its area, or ``None`` when held or nowhere known.
        """
        seen = set()
        while entity not in seen:
            seen.add(entity)
            if entity in self.positions:
                return self.positions[entity]
            places = sorted(f[2] for f in state.facts if f[0] == "at" and f[1] == entity)
            if not places:
                return None
            entity = places[0]
        return None


@dataclass(frozen=True)
class KGView:
    """One observed neighbourhood before padding (see the module docstring)."""

    nodes: tuple[str, ...]
    features: np.ndarray
    node_id: np.ndarray
    edge_index: np.ndarray
    edge_type: np.ndarray
    candidate_index: np.ndarray
    object_index: np.ndarray
    object_positions: np.ndarray
    object_mask: np.ndarray
    task_type: np.ndarray
    dropped_nodes: int
    dropped_edges: int


class KGObserver:
    """Builds the knowledge-graph part of an environment's observations.

    Args:
        kb: The knowledge base.
        catalogue: The make-drink knowledge (task types, scene).
        layout: The scene layout.
        candidates: The candidate prior templates' entity names, in action order.
        k_hops: Depth of the neighbourhood.
        max_nodes: Node padding (and truncation) size.
        max_edges: Edge padding (and truncation) size.
        instances: Walk the instance layer too (logged executions enter the observation;
            an observation then grows with them, and must be refreshed after each is logged).
    """

    def __init__(
        self,
        kb: KnowledgeBase,
        catalogue: Catalogue,
        layout: SceneLayout,
        candidates: Sequence[str],
        k_hops: int,
        max_nodes: int,
        max_edges: int,
        instances: bool = False,
    ) -> None:
        self.kb, self.layout = kb, layout
        self.candidates = tuple(candidates)
        self.k_hops, self.max_nodes, self.max_edges = k_hops, max_nodes, max_edges
        self.instances = instances
        self.task_types = tuple(t.name for t in catalogue.task_types.values())
        self.vocabulary = {e.name: i for i, e in enumerate(self._known_entities())}
        self.node_dim = CANDIDATE_START + len(self.candidates)
        low = np.zeros(self.node_dim, np.float32)
        high = np.ones(self.node_dim, np.float32)
        low[[X, Y]], high[[X, Y]] = -POSITION_LIMIT, POSITION_LIMIT
        self.node_space = spaces.Box(low, high, dtype=np.float32)

    # ----------------------------------------------------------------- spaces
    def graph_space(self) -> spaces.Graph:
        """The ``obs_mode="graph"`` space."""
        return spaces.Graph(node_space=self.node_space, edge_space=spaces.Discrete(len(RELATIONS)))

    def dict_spaces(self) -> dict[str, spaces.Space]:
        """The ``obs_mode="dict"`` spaces, by key (shapes in the environments' docstrings)."""
        n, e, c = self.max_nodes, self.max_edges, len(self.candidates)
        o, a = self.layout.n_objects, len(self.layout.areas)
        lim = POSITION_LIMIT
        return {
            "node_features": spaces.Box(
                np.tile(self.node_space.low, (n, 1)), np.tile(self.node_space.high, (n, 1))
            ),
            "node_mask": spaces.MultiBinary(n),
            "node_id": spaces.Box(-1, max(len(self.vocabulary) - 1, 0), (n,), np.int64),
            "edge_index": spaces.Box(0, n - 1, (2, e), np.int64),
            "edge_type": spaces.Box(0, len(RELATIONS) - 1, (e,), np.int64),
            "edge_mask": spaces.MultiBinary(e),
            "task_index": spaces.Box(0, n - 1, (1,), np.int64),
            "task_type": spaces.MultiBinary(len(self.task_types)),
            "candidate_index": spaces.Box(-1, n - 1, (c,), np.int64),
            "candidate_mask": spaces.MultiBinary(c),
            "object_index": spaces.Box(-1, n - 1, (o,), np.int64),
            "object_positions": spaces.Box(-lim, lim, (o, 2), np.float32),
            "object_mask": spaces.MultiBinary(o),
            "area_positions": spaces.Box(-lim, lim, (a, 2), np.float32),
        }

    # ------------------------------------------------------------ observation
    def view(self, task: Template, state: State) -> KGView:
        """Observe the neighbourhood of ``task`` with its objects placed as in ``state``."""
        nodes, hops, triples, dropped_nodes = self._neighbourhood(task.name)
        index = {name: i for i, name in enumerate(nodes)}
        far = self.k_hops + 1

        def order(t: Triple) -> tuple:
            a, b = hops[t.head], hops[t.tail]
            return (max(a, b), min(a, b), t.head, t.relation, t.tail)

        triples = sorted(triples, key=order)
        dropped_edges = max(len(triples) - self.max_edges, 0)
        triples = triples[: self.max_edges]
        objects = self.layout.objects(task)
        placed = {o: self.layout.locate(state, o) for o in objects if o is not None}
        features = np.zeros((len(nodes), self.node_dim), np.float32)
        for i, name in enumerate(nodes):
            entity = self.kb.get_entity(name)
            features[i, LAYERS.index(entity.layer)] = 1.0
            features[i, len(LAYERS) + KTYPES.index(entity.ktype)] = 1.0
            features[i, HOP] = min(hops[name], far) / far
            position = placed.get(name) or self.layout.positions.get(name)
            if position is not None:
                features[i, [HAS_POSITION, X, Y]] = (1.0, *position)
        features[0, IS_TASK] = 1.0
        candidate_index = np.full(len(self.candidates), -1, np.int64)
        for slot, name in enumerate(self.candidates):
            if name in index:
                candidate_index[slot] = index[name]
                features[index[name], [IS_CANDIDATE, CANDIDATE_START + slot]] = 1.0
        object_index = np.array([index.get(o, -1) for o in objects], np.int64)
        object_positions = np.zeros((len(objects), 2), np.float32)
        object_mask = np.zeros(len(objects), np.int8)
        for slot, name in enumerate(objects):
            if placed.get(name) is not None:
                object_positions[slot], object_mask[slot] = placed[name], 1
        task_type = np.zeros(len(self.task_types), np.int8)
        task_type[self.task_types.index(f"{task.task_type}.t")] = 1
        return KGView(
            nodes=nodes,
            features=features,
            node_id=np.array([self.vocabulary.get(n, -1) for n in nodes], np.int64),
            edge_index=np.array(
                [[index[t.head] for t in triples], [index[t.tail] for t in triples]], np.int64
            ).reshape(2, -1),
            edge_type=np.array([RELATIONS.index(t.relation) for t in triples], np.int64),
            candidate_index=candidate_index,
            object_index=object_index,
            object_positions=object_positions,
            object_mask=object_mask,
            task_type=task_type,
            dropped_nodes=dropped_nodes,
            dropped_edges=dropped_edges,
        )

    def _known_entities(self) -> list[Entity]:
        """The entities ``node_id`` numbers: all, or (by default) all but the instances."""
        if self.instances:
            return self.kb.entities()
        kept = [
            e
            for kt in KTYPES
            if kt is not KnowledgeType.INSTANCE
            for e in self.kb.entities(ktype=kt)
        ]
        return sorted(kept, key=lambda entity: entity.name)

    def _neighbourhood(self, task: str) -> tuple[tuple[str, ...], dict[str, int], set, int]:
        sub = self.kb.k_hop(task, self.k_hops, instances=self.instances)
        hops = dict(sub.hops)
        nodes = list(sub.nodes)
        triples = set(sub.triples)
        added = [c for c in self.candidates if c not in hops]
        for name in added:
            hops[name] = self.k_hops + 1
            nodes.append(name)
        members = set(nodes)
        for name in added:
            near = self.kb.k_hop(name, 1, instances=self.instances)
            triples |= {t for t in near.triples if t.head in members and t.tail in members}
        dropped = max(len(nodes) - self.max_nodes, 0)
        if dropped:
            protected = [task, *self.candidates]
            priority = protected + [n for n in nodes if n not in set(protected)]
            keep = set(priority[: self.max_nodes])
            nodes = [n for n in nodes if n in keep]
            triples = {t for t in triples if t.head in keep and t.tail in keep}
        return tuple(nodes), hops, triples, dropped

    @staticmethod
    def graph(view: KGView) -> spaces.GraphInstance:
        """The ``obs_mode="graph"`` observation of a view."""
        return spaces.GraphInstance(
            nodes=view.features.copy(),
            edges=view.edge_type.copy(),
            edge_links=np.ascontiguousarray(view.edge_index.T),
        )

    def arrays(self, view: KGView) -> dict[str, np.ndarray]:
        """The ``obs_mode="dict"`` observation of a view (padded, see :meth:`dict_spaces`)."""
        n, e = len(view.nodes), view.edge_type.shape[0]
        features = np.zeros((self.max_nodes, self.node_dim), np.float32)
        features[:n] = view.features
        node_mask = np.zeros(self.max_nodes, np.int8)
        node_mask[:n] = 1
        node_id = np.full(self.max_nodes, -1, np.int64)
        node_id[:n] = view.node_id
        edge_index = np.zeros((2, self.max_edges), np.int64)
        edge_index[:, :e] = view.edge_index
        edge_type = np.zeros(self.max_edges, np.int64)
        edge_type[:e] = view.edge_type
        edge_mask = np.zeros(self.max_edges, np.int8)
        edge_mask[:e] = 1
        areas = np.array([self.layout.positions[a] for a in self.layout.areas], np.float32)
        return {
            "node_features": features,
            "node_mask": node_mask,
            "node_id": node_id,
            "edge_index": edge_index,
            "edge_type": edge_type,
            "edge_mask": edge_mask,
            "task_index": np.zeros(1, np.int64),
            "task_type": view.task_type.copy(),
            "candidate_index": view.candidate_index.copy(),
            "candidate_mask": (view.candidate_index >= 0).astype(np.int8),
            "object_index": view.object_index.copy(),
            "object_positions": view.object_positions.copy(),
            "object_mask": view.object_mask.copy(),
            "area_positions": areas.reshape(len(self.layout.areas), 2),
        }
