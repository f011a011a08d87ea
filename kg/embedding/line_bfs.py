"""LINE-BFS: LINE embeddings over breadth-first neighbourhoods (paper, section 5.1, eqs. 2-7).

The context of an entity ``e_i`` is every entity ``e_j`` within ``depth`` hops of it in the
(by default undirected) graph, reached first at hop ``h``, with weight

    ``w_ij = d_i * P^h[i, j] / h``,  ``P = D^-1 A``,

``A`` the (multi-)edge-weight adjacency and ``d_i`` the weighted degree. At hop 1 this is the
edge weight ``A_ij``; farther contexts are damped by the degrees of the entities on the way
(a hub does not make everything a context of everything) and divided by the hop. Each entity's
context mass per hop is at most ``d_i``, so sampling context pairs in proportion to ``w_ij``
optimises eq. 5 with ``lambda_i = d_i`` and ``p_hat(e_j | e_i) = w_ij / d_i`` (eq. 4).

Both LINE proximities are trained with negative sampling (eq. 6): ``K`` negatives per pair
from the ``degree^0.75`` distribution, loss ``-log s(v_j.v_i) - sum_K log s(-v_n.v_i)``:
first order on one table of vectors, second order with separate context vectors. Groups of
``share`` consecutive pairs of a batch share their ``K`` negatives (each pair still meets ``K``
draws from ``P_n``), which makes a step several times cheaper than one draw per pair. The
embedding of an entity is the concatenation of its two L2-normalised halves; similar
entities are those at a small Euclidean distance (eq. 7, :meth:`LineBFS.align`).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse as sp
import torch
import torch.nn.functional as F  # noqa: N812 - the PyTorch convention
from torch import Tensor

__all__ = [
    "CdfSampler",
    "LineBFS",
    "LineBFSConfig",
    "bfs_contexts",
    "fit_line_bfs",
    "negative_sampler",
]


@dataclass
class LineBFSConfig:
    """Hyperparameters of LINE-BFS.

    Attributes:
        dim: Embedding size (split in two halves for ``order="both"``).
        depth: BFS depth ``k`` of the contexts.
        order: ``"first"``, ``"second"`` or ``"both"`` proximities.
        directed: Follow edges only head -> tail; default: both ways.
        negatives: Negatives ``K`` per context pair.
        share: Consecutive pairs of a batch sharing one draw of ``K`` negatives (1: none).
        batch_size: Context pairs per step (a multiple of ``share``).
        samples: Context pairs sampled in all (edge samples).
        lr: Adam learning rate.
        normalize: L2-normalise each half of :meth:`LineBFS.embedding`.
    """

    dim: int = 128
    depth: int = 2
    order: Literal["first", "second", "both"] = "both"
    directed: bool = False
    negatives: int = 5
    share: int = 128
    batch_size: int = 16384
    samples: int = 1_000_000
    lr: float = 0.02
    normalize: bool = True


def bfs_contexts(
    edge_index: Tensor,
    num_nodes: int,
    depth: int = 2,
    edge_weight: Tensor | None = None,
    directed: bool = False,
) -> tuple[Tensor, Tensor, Tensor, Tensor]:
    """Context pairs of every entity's BFS neighbourhood up to ``depth`` hops.

    Args:
        edge_index: ``[2, E]`` head and tail ids.
        num_nodes: Number of entities ``N``.
        depth: BFS depth ``k >= 1``.
        edge_weight: ``[E]`` positive edge weights; default 1 (parallel edges add up).
        directed: Follow edges only from head to tail.

    Returns:
        ``(src, dst, weight, hop)``, each ``[P]``: ``dst`` is reached from ``src`` first at
        ``hop`` with weight ``d_src * P^hop[src, dst] / hop`` (sorted by ``src``, ``dst``).
    """
    if depth < 1:
        raise ValueError(f"depth must be >= 1, got {depth}")
    heads, tails = edge_index.cpu().numpy()
    w = np.ones(heads.size) if edge_weight is None else edge_weight.cpu().double().numpy()
    if not directed:
        heads, tails, w = np.r_[heads, tails], np.r_[tails, heads], np.r_[w, w]
    keep = heads != tails
    adj = sp.csr_matrix((w[keep], (heads[keep], tails[keep])), shape=(num_nodes, num_nodes))
    adj.sum_duplicates()
    degree = np.asarray(adj.sum(1)).ravel()
    trans = sp.diags(1.0 / np.maximum(degree, 1e-12)) @ adj
    reached = np.arange(num_nodes, dtype=np.int64) * (num_nodes + 1)  # keys i * N + j, sorted
    walk, out = trans, []
    for hop in range(1, depth + 1):
        coo = walk.tocoo()
        keys = coo.row.astype(np.int64) * num_nodes + coo.col
        new = ~np.isin(keys, reached, assume_unique=False)
        rows, cols = coo.row[new].astype(np.int64), coo.col[new].astype(np.int64)
        out.append((rows, cols, degree[rows] * coo.data[new] / hop, np.full(rows.size, hop)))
        reached = np.union1d(reached, keys[new])
        if hop < depth:
            walk = walk @ trans
    src, dst, weight, hops = (np.concatenate(part) for part in zip(*out, strict=True))
    order = np.lexsort((dst, src))
    return tuple(torch.from_numpy(a[order]) for a in (src, dst, weight, hops))  # type: ignore[return-value]


class CdfSampler:
    """Draws ids in proportion to non-negative weights (inverse CDF, ``O(log n)`` per draw).

    Args:
        weights: ``[n]`` non-negative weights, not all zero.
    """

    def __init__(self, weights: Tensor) -> None:
        weights = weights.double()
        if weights.numel() == 0 or bool((weights < 0).any()) or float(weights.sum()) <= 0:
            raise ValueError("sampling weights must be non-negative with a positive sum")
        self.probs = weights / weights.sum()
        self.cdf = torch.cumsum(self.probs, 0)
        self.cdf[-1] = 1.0

    def sample(self, shape: tuple[int, ...], generator: torch.Generator) -> Tensor:
        """Return ``shape`` long ids drawn with replacement."""
        u = torch.rand(shape, generator=generator, dtype=torch.float64)
        return torch.searchsorted(self.cdf, u, right=True).clamp_max(self.cdf.numel() - 1)


class LineBFS(torch.nn.Module):
    r"""First- and second-order LINE vectors with negative-sampling scores (eq. 6).

    Args:
        num_nodes: Number of entities ``N``.
        dim: Total embedding size (halved between the two orders for ``order="both"``).
        order: ``"first"``, ``"second"`` or ``"both"``.
        normalize: L2-normalise each half of :meth:`embedding`.
        names: Entity names (for :meth:`align`); default: ids.

    Shapes:
        ``loss(src [B], dst [B], neg [G, K]) -> []``; ``embedding() -> [N, dim]``.
    """

    def __init__(
        self,
        num_nodes: int,
        dim: int = 128,
        order: str = "both",
        normalize: bool = True,
        names: Sequence[str] | None = None,
    ) -> None:
        super().__init__()
        if order not in ("first", "second", "both"):
            raise ValueError(f"order must be 'first', 'second' or 'both', got {order!r}")
        if names is not None and len(names) != num_nodes:
            raise ValueError(f"{len(names)} names for {num_nodes} entities")
        self.order, self.normalize = order, normalize
        self.names = tuple(names) if names is not None else None
        first = dim // 2 if order == "both" else (dim if order == "first" else 0)
        second = dim - first
        bound = 0.5 / max(dim, 1)
        self.first = torch.nn.Parameter(torch.empty(num_nodes, first).uniform_(-bound, bound))
        self.second = torch.nn.Parameter(torch.empty(num_nodes, second).uniform_(-bound, bound))
        self.context = torch.nn.Parameter(torch.zeros(num_nodes, second))

    def loss(self, src: Tensor, dst: Tensor, neg: Tensor) -> Tensor:
        """Negative-sampling loss of eq. 6, averaged over the ``B`` context pairs.

        Args:
            src: ``[B]`` entities ``e_i``.
            dst: ``[B]`` their sampled contexts ``e_j``.
            neg: ``[G, K]`` negatives; the pairs form ``G`` equal consecutive groups (``G``
                divides ``B``) and the pairs of group ``g`` share the ``K`` negatives
                ``neg[g]`` (``G = B``: one set per pair). Sharing keeps ``K`` negatives per
                pair and makes a step several times cheaper.
        """
        groups = neg.shape[0]
        if src.numel() % groups:
            raise ValueError(f"{groups} negative groups do not divide {src.numel()} pairs")
        total = src.new_zeros((), dtype=self.first.dtype)
        for vertex, context in ((self.first, self.first), (self.second, self.context)):
            if not vertex.shape[1]:
                continue
            u = F.embedding(src, vertex)
            pos = (u * F.embedding(dst, context)).sum(-1)
            negs = torch.bmm(u.view(groups, -1, u.shape[1]), F.embedding(neg, context).mT)
            total = total - F.logsigmoid(pos).mean() - F.logsigmoid(-negs).sum(-1).mean()
        return total

    @torch.no_grad()
    def accumulate_grad(self, src: Tensor, dst: Tensor, neg: Tensor) -> Tensor:
        """Set ``.grad`` of every parameter to the analytic gradient of :meth:`loss`.

        The same gradient autograd gives, written out (``d/ds -log s(s) = s(s) - 1``): about
        twice as fast, since no graph is built and no gather is repeated. Arguments as
        :meth:`loss`.

        Returns:
            The loss value (a scalar tensor without graph).
        """
        groups, size = neg.shape[0], src.numel()
        if size % groups:
            raise ValueError(f"{groups} negative groups do not divide {size} pairs")
        params = (self.first, self.second, self.context)
        grads = [torch.zeros_like(p) for p in params]
        total = src.new_zeros((), dtype=self.first.dtype)
        for vi, ci in ((0, 0), (1, 2)):
            vertex, context = params[vi], params[ci]
            if not vertex.shape[1]:
                continue
            u, c = vertex.index_select(0, src), context.index_select(0, dst)
            n = context.index_select(0, neg.reshape(-1)).view(groups, neg.shape[1], -1)
            pos = torch.einsum("bd,bd->b", u, c)
            u3 = u.view(groups, size // groups, -1)
            negs = torch.bmm(u3, n.mT)  # [G, B / G, K]
            total -= F.logsigmoid(pos).mean() + F.logsigmoid(-negs).sum(-1).mean()
            g_pos = (torch.sigmoid(pos) - 1.0) / size
            g_neg = torch.sigmoid(negs) / size
            g_u = torch.baddbmm((g_pos[:, None] * c).view_as(u3), g_neg, n).view_as(u)
            grads[vi].index_add_(0, src, g_u)
            grads[ci].index_add_(0, dst, g_pos[:, None] * u)
            grads[ci].index_add_(0, neg.reshape(-1), torch.bmm(g_neg.mT, u3).flatten(0, 1))
        for param, grad in zip(params, grads, strict=True):
            param.grad = grad
        return total

    def embedding(self) -> Tensor:
        """Entity embeddings ``[N, dim]``: the (normalised) first- and second-order halves."""
        halves = [h for h in (self.first, self.second) if h.shape[1]]
        if self.normalize:
            halves = [F.normalize(h, dim=-1) for h in halves]
        return torch.cat(halves, dim=-1).detach()

    def distance(self, i: Tensor, j: Tensor) -> Tensor:
        """Euclidean distances (eq. 7) between the embeddings of ``i[k]`` and ``j[k]``."""
        emb = self.embedding()
        return (emb[i] - emb[j]).norm(dim=-1)

    def align(self, threshold: float) -> list[tuple[str | int, str | int, float]]:
        """Entity pairs whose embeddings lie closer than ``threshold`` (eq. 7).

        Returns:
            ``(e_i, e_j, distance)`` with ``e_i < e_j`` by id, nearest first; entities are
            named when the model has names, else ids.
        """
        emb = self.embedding()
        dist = torch.cdist(emb, emb)
        i, j = torch.triu_indices(emb.shape[0], emb.shape[0], offset=1)
        d = dist[i, j]
        keep = d < threshold
        i, j, d = i[keep], j[keep], d[keep]
        order = torch.argsort(d, stable=True)
        label = self.names.__getitem__ if self.names is not None else int
        return [(label(int(i[k])), label(int(j[k])), float(d[k])) for k in order.tolist()]


def negative_sampler(edge_index: Tensor, num_nodes: int, power: float = 0.75) -> CdfSampler:
    """The noise distribution ``P_n(v) ~ d_v^power`` of eq. 6 (``d_v``: edges at ``v``)."""
    degree = torch.bincount(edge_index.reshape(-1).cpu(), minlength=num_nodes).double()
    return CdfSampler(degree.pow(power))


def fit_line_bfs(
    edge_index: Tensor,
    num_nodes: int,
    config: LineBFSConfig | None = None,
    seed: int = 0,
    names: Sequence[str] | None = None,
    edge_weight: Tensor | None = None,
) -> tuple[LineBFS, dict[str, float]]:
    """Train LINE-BFS on a graph.

    Args:
        edge_index: ``[2, E]`` head and tail ids.
        num_nodes: Number of entities.
        config: Hyperparameters (default :class:`LineBFSConfig`).
        seed: Seed of the initialisation and of all sampling.
        names: Entity names for :meth:`LineBFS.align`.
        edge_weight: ``[E]`` edge weights (default 1).

    Returns:
        The model and statistics: ``pairs`` (context pairs), ``samples``, ``seconds`` and
        ``samples_per_s`` (edge samples per second of the optimisation loop).
    """
    config = config or LineBFSConfig()
    if edge_index.numel() == 0:
        raise ValueError("LINE-BFS needs at least one edge")
    src, dst, weight, _ = bfs_contexts(
        edge_index, num_nodes, config.depth, edge_weight, config.directed
    )
    pair_sampler, negatives = CdfSampler(weight), negative_sampler(edge_index, num_nodes)
    generator = torch.Generator().manual_seed(seed)
    torch.manual_seed(seed)
    model = LineBFS(num_nodes, config.dim, config.order, config.normalize, names)
    optimizer = torch.optim.Adam(model.parameters(), lr=config.lr)
    if config.batch_size % config.share:
        raise ValueError(
            f"batch_size {config.batch_size} is not a multiple of share {config.share}"
        )
    groups = config.batch_size // config.share
    steps = max(1, -(-config.samples // config.batch_size))
    start = time.perf_counter()
    for _ in range(steps):
        pick = pair_sampler.sample((config.batch_size,), generator)
        neg = negatives.sample((groups, config.negatives), generator)
        model.accumulate_grad(src[pick], dst[pick], neg)
        optimizer.step()
    seconds = time.perf_counter() - start
    samples = steps * config.batch_size
    stats = {
        "pairs": float(src.numel()),
        "samples": float(samples),
        "seconds": seconds,
        "samples_per_s": samples / max(seconds, 1e-9),
    }
    return model, stats
