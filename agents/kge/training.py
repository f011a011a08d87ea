"""Train a link-prediction model on id triples: :func:`train_kge`, checkpoints.

One trainer for every model: seeded mini-batches, Adam, and either the 1-N cross-entropy
("1vsAll": a softmax over all tails of ``(h, r, ?)`` and over all heads of ``(?, r, t)``,
with label smoothing) or PyG's margin-ranking loss over random negatives.

Budgets are counted in epochs, never in seconds, so a seed's model does not depend on the
machine's speed or load (it repeats to the bit wherever the math library takes the same code
path; matrix products may differ in the last bits between CPU types, which early stopping can
amplify): training runs at most ``config.epochs`` epochs; every ``eval_every`` epochs the
caller's ``validate(model) -> float`` (a validation MRR, e.g.
:meth:`kg.evaluation.ranking.RankingEvaluator.mrr`) is called, training stops after
``patience`` evaluations without improvement, and the best state is restored.
``config.max_seconds`` is only a safety net against a run gone wrong: when it fires the
history says so (``stopped == "time"``) and the result depends on the machine.
:func:`split_validation` holds out the triples early stopping validates on when no validation
split is given (the embedding agents use it on a knowledge base's triples).

Example:
    >>> import torch
    >>> from agents.kge import DistMultConfig
    >>> triples = torch.tensor([[0, 0, 1], [1, 0, 2], [2, 0, 0]])
    >>> model, history = train_kge("distmult", triples, 3, 1, DistMultConfig(epochs=2))
    >>> model.score_tails(torch.tensor([0]), torch.tensor([0])).shape
    torch.Size([1, 3])
"""

from __future__ import annotations

import copy
import dataclasses
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import torch
import torch.nn.functional as F  # noqa: N812 - the PyTorch convention
from torch import Tensor
from tqdm.auto import tqdm

from agents.kge.configs import CONFIGS, KGEConfig, RGCNConfig, config_from_dict
from agents.kge.models import DistMult, TransE
from agents.kge.rgcn import RGCN
from kg.embedding.line_bfs import fit_line_bfs
from kg.evaluation.triples import check_triples

__all__ = [
    "MODELS",
    "EpochRecord",
    "History",
    "build_model",
    "load_checkpoint",
    "save_checkpoint",
    "split_validation",
    "train_kge",
]

#: Names of the models :func:`train_kge` trains.
MODELS: tuple[str, ...] = tuple(CONFIGS)
CHECKPOINT_FORMAT = "skillkg-kge/1"


@dataclass
class EpochRecord:
    """One evaluated point of training: epoch, mean loss since the last record, valid MRR."""

    epoch: int
    loss: float
    valid_mrr: float | None
    seconds: float


@dataclass
class History:
    """What happened during training.

    Attributes:
        records: One record every ``eval_every`` epochs (and at the end).
        best_epoch: Epoch of the restored state (the last one without ``validate``).
        best_valid_mrr: Its validation MRR (None without ``validate``).
        seconds: Wall time of the whole call, pretraining included (the only field that
            depends on the machine, with ``records[i].seconds`` and ``pretrain["seconds"]``).
        stopped: Why training ended: ``"epochs"`` (the epoch budget), ``"patience"`` (early
            stopping) or ``"time"`` (the ``max_seconds`` safety net fired: the result then
            depends on the machine's speed).
        pretrain: Statistics of the LINE-BFS pretraining (``line-bfs`` only).
    """

    records: list[EpochRecord] = field(default_factory=list)
    best_epoch: int = 0
    best_valid_mrr: float | None = None
    seconds: float = 0.0
    stopped: str = "epochs"
    pretrain: dict[str, float] = field(default_factory=dict)

    @property
    def epochs_run(self) -> int:
        """Epochs trained (the last record is always the last epoch)."""
        return self.records[-1].epoch if self.records else 0

    def as_dict(self) -> dict[str, object]:
        """A JSON-serialisable form."""
        return asdict(self)


def build_model(
    name: str, num_entities: int, num_relations: int, config: KGEConfig, graph: Tensor | None = None
) -> torch.nn.Module:
    """Create an untrained model (no pretraining) from its config.

    Args:
        name: One of :data:`MODELS`.
        num_entities: Number of entities.
        num_relations: Number of relations.
        config: The model's config.
        graph: ``[E, 3]`` triples of the message graph (``rgcn`` only).
    """
    if name in ("transe", "line-bfs"):
        return TransE(num_entities, num_relations, config.dim, config.margin, config.p_norm,
                      config.normalize, config.inverse_relations, config.squared)  # fmt: skip
    if name == "distmult":
        return DistMult(num_entities, num_relations, config.dim, config.margin,
                        config.inverse_relations, config.dropout)  # fmt: skip
    if name == "rgcn":
        if graph is None:
            raise ValueError("rgcn needs the training graph (graph=[E, 3] triples)")
        assert isinstance(config, RGCNConfig)
        return RGCN(num_entities, num_relations, graph[:, [0, 2]].T, graph[:, 1], config.dim,
                    config.num_bases, config.num_layers, config.dropout, config.edge_dropout,
                    config.inverse_relations)  # fmt: skip
    raise ValueError(f"unknown model {name!r}; known: {', '.join(MODELS)}")


def _one_to_n_loss(model: torch.nn.Module, batch: Tensor, smoothing: float) -> Tensor:
    """Cross-entropy over all tails and over all heads of the batch's triples."""
    h, r, t = batch.unbind(1)
    if isinstance(model, RGCN):
        z = model.encode()
        tails, heads = model.score_tails(h, r, z), model.score_heads(r, t, z)
    else:
        tails, heads = model.score_tails(h, r), model.score_heads(r, t)
    return F.cross_entropy(tails, t, label_smoothing=smoothing) + F.cross_entropy(
        heads, h, label_smoothing=smoothing
    )


def _batch_loss(model: torch.nn.Module, batch: Tensor, config: KGEConfig) -> Tensor:
    if config.objective == "1-n":
        loss = _one_to_n_loss(model, batch, config.label_smoothing)
    elif config.objective == "margin":
        if isinstance(model, RGCN):
            raise ValueError("rgcn trains with objective '1-n' only")
        loss = model.loss(*batch.unbind(1))
    else:
        raise ValueError(f"unknown objective {config.objective!r}; use '1-n' or 'margin'")
    if config.reg > 0:  # N3-style penalty on the batch's embeddings
        emb = model.node_emb(batch[:, [0, 2]])
        loss = loss + config.reg * emb.abs().pow(3).sum(-1).mean()
    return loss


def train_kge(
    name: str,
    train: Tensor,
    num_entities: int,
    num_relations: int,
    config: KGEConfig | None = None,
    validate: Callable[[torch.nn.Module], float] | None = None,
    seed: int = 0,
) -> tuple[torch.nn.Module, History]:
    """Train a link-prediction model on id triples.

    Args:
        name: ``"transe"``, ``"distmult"``, ``"rgcn"`` or ``"line-bfs"`` (LINE-BFS
            embeddings of the training graph initialise a TransE trained with 1-N
            cross-entropy, paper section 5.2).
        train: ``[n, 3]`` long ``(h, r, t)`` training ids.
        num_entities: Number of entities (ids ``[0, num_entities)``).
        num_relations: Number of relations (ids ``[0, num_relations)``).
        config: Hyperparameters; default ``CONFIGS[name]()``.
        validate: ``validate(model) -> float``, higher is better (e.g. the filtered valid
            MRR); called in eval mode without gradients every ``config.eval_every`` epochs.
            Without it the last state is kept.
        seed: Seed of the initialisation, batching, negatives and dropout.

    Returns:
        The trained model (eval mode, best validated state) and its :class:`History`.

    Raises:
        ValueError: On an unknown name, empty or out-of-range triples, or a bad config.
    """
    if name not in CONFIGS:
        raise ValueError(f"unknown model {name!r}; known: {', '.join(MODELS)}")
    config = config if config is not None else CONFIGS[name]()
    if not isinstance(config, CONFIGS[name]):
        raise ValueError(f"{name} needs a {CONFIGS[name].__name__}, got {type(config).__name__}")
    train = check_triples(train, "train", num_entities, False, num_relations)
    if config.dedupe:
        train = torch.unique(train, dim=0)
    threads = torch.get_num_threads()
    torch.set_num_threads(config.num_threads)
    try:
        return _train(name, train, num_entities, num_relations, config, validate, seed)
    finally:
        torch.set_num_threads(threads)


def _train(
    name: str,
    train: Tensor,
    num_entities: int,
    num_relations: int,
    config: KGEConfig,
    validate: Callable[[torch.nn.Module], float] | None,
    seed: int,
) -> tuple[torch.nn.Module, History]:
    start = time.perf_counter()
    torch.manual_seed(seed)
    generator = torch.Generator().manual_seed(seed)
    history = History()
    model = build_model(name, num_entities, num_relations, config, graph=train)
    if name == "line-bfs":
        line_config = dataclasses.replace(config.line, dim=config.dim)
        line, history.pretrain = fit_line_bfs(train[:, [0, 2]].T, num_entities, line_config, seed)
        model.init_entities(line.embedding(), scale=config.init_scale)
    optimizer = torch.optim.Adam(model.parameters(), lr=config.lr, weight_decay=config.weight_decay)
    best_state, best, since_best, losses = None, float("-inf"), 0, []
    bar = tqdm(range(1, config.epochs + 1), desc=name, disable=not config.progress, leave=False)
    epoch = 0
    for epoch in bar:
        model.train()
        order = torch.randperm(train.shape[0], generator=generator)
        for begin in range(0, order.numel(), config.batch_size):
            optimizer.zero_grad(set_to_none=True)
            loss = _batch_loss(model, train[order[begin : begin + config.batch_size]], config)
            loss.backward()
            optimizer.step()
            losses.append(float(loss.detach()))
        limit = config.max_seconds  # the safety net, never the budget
        out_of_time = limit is not None and time.perf_counter() - start > limit
        if epoch % config.eval_every and epoch != config.epochs and not out_of_time:
            continue
        model.eval()
        mrr = None
        if validate is not None:
            with torch.no_grad():
                mrr = float(validate(model))
        elapsed = time.perf_counter() - start
        mean_loss = sum(losses) / len(losses) if losses else float("nan")
        history.records.append(EpochRecord(epoch, mean_loss, mrr, elapsed))
        losses = []
        bar.set_postfix(loss=f"{history.records[-1].loss:.4f}", mrr=mrr)
        if mrr is not None and mrr > best:
            best, since_best, history.best_epoch = mrr, 0, epoch
            best_state = copy.deepcopy(model.state_dict())
        elif mrr is not None:
            since_best += 1
            for group in optimizer.param_groups:  # reduce the learning rate on a plateau
                group["lr"] *= config.plateau_factor
        if out_of_time:
            history.stopped = "time"
            break
        if mrr is not None and since_best >= config.patience:
            history.stopped = "patience"
            break
    bar.close()
    if best_state is not None:
        model.load_state_dict(best_state)
        history.best_valid_mrr = best
    else:
        history.best_epoch = epoch
    model.eval()
    history.seconds = time.perf_counter() - start
    return model, history


def split_validation(
    triples: Tensor, fraction: float, seed: int = 0, min_train: int = 1
) -> tuple[Tensor, Tensor]:
    """Hold out a random ``fraction`` of the unique triples for early stopping.

    Triples whose head or tail would no longer appear in the training part are kept in it,
    so the held-out triples only use entities the model learns.

    Args:
        triples: ``[n, 3]`` triples.
        fraction: Share of unique triples to hold out, in ``[0, 1)``.
        seed: Seed of the choice.
        min_train: Fewest training triples to keep.

    Returns:
        ``(train, valid)`` long tensors.
    """
    if not 0.0 <= fraction < 1.0:
        raise ValueError(f"the validation fraction must lie in [0, 1), got {fraction}")
    triples = torch.unique(triples.long(), dim=0)
    order = torch.randperm(triples.shape[0], generator=torch.Generator().manual_seed(seed))
    wanted = min(round(fraction * triples.shape[0]), triples.shape[0] - min_train)
    if wanted <= 0:
        return triples, triples.new_zeros(0, 3)
    counts = torch.bincount(triples[:, [0, 2]].flatten())
    counts = counts.tolist()
    held, rows = torch.zeros(triples.shape[0], dtype=torch.bool), triples.tolist()
    taken = 0
    for index in order.tolist():
        h, _, t = rows[index]
        if counts[h] > 1 and counts[t] > 1 and (h != t or counts[h] > 2):
            held[index] = True
            counts[h] -= 1
            counts[t] -= 1
            taken += 1
            if taken >= wanted:
                break
    return triples[~held], triples[held]


def save_checkpoint(
    path: str | Path,
    model: torch.nn.Module,
    name: str,
    config: KGEConfig,
    entity_names: Sequence[str] | None = None,
    relation_names: Sequence[str] | None = None,
    history: History | None = None,
) -> Path:
    """Save a model with everything needed to rebuild it, in one ``.pt`` file.

    The file holds the format tag, model name, config (as a dict), ``state_dict``, the
    entity and relation names (id order) and the history.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": CHECKPOINT_FORMAT,
        "name": name,
        "config": asdict(config),
        "state_dict": model.state_dict(),
        "num_entities": int(model.num_nodes),
        "num_relations": int(model.base_relations),
        "entity_names": list(entity_names) if entity_names is not None else None,
        "relation_names": list(relation_names) if relation_names is not None else None,
        "history": history.as_dict() if history is not None else None,
    }
    tmp = path.with_name(path.name + ".tmp")
    torch.save(payload, tmp)
    tmp.replace(path)
    return path


def load_checkpoint(path: str | Path) -> tuple[torch.nn.Module, dict[str, object]]:
    """Load a checkpoint written by :func:`save_checkpoint`.

    Returns:
        The model (eval mode) and the checkpoint's other fields (``config`` rebuilt as its
        dataclass).

    Raises:
        ValueError: If the file is not such a checkpoint.
    """
    payload = torch.load(Path(path), map_location="cpu", weights_only=False)
    if not isinstance(payload, dict) or payload.get("format") != CHECKPOINT_FORMAT:
        raise ValueError(f"{path} is not a {CHECKPOINT_FORMAT} checkpoint")
    name, state = payload["name"], payload["state_dict"]
    config = config_from_dict(name, payload["config"])
    graph = None
    if name == "rgcn":
        graph = torch.stack([state["edge_index"][0], state["edge_type"], state["edge_index"][1]], 1)
    model = build_model(name, payload["num_entities"], payload["num_relations"], config, graph)
    model.load_state_dict(state)
    model.eval()
    info = {k: v for k, v in payload.items() if k != "state_dict"}
    info["config"] = config
    return model, info
