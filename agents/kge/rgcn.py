"""R-GCN encoder (basis decomposition) with a DistMult decoder (Schlichtkrull et al., 2018).

As in the published SkillKG code (``Embedding/models.py``): learnt input embeddings, two
relational graph convolutions over the training graph with inverse edges (``2 R`` edge types),
ReLU and dropout between them, and DistMult scoring of the encoded entities. The graph is part
of the model (buffers ``edge_index`` and ``edge_type``), so ``score_tails`` / ``score_heads``
work on their own; the encoding is cached while the model is in eval mode.

:class:`BasisRGCNConv` is PyG's :class:`~torch_geometric.nn.RGCNConv` with the same
parameters and result, computed in one pass over all edges (PyG's own path loops over the
relations without ``pyg-lib``, which is about 20x slower here).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F  # noqa: N812 - the PyTorch convention
from torch import Tensor
from torch_geometric.nn import RGCNConv

__all__ = ["RGCN", "BasisRGCNConv"]


class BasisRGCNConv(RGCNConv):
    r"""PyG ``RGCNConv`` with basis decomposition, vectorised over relations.

    ``x'_i = W_0 x_i + b + sum_r mean_{j in N_r(i)} W_r x_j`` with ``W_r = sum_b a_rb V_b``;
    every node is first projected on the ``B`` bases (one matrix product), then each edge
    mixes its source's projections with its relation's coefficients.

    Args:
        in_channels: Input size.
        out_channels: Output size.
        num_relations: Number of edge types.
        num_bases: Number of bases ``B``.

    Shapes:
        ``x [N, in], edge_index [2, E], edge_type [E] -> [N, out]``.
    """

    def __init__(self, in_channels: int, out_channels: int, num_relations: int, num_bases: int):
        super().__init__(in_channels, out_channels, num_relations, num_bases=num_bases)

    def forward(self, x: Tensor, edge_index: Tensor, edge_type: Tensor) -> Tensor:  # type: ignore[override]
        """Convolve node features ``x`` over the typed edges (source -> target)."""
        num_nodes, bases, out_dim = x.shape[0], self.num_bases, self.out_channels
        basis = self.weight.permute(1, 0, 2).reshape(self.in_channels_l, bases * out_dim)
        projected = (x @ basis).view(num_nodes, bases, out_dim)
        src, dst = edge_index[0], edge_index[1]
        key = dst * self.num_relations + edge_type
        count = torch.bincount(key, minlength=num_nodes * self.num_relations)
        coef = self.comp[edge_type] / count[key].unsqueeze(-1).to(x.dtype)  # [E, B], mean
        message = sum(coef[:, b, None] * projected[src, b] for b in range(bases))
        out = x.new_zeros(num_nodes, out_dim).index_add_(0, dst, message)
        out = out + x @ self.root
        return out + self.bias if self.bias is not None else out


class RGCN(torch.nn.Module):
    r"""R-GCN encoder + DistMult decoder: ``score(h, r, t) = <z_h, w_r, z_t>``, ``z = GCN(x)``.

    Args:
        num_nodes: Number of entities ``N``.
        num_relations: Number of relations ``R`` (the graph gets ``2 R`` edge types).
        hidden_channels: Embedding and layer size ``d``. (default: ``100``)
        edge_index: ``[2, E]`` head and tail ids of the training graph.
        edge_type: ``[E]`` relation ids of the training graph.
        num_bases: Bases of each convolution. (default: ``4``)
        num_layers: Number of convolutions. (default: ``2``)
        dropout: Dropout after each hidden layer while training. (default: ``0.2``)
        edge_dropout: Fraction of edges dropped per training forward pass. (default: ``0.0``)
        inverse_relations: Learn a decoder inverse per relation for head queries.
            (default: ``True``)

    Shapes:
        ``forward``: ``[k], [k], [k] -> [k]``; ``score_tails`` / ``score_heads``:
        ``[b], [b] -> [b, N]``; ``encode() -> [N, d]``.
    """

    def __init__(
        self,
        num_nodes: int,
        num_relations: int,
        edge_index: Tensor,
        edge_type: Tensor,
        hidden_channels: int = 100,
        num_bases: int = 4,
        num_layers: int = 2,
        dropout: float = 0.2,
        edge_dropout: float = 0.0,
        inverse_relations: bool = True,
    ) -> None:
        super().__init__()
        self.num_nodes, self.base_relations = num_nodes, num_relations
        self.hidden_channels = hidden_channels
        self.inverse_relations = inverse_relations
        self.dropout, self.edge_dropout = dropout, edge_dropout
        self.node_emb = torch.nn.Embedding(num_nodes, hidden_channels)
        self.rel_emb = torch.nn.Embedding(
            2 * num_relations if inverse_relations else num_relations, hidden_channels
        )
        self.convs = torch.nn.ModuleList(
            BasisRGCNConv(hidden_channels, hidden_channels, 2 * num_relations, num_bases)
            for _ in range(num_layers)
        )
        # The graph (repeated edges once), both directions: r for h -> t, r + R for t -> h.
        unique = torch.unique(torch.stack([edge_index[0], edge_type, edge_index[1]]).long(), dim=1)
        src, edge_type, dst = unique
        self.register_buffer("edge_index", torch.stack([src, dst]))
        self.register_buffer("edge_type", edge_type.long())
        self._cache: Tensor | None = None
        self.reset_parameters()

    def reset_parameters(self) -> None:
        """Xavier-initialise embeddings; reset the convolutions."""
        torch.nn.init.xavier_uniform_(self.node_emb.weight)
        gain = torch.nn.init.calculate_gain("relu")
        torch.nn.init.xavier_uniform_(self.rel_emb.weight, gain=gain)
        for conv in self.convs:
            conv.reset_parameters()
        self._cache = None

    def train(self, mode: bool = True) -> RGCN:
        """Switch mode; the cached eval encoding is dropped."""
        self._cache = None
        return super().train(mode)

    def load_state_dict(self, *args, **kwargs):  # noqa: D102 - drops the cached encoding too
        self._cache = None
        return super().load_state_dict(*args, **kwargs)

    def graph(self) -> tuple[Tensor, Tensor]:
        """The bidirectional message graph ``([2, 2E], [2E])``, with edge dropout in training."""
        src, dst = self.edge_index
        etype = self.edge_type
        if self.training and self.edge_dropout > 0:
            keep = torch.rand(etype.numel(), device=etype.device) >= self.edge_dropout
            src, dst, etype = src[keep], dst[keep], etype[keep]
        edge_index = torch.stack([torch.cat([src, dst]), torch.cat([dst, src])])
        return edge_index, torch.cat([etype, etype + self.base_relations])

    def encode(self) -> Tensor:
        """Entity representations ``[N, d]`` (cached in eval mode)."""
        if not self.training and self._cache is not None:
            return self._cache
        edge_index, edge_type = self.graph()
        x = self.node_emb.weight
        for i, conv in enumerate(self.convs):
            x = conv(x, edge_index, edge_type)
            if i < len(self.convs) - 1:
                x = F.dropout(F.relu(x), p=self.dropout, training=self.training)
        if not self.training:
            self._cache = x.detach()
        return x

    def forward(self, head_index: Tensor, rel_type: Tensor, tail_index: Tensor) -> Tensor:
        """Scores ``[k]`` of the triples ``(head_index[i], rel_type[i], tail_index[i])``."""
        z = self.encode()
        return (z[head_index] * self.rel_emb(rel_type) * z[tail_index]).sum(-1)

    def score_tails(self, heads: Tensor, relations: Tensor, z: Tensor | None = None) -> Tensor:
        """Scores ``[b, N]`` of ``(heads[i], relations[i], e)``; ``z``: a precomputed encoding."""
        z = self.encode() if z is None else z
        return (z[heads] * self.rel_emb(relations)) @ z.T

    def score_heads(self, relations: Tensor, tails: Tensor, z: Tensor | None = None) -> Tensor:
        """Scores ``[b, N]`` of ``(e, relations[i], tails[i])``; ``z``: a precomputed encoding."""
        if self.inverse_relations:
            relations = relations + self.base_relations
        return self.score_tails(tails, relations, z)

    def entity_vectors(self) -> Tensor:
        """The encoded entity representations ``[N, d]``."""
        return self.encode()
