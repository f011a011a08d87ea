"""A Stable-Baselines3 features extractor over the padded knowledge-graph observation (PyG).

The template-selection and primitive environments observe the task's knowledge-graph
neighbourhood as fixed-shape arrays (``node_features [N, F]``, ``node_mask [N]``,
``edge_index [2, E]``, ``edge_type [E]``, ``edge_mask [E]``, ``task_index [1]``,
``candidate_index [C]``, ``candidate_mask [C]``, optionally ``node_id [N]``). This module turns an
SB3 batch of them into one PyTorch Geometric :class:`~torch_geometric.data.Batch` (padding
dropped, vectorised: no Python loop over the batch), runs relational message passing and reads
out the task node's and each candidate's embedding.

Output layout (:class:`FeatureLayout`): ``[task (H) | candidate 0 (H) | ... | candidate C-1 (H)
| candidate_mask (C) | extras (X)]`` where the extras are the other observation keys flattened
(e.g. the primitive environment's symbolic state). :class:`agents.rl.policies.CandidateScorer`
reads this layout to score each candidate; a plain SB3 ``MultiInputPolicy`` just treats it as a
feature vector.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import gymnasium as gym
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import Tensor, nn
from torch_geometric.data import Batch
from torch_geometric.nn import GINEConv

from agents.kge.rgcn import BasisRGCNConv

__all__ = ["GRAPH_KEYS", "FeatureLayout", "GraphExtractor", "unpad"]

#: The observation keys that hold the graph (every other key is an "extra").
GRAPH_KEYS: tuple[str, ...] = (
    "node_features",
    "node_mask",
    "node_id",
    "edge_index",
    "edge_type",
    "edge_mask",
    "task_index",
    "candidate_index",
    "candidate_mask",
)
CONVS: tuple[str, ...] = ("rgcn", "gine")


@dataclass(frozen=True)
class FeatureLayout:
    """Where each part lies in the extractor's output vector.

    Attributes:
        hidden: Node embedding size ``H``.
        n_candidates: Number of candidate slots ``C``.
        extra_dim: Size ``X`` of the flattened extra keys.
    """

    hidden: int
    n_candidates: int
    extra_dim: int

    @property
    def features_dim(self) -> int:
        """Total size ``H + C * H + C + X``."""
        return self.hidden * (1 + self.n_candidates) + self.n_candidates + self.extra_dim

    def split(self, features: Tensor) -> tuple[Tensor, Tensor, Tensor, Tensor]:
        """Cut ``features [B, D]`` into its parts.

        Returns:
            Task ``[B, H]``, candidates ``[B, C, H]``, mask ``[B, C]`` (bool), extras ``[B, X]``.
        """
        h, c = self.hidden, self.n_candidates
        task = features[:, :h]
        cands = features[:, h : h * (1 + c)].reshape(-1, c, h)
        mask = features[:, h * (1 + c) : h * (1 + c) + c] > 0.5
        extras = features[:, h * (1 + c) + c :]
        return task, cands, mask, extras


def unpad(obs: dict[str, Tensor], inverse_edges: bool = True) -> tuple[Batch, Tensor, Tensor]:
    """Turn a batch of padded graph observations into a PyG ``Batch`` without the padding.

    Args:
        obs: SB3-preprocessed observations (float tensors): ``node_features [B, N, F]``,
            ``node_mask [B, N]``, ``edge_index [B, 2, E]``, ``edge_type [B, E]``, ``edge_mask
            [B, E]``, ``task_index [B, 1]``, ``candidate_index [B, C]``, ``candidate_mask [B,
            C]``; ``node_id [B, N]`` optional.
        inverse_edges: Also add every edge reversed, with relation ``r + R`` (``R`` given by
            the caller through ``Batch.num_relations``), so messages flow both ways.

    Returns:
        ``(batch, task_node [B], candidate_node [B, C])``: the graphs (``x``, ``edge_index``,
        ``edge_type``, ``batch``, ``ptr``; ``node_id`` when given) and, per observation, the
        node index in ``batch`` of the task and of each candidate (``-1``: absent or masked).
        Edges with a masked end are dropped as well.
    """
    x = obs["node_features"]
    b, n, f = x.shape
    node_mask = obs["node_mask"].reshape(b * n) > 0.5
    # new index of each padded slot (-1 for padding)
    new = torch.cumsum(node_mask.long(), 0) - 1
    new = torch.where(node_mask, new, torch.full_like(new, -1))
    offset = (torch.arange(b, device=x.device) * n).unsqueeze(1)
    edge_index = obs["edge_index"].long().clamp(0, n - 1)
    src = (edge_index[:, 0] + offset).reshape(-1)
    dst = (edge_index[:, 1] + offset).reshape(-1)
    edge_type = obs["edge_type"].long().reshape(-1)
    keep = (obs["edge_mask"].reshape(-1) > 0.5) & node_mask[src] & node_mask[dst]
    src, dst, edge_type = new[src[keep]], new[dst[keep]], edge_type[keep]
    graph_of_node = torch.arange(b, device=x.device).repeat_interleave(n)[node_mask]
    counts = node_mask.reshape(b, n).sum(1)
    ptr = torch.cat([counts.new_zeros(1), torch.cumsum(counts, 0)])
    data = {
        "x": x.reshape(b * n, f)[node_mask],
        "edge_index": torch.stack([src, dst]),
        "edge_type": edge_type,
        "batch": graph_of_node,
        "ptr": ptr,
    }
    if "node_id" in obs:
        data["node_id"] = obs["node_id"].long().reshape(b * n)[node_mask]
    batch = Batch(**data)

    def lookup(index: Tensor, valid: Tensor) -> Tensor:
        flat = (index.long().clamp(0, n - 1) + offset).reshape(-1)
        found = new[flat].reshape(index.shape)
        return torch.where(valid, found, torch.full_like(found, -1))

    task_index = obs["task_index"].reshape(b, 1)
    task = lookup(task_index, torch.ones_like(task_index, dtype=torch.bool)).reshape(b)
    cand_valid = (obs["candidate_mask"] > 0.5) & (obs["candidate_index"] >= 0)
    candidates = lookup(obs["candidate_index"], cand_valid)
    return batch, task, candidates


class GraphExtractor(BaseFeaturesExtractor):
    """Relational GNN over the observed neighbourhood; reads out the task and the candidates.

    Node input: ``node_features`` (plus a learnt embedding of ``node_id`` when
    ``node_id_dim > 0``: KB-wide concept identity such as ``can.o`` or ``liquid.o``; unknown
    and padding ids share one row), projected to ``hidden``. Then ``layers`` convolutions
    (``conv="rgcn"``: PyG ``RGCNConv`` with basis decomposition, vectorised as
    :class:`agents.kge.rgcn.BasisRGCNConv`, the link-prediction R-GCN's convolution;
    ``"gine"``: ``GINEConv`` with a learnt edge-type embedding) over the edges and their
    inverses (``2 R`` types), ReLU and a residual connection after each.

    Args:
        observation_space: The environment's ``Dict`` observation space.
        hidden: Node embedding size ``H``.
        layers: Message-passing layers.
        conv: ``"rgcn"`` or ``"gine"``.
        num_bases: Bases of the R-GCN weight decomposition.
        node_id_dim: Size of the node-identity embedding (0: none).
        extra_keys: Other observation keys appended flattened (``None``: every key not in
            :data:`GRAPH_KEYS`).

    Shapes:
        SB3 observation batch -> ``[B, layout.features_dim]``.
    """

    def __init__(
        self,
        observation_space: gym.spaces.Dict,
        hidden: int = 64,
        layers: int = 2,
        conv: str = "rgcn",
        num_bases: int = 8,
        node_id_dim: int = 0,
        extra_keys: Sequence[str] | None = None,
    ) -> None:
        spaces = observation_space.spaces
        missing = [k for k in GRAPH_KEYS if k != "node_id" and k not in spaces]
        if missing:
            raise ValueError(
                f"GraphExtractor needs the dict observation keys {', '.join(missing)}; make the "
                "environment with obs_mode='dict'"
            )
        if conv not in CONVS:
            raise ValueError(f"conv={conv!r} is not known; use one of {', '.join(CONVS)}")
        if extra_keys is None:
            extra_keys = [k for k in sorted(spaces) if k not in GRAPH_KEYS]
        extra_keys = tuple(extra_keys)
        extra_dim = sum(int(gym.spaces.flatdim(spaces[k])) for k in extra_keys)
        n_candidates = int(spaces["candidate_index"].shape[0])
        layout = FeatureLayout(hidden, n_candidates, extra_dim)
        super().__init__(observation_space, features_dim=layout.features_dim)
        self.layout, self.extra_keys, self.conv_name = layout, extra_keys, conv
        self.num_relations = int(spaces["edge_type"].high.max()) + 1
        in_dim = int(spaces["node_features"].shape[-1])
        self.id_embedding: nn.Embedding | None = None
        if node_id_dim > 0:
            if "node_id" not in spaces:
                raise ValueError("node_id_dim > 0 needs the node_id observation key")
            vocabulary = int(spaces["node_id"].high.max()) + 2  # +1: row 0 is unknown/padding
            self.id_embedding = nn.Embedding(vocabulary, node_id_dim)
            in_dim += node_id_dim
        self.project = nn.Linear(in_dim, hidden)
        relations = 2 * self.num_relations
        if conv == "rgcn":
            self.convs = nn.ModuleList(
                BasisRGCNConv(hidden, hidden, relations, num_bases=min(num_bases, relations))
                for _ in range(layers)
            )
            self.edge_embedding: nn.Embedding | None = None
        else:
            self.edge_embedding = nn.Embedding(relations, hidden)
            self.convs = nn.ModuleList(
                GINEConv(nn.Sequential(nn.Linear(hidden, hidden), nn.ReLU()), edge_dim=hidden)
                for _ in range(layers)
            )

    def node_embeddings(self, observations: dict[str, Tensor]) -> tuple[Tensor, Tensor, Tensor]:
        """Embed every real node; returns ``(z [n_nodes, H], task [B], candidates [B, C])``."""
        batch, task, candidates = unpad(observations)
        x = batch.x
        if self.id_embedding is not None:
            ids = (batch.node_id + 1).clamp(0, self.id_embedding.num_embeddings - 1)
            x = torch.cat([x, self.id_embedding(ids)], dim=-1)
        z = torch.relu(self.project(x))
        src, dst = batch.edge_index
        edge_index = torch.cat([batch.edge_index, torch.stack([dst, src])], dim=1)
        edge_type = torch.cat([batch.edge_type, batch.edge_type + self.num_relations])
        for conv in self.convs:
            if self.edge_embedding is None:
                update = conv(z, edge_index, edge_type)
            else:
                update = conv(z, edge_index, self.edge_embedding(edge_type))
            z = z + torch.relu(update)
        return z, task, candidates

    def forward(self, observations: dict[str, Tensor]) -> Tensor:
        """Features ``[B, features_dim]`` (layout in the module docstring)."""
        z, task, candidates = self.node_embeddings(observations)
        b, c = candidates.shape
        padded = torch.cat([z, z.new_zeros(1, z.shape[1])])  # row -1: zeros for absent nodes
        task_emb = padded[task]
        cand_emb = padded[candidates.reshape(-1)].reshape(b, c * self.layout.hidden)
        mask = (candidates >= 0).to(z.dtype)
        extras = [observations[k].reshape(b, -1).to(z.dtype) for k in self.extra_keys]
        return torch.cat([task_emb, cand_emb, mask, *extras], dim=1)
