"""The alignment methods: string similarity, LINE-BFS distance (paper eq. 7), and their mix.

Each method turns an :class:`~kg.update.alignment.task.AlignmentTask` into a ``[Q, C]``
similarity matrix in ``[0, 1]`` (higher: more alike; a query's own column is ``-inf``):

* ``string`` (the baseline): cosine of the character-trigram sets of the normalised names
  (layer suffix dropped, lower case, ``_`` / ``-`` as spaces, padded with a space).
* ``line-bfs``: ``1 - D / D_max`` with ``D`` the Euclidean distance of the LINE-BFS
  embeddings (:mod:`kg.embedding.line_bfs`, eq. 7) and ``D_max`` the largest possible one
  (``2 * sqrt(halves)``: each half is L2-normalised), so a threshold on the similarity is a
  threshold on the distance, the paper's decision rule.
* ``combined``: ``w * string + (1 - w) * line-bfs``, ``w`` chosen on validation data.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import torch
from torch import Tensor

from kg.embedding.line_bfs import LineBFSConfig, fit_line_bfs
from kg.update.alignment.task import AlignmentError, AlignmentTask, EncodedGraph

#: The method names, in report order.
METHODS: tuple[str, ...] = ("string", "line-bfs", "combined")
_SEPARATORS = re.compile(r"[_\-,\s]+")


def normalise_name(name: str) -> str:
    """``Bottled_Soy-Sauce.o`` -> ``bottled soy sauce`` (the text string similarity compares)."""
    base = name[:-2] if len(name) > 2 and name[-2] == "." else name
    return _SEPARATORS.sub(" ", base).strip().lower()


def trigrams(text: str) -> set[str]:
    """Character trigrams of ``" " + text + " "`` (a one-letter text still has some)."""
    padded = f" {text} "
    return {padded[i : i + 3] for i in range(max(1, len(padded) - 2))}


def string_similarity(queries: Sequence[str], candidates: Sequence[str]) -> Tensor:
    """``[Q, C]`` cosine of the trigram sets of the normalised texts (float64)."""
    vocab: dict[str, int] = {}

    def matrix(texts: Sequence[str]) -> sp.csr_matrix:
        rows, cols = [], []
        for r, text in enumerate(texts):
            for gram in trigrams(normalise_name(text)):
                rows.append(r)
                cols.append(vocab.setdefault(gram, len(vocab)))
        return sp.csr_matrix(
            (np.ones(len(rows)), (rows, cols)), shape=(len(texts), max(len(vocab), 1))
        )

    q = matrix(queries)
    c = matrix(candidates)
    q.resize(q.shape[0], len(vocab))
    c.resize(c.shape[0], len(vocab))
    inter = (q @ c.T).toarray()
    norm = np.sqrt(np.asarray(q.sum(1)).ravel())[:, None] * np.sqrt(np.asarray(c.sum(1)).ravel())
    return torch.from_numpy(inter / np.maximum(norm, 1e-12))


@dataclass
class Scores:
    """The similarities a method gave, and what it cost.

    Attributes:
        method: ``string``, ``line-bfs`` or ``combined``.
        similarity: ``[Q, C]`` float64 in ``[0, 1]``; ``-inf`` where the candidate is the
            query itself.
        d_max: For ``line-bfs``: the largest possible distance (similarity ``s`` is the
            distance ``(1 - s) * d_max``); else ``None``.
        stats: Seconds, LINE-BFS training statistics.
    """

    method: str
    similarity: Tensor
    d_max: float | None = None
    stats: dict[str, float] = field(default_factory=dict)


def _masked(task: AlignmentTask, sim: Tensor) -> Tensor:
    return sim.masked_fill(task.self_mask(), float("-inf"))


def string_scores(task: AlignmentTask) -> Scores:
    """The baseline: trigram cosine of the names' labels."""
    sim = string_similarity(
        [task.label(q) for q in task.queries], [task.label(c) for c in task.candidates]
    )
    return Scores("string", _masked(task, sim))


@dataclass(frozen=True)
class Embedding:
    """LINE-BFS vectors of a graph's entities, to score several tasks on one graph.

    Attributes:
        index: Entity name -> row of :attr:`vectors`.
        vectors: ``[N, dim]`` float64 embeddings.
        d_max: The largest possible Euclidean distance between two of them.
        stats: LINE-BFS training statistics.
    """

    index: dict[str, int]
    vectors: Tensor
    d_max: float
    stats: dict[str, float]


def fit_embedding(
    triples: Sequence[tuple[str, str, str]], config: LineBFSConfig | None = None, seed: int = 0
) -> Embedding:
    """Trains LINE-BFS on the graph of ``triples`` (relations are not used by LINE)."""
    config = config or LineBFSConfig()
    graph = EncodedGraph.from_triples(triples)
    if not graph.names:
        raise AlignmentError("LINE-BFS needs a graph with at least one triple")
    model, stats = fit_line_bfs(graph.edge_index, len(graph.names), config, seed=seed)
    vectors = model.embedding().double()
    halves = 2 if config.order == "both" else 1
    if config.normalize:
        d_max = 2.0 * math.sqrt(halves)
    else:
        d_max = float(torch.cdist(vectors, vectors).max())
    return Embedding(graph.index, vectors, d_max, dict(stats))


def line_bfs_scores(
    task: AlignmentTask,
    config: LineBFSConfig | None = None,
    seed: int = 0,
    missing: str = "error",
    embedding: Embedding | None = None,
) -> Scores:
    """LINE-BFS similarity ``1 - D / D_max`` of every query and candidate (eq. 7).

    Args:
        task: The task; its candidates must occur in its graph.
        config: LINE-BFS hyperparameters (default :class:`LineBFSConfig`).
        seed: Seed of LINE-BFS.
        missing: What to do with a query that has no edge (so no embedding): ``"error"``,
            or ``"zero"``: similarity 0 to every candidate (never aligned; its counterpart
            ranks in the middle of the ties). ``stats["no_embedding"]`` counts them.
        embedding: Vectors already trained on the task's graph (``config`` and ``seed``
            are then not used).

    Raises:
        AlignmentError: A candidate (or, with ``missing="error"``, a query) is not in the
            graph.
    """
    if missing not in ("error", "zero"):
        raise AlignmentError(f"missing must be 'error' or 'zero', got {missing!r}")
    embedding = embedding or fit_embedding(task.triples, config, seed)
    index = embedding.index
    lost = [c for c in task.candidates if c not in index]
    if lost:
        raise AlignmentError(
            f"{len(lost)} candidates are not in the graph LINE-BFS embeds (e.g. {lost[:3]})"
        )
    present = torch.tensor([q in index for q in task.queries])
    if missing == "error" and not bool(present.all()):
        lost = [q for q in task.queries if q not in index]
        raise AlignmentError(
            f"{len(lost)} queries are not in the graph LINE-BFS embeds (e.g. {lost[:3]}); "
            "add their triples to the task, pass missing='zero', or use string similarity"
        )
    q_ids = torch.tensor([index.get(q, 0) for q in task.queries], dtype=torch.long)
    c_ids = torch.tensor([index[c] for c in task.candidates], dtype=torch.long)
    dist = torch.cdist(embedding.vectors[q_ids], embedding.vectors[c_ids])
    sim = (1.0 - dist / embedding.d_max).clamp(0.0, 1.0)
    sim[~present] = 0.0
    stats = embedding.stats | {"no_embedding": float((~present).sum())}
    return Scores("line-bfs", _masked(task, sim), embedding.d_max, stats)


def combine(string: Scores, embedding: Scores, weight: float) -> Scores:
    """``weight * string + (1 - weight) * line-bfs`` (``weight`` in ``[0, 1]``)."""
    if not 0.0 <= weight <= 1.0:
        raise AlignmentError(f"combination weight must lie in [0, 1], got {weight}")
    if string.similarity.shape != embedding.similarity.shape:
        raise AlignmentError("the two score matrices belong to different tasks")
    masked = torch.isinf(string.similarity) | torch.isinf(embedding.similarity)
    a, b = (m.masked_fill(masked, 0.0) for m in (string.similarity, embedding.similarity))
    sim = (weight * a + (1.0 - weight) * b).masked_fill(masked, float("-inf"))
    return Scores("combined", sim, None, dict(embedding.stats) | {"weight": weight})
