"""Shallow knowledge-graph embedding models: TransE and DistMult, scoring all candidates.

Both subclass PyTorch Geometric's :mod:`torch_geometric.nn.kge` models (their embeddings,
initialisation, ``random_sample`` and margin-ranking ``loss`` are kept) and add the 1-N
scoring that training with cross-entropy and the ranking benchmark need:

* ``score_tails(h[b], r[b]) -> [b, num_nodes]``: scores of ``(h, r, e)`` for every ``e``;
* ``score_heads(r[b], t[b]) -> [b, num_nodes]``: scores of ``(e, r, t)`` for every ``e``.

With ``inverse_relations=True`` each relation ``r`` gets a learnt inverse ``r + R`` and a head
query ``(?, r, t)`` is answered as the tail query ``(t, r + R, ?)`` (Lacroix et al., 2018);
the relation table then has ``2 R`` rows. Higher scores are better everywhere.

Example:
    >>> import torch
    >>> model = TransE(num_nodes=5, num_relations=2, hidden_channels=8)
    >>> model.score_tails(torch.tensor([0, 1]), torch.tensor([1, 0])).shape
    torch.Size([2, 5])
"""

from __future__ import annotations

import torch
import torch.nn.functional as F  # noqa: N812 - the PyTorch convention
import torch_geometric.nn.kge as pyg_kge
from torch import Tensor

__all__ = ["DistMult", "TransE", "pairwise_distance"]


def pairwise_distance(queries: Tensor, entities: Tensor, p: float) -> Tensor:
    """Distances ``||queries[i] - entities[j]||_p`` for all pairs, without a ``[b, N, d]`` tensor.

    For ``p = 2`` this is the matrix-product form ``sqrt(||q||^2 - 2 q.e + ||e||^2)``
    (``torch.cdist`` in ``use_mm_for_euclid_dist`` mode, whose fused backward is about 30%
    faster than writing the three terms out); other ``p`` use ``cdist``'s direct kernel.

    Args:
        queries: ``[b, d]`` query vectors.
        entities: ``[N, d]`` entity vectors.
        p: Order of the norm (1 or 2 in practice).

    Returns:
        ``[b, N]`` non-negative distances.
    """
    mode = "use_mm_for_euclid_dist" if p == 2 else "donot_use_mm_for_euclid_dist"
    return torch.cdist(queries, entities, p=p, compute_mode=mode)


class TransE(pyg_kge.TransE):
    r"""TransE (Bordes et al., 2013): ``score(h, r, t) = -||f(h) + r - f(t)||_p`` (paper eq. 8).

    Args:
        num_nodes: Number of entities ``N``.
        num_relations: Number of relations ``R`` (without inverses).
        hidden_channels: Embedding size ``d``.
        margin: Margin of the inherited margin-ranking ``loss``. (default: ``1.0``)
        p_norm: Order of the distance, 1 or 2. (default: ``2.0``)
        normalize: Project entity vectors to the unit ``p``-sphere before scoring, as PyG's
            TransE does; off, the entity norms are free (better with cross-entropy).
            (default: ``False``)
        inverse_relations: Learn an inverse per relation for head queries. (default: ``True``)
        squared: Score with the squared distance ``-||f(h) + r - f(t)||_p^p``: the same
            ranking as eq. 8, but sharper logits for cross-entropy. (default: ``False``)
        sparse: Sparse embedding gradients. (default: ``False``)

    Shapes:
        ``forward``: ``[k], [k], [k] -> [k]``; ``score_tails`` / ``score_heads``:
        ``[b], [b] -> [b, N]``.
    """

    def __init__(
        self,
        num_nodes: int,
        num_relations: int,
        hidden_channels: int,
        margin: float = 1.0,
        p_norm: float = 2.0,
        normalize: bool = False,
        inverse_relations: bool = True,
        squared: bool = False,
        sparse: bool = False,
    ) -> None:
        self.base_relations = num_relations
        self.inverse_relations = inverse_relations
        self.normalize, self.squared = normalize, squared
        total = 2 * num_relations if inverse_relations else num_relations
        super().__init__(num_nodes, total, hidden_channels, margin, p_norm, sparse)

    def entity_vectors(self, index: Tensor | None = None) -> Tensor:
        """Entity vectors ``f(e)`` (normalised when ``normalize``); all when ``index`` is None."""
        x = self.node_emb.weight if index is None else self.node_emb(index)
        return F.normalize(x, p=self.p_norm, dim=-1) if self.normalize else x

    def forward(self, head_index: Tensor, rel_type: Tensor, tail_index: Tensor) -> Tensor:
        """Scores ``[k]`` of the triples ``(head_index[i], rel_type[i], tail_index[i])``."""
        head, tail = self.entity_vectors(head_index), self.entity_vectors(tail_index)
        distance = (head + self.rel_emb(rel_type) - tail).norm(p=self.p_norm, dim=-1)
        return -(distance.pow(self.p_norm) if self.squared else distance)

    def _score_all(self, query: Tensor) -> Tensor:
        if self.squared and self.p_norm == 2:
            ent = self.entity_vectors()  # ||q||^2 - 2 q.e + ||e||^2 as one addmm
            sq = torch.addmm(ent.pow(2).sum(-1)[None, :], query, ent.T, alpha=-2.0)
            return -(sq + query.pow(2).sum(-1, keepdim=True)).clamp_min(0.0)
        distance = pairwise_distance(query, self.entity_vectors(), self.p_norm)
        return -(distance.pow(self.p_norm) if self.squared else distance)

    def score_tails(self, heads: Tensor, relations: Tensor) -> Tensor:
        """Scores ``[b, N]`` of ``(heads[i], relations[i], e)`` for every entity ``e``."""
        return self._score_all(self.entity_vectors(heads) + self.rel_emb(relations))

    def score_heads(self, relations: Tensor, tails: Tensor) -> Tensor:
        """Scores ``[b, N]`` of ``(e, relations[i], tails[i])`` for every entity ``e``."""
        if self.inverse_relations:
            return self.score_tails(tails, relations + self.base_relations)
        return self._score_all(self.entity_vectors(tails) - self.rel_emb(relations))

    def init_entities(self, vectors: Tensor, scale: float | None = None) -> None:
        """Set the entity embeddings (e.g. from LINE-BFS), rescaled to the init's RMS norm.

        Args:
            vectors: ``[N, d]`` initial entity vectors.
            scale: Target mean row norm; default: that of the current (random) embeddings.
        """
        if tuple(vectors.shape) != tuple(self.node_emb.weight.shape):
            raise ValueError(
                f"initial entity vectors have shape {tuple(vectors.shape)}, the model needs "
                f"{tuple(self.node_emb.weight.shape)}"
            )
        with torch.no_grad():
            target = float(self.node_emb.weight.norm(dim=-1).mean()) if scale is None else scale
            current = float(vectors.norm(dim=-1).mean()) or 1.0
            self.node_emb.weight.copy_(vectors * (target / current))


class DistMult(pyg_kge.DistMult):
    r"""DistMult (Yang et al., 2015): ``score(h, r, t) = <e_h, w_r, e_t>``.

    Args:
        num_nodes: Number of entities ``N``.
        num_relations: Number of relations ``R`` (without inverses).
        hidden_channels: Embedding size ``d``.
        margin: Margin of the inherited margin-ranking ``loss``. (default: ``1.0``)
        inverse_relations: Learn an inverse per relation for head queries (without it
            DistMult is symmetric: head and tail queries share ``w_r``). (default: ``True``)
        dropout: Dropout on the query vector ``e_h * w_r`` while training. (default: ``0.0``)
        sparse: Sparse embedding gradients. (default: ``False``)

    Shapes:
        ``forward``: ``[k], [k], [k] -> [k]``; ``score_tails`` / ``score_heads``:
        ``[b], [b] -> [b, N]``.
    """

    def __init__(
        self,
        num_nodes: int,
        num_relations: int,
        hidden_channels: int,
        margin: float = 1.0,
        inverse_relations: bool = True,
        dropout: float = 0.0,
        sparse: bool = False,
    ) -> None:
        self.base_relations = num_relations
        self.inverse_relations = inverse_relations
        total = 2 * num_relations if inverse_relations else num_relations
        super().__init__(num_nodes, total, hidden_channels, margin, sparse)
        self.dropout = torch.nn.Dropout(dropout)

    def entity_vectors(self) -> Tensor:
        """The entity embeddings ``[N, d]``."""
        return self.node_emb.weight

    def score_tails(self, heads: Tensor, relations: Tensor) -> Tensor:
        """Scores ``[b, N]`` of ``(heads[i], relations[i], e)`` for every entity ``e``."""
        query = self.dropout(self.node_emb(heads) * self.rel_emb(relations))
        return query @ self.node_emb.weight.T

    def score_heads(self, relations: Tensor, tails: Tensor) -> Tensor:
        """Scores ``[b, N]`` of ``(e, relations[i], tails[i])`` for every entity ``e``."""
        if self.inverse_relations:
            relations = relations + self.base_relations
        return self.score_tails(tails, relations)
