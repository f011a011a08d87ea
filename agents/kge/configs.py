"""Typed hyperparameters of the link-prediction models (CleanRL-style dataclasses).

How each default was selected (never on test triples) is recorded in :data:`SELECTION`, which
the link-prediction benchmark copies into its reports:

* the model hyperparameters (size, learning rate, batch, label smoothing, dropout, early
  stopping's ``eval_every`` and ``patience``) were tuned by hand on the validation triples of
  the SkillKG paper split;
* the budgets are counted in epochs and edge samples, never in seconds, and were selected on
  validation triples by ``skillkg bench link-prediction-budget`` (its report:
  ``results/link_prediction/budget.json``);
* ``max_seconds`` is a safety net, about 10x the longest training expected, not a budget.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Literal

from kg.embedding.line_bfs import LineBFSConfig

__all__ = [
    "CONFIGS",
    "SELECTION",
    "DistMultConfig",
    "KGEConfig",
    "LineBFSTransEConfig",
    "RGCNConfig",
    "TransEConfig",
    "config_from_dict",
]


@dataclass
class KGEConfig:
    """Training hyperparameters shared by every model.

    Attributes:
        dim: Embedding size.
        epochs: The epoch budget: most passes over the training triples (early stopping
            usually ends training before it).
        batch_size: Triples per step (each gives a tail and a head query).
        lr: Adam learning rate.
        objective: ``"1-n"`` (cross-entropy over all entities) or ``"margin"`` (PyG's
            margin ranking over random negatives; not for ``rgcn``).
        label_smoothing: Label smoothing of the 1-N cross-entropy.
        margin: Margin of the ``"margin"`` objective.
        weight_decay: Adam L2 weight decay.
        reg: Weight of an N3 penalty on the batch's entity embeddings.
        inverse_relations: Learn an inverse relation for head queries.
        dedupe: Train on unique triples (else every line counts, repeats included).
        eval_every: Epochs between validations.
        patience: Validations without improvement before stopping.
        plateau_factor: Learning-rate factor after each validation without improvement.
        max_seconds: Safety net, not a budget: wall-clock seconds after which training stops
            (best state restored, ``History.stopped == "time"``, reported by the benchmark);
            ``None``: no limit. About 10x the longest expected training.
        num_threads: Torch threads while training (tiny ops are slower on more threads).
        progress: Show a tqdm progress bar.
    """

    dim: int = 200
    epochs: int = 250  # selected on validation (SELECTION); each model sets its own
    batch_size: int = 256
    lr: float = 0.01
    objective: Literal["1-n", "margin"] = "1-n"
    label_smoothing: float = 0.02
    margin: float = 1.0
    weight_decay: float = 0.0
    reg: float = 0.0
    inverse_relations: bool = True
    dedupe: bool = False
    eval_every: int = 5
    patience: int = 6
    plateau_factor: float = 1.0
    max_seconds: float | None = 7200.0
    num_threads: int = 1
    progress: bool = False

    def __post_init__(self) -> None:
        for name in ("dim", "epochs", "batch_size", "eval_every", "patience", "num_threads"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        if self.objective not in ("1-n", "margin"):
            raise ValueError(f"objective must be '1-n' or 'margin', got {self.objective!r}")
        if not 0.0 < self.plateau_factor <= 1.0:
            raise ValueError(f"plateau_factor must lie in (0, 1], got {self.plateau_factor}")
        if self.max_seconds is not None and not self.max_seconds > 0:
            raise ValueError(f"max_seconds must be > 0 or None, got {self.max_seconds}")
        if not 0.0 <= self.label_smoothing < 1.0:
            raise ValueError(f"label_smoothing must lie in [0, 1), got {self.label_smoothing}")


@dataclass
class TransEConfig(KGEConfig):
    """TransE hyperparameters.

    ``p_norm`` is the distance order; ``normalize`` projects entities to the unit sphere;
    ``squared`` trains and scores with ``||.||_p^p`` (the same ranking as the plain distance).
    """

    dim: int = 100
    epochs: int = 250  # validation runs' latest best epoch: 185 (SELECTION)
    p_norm: float = 2.0
    normalize: bool = False
    squared: bool = False


@dataclass
class DistMultConfig(KGEConfig):
    """DistMult: ``dropout`` on the query vector."""

    epochs: int = 150  # validation runs' latest best epoch: 120 (SELECTION)
    lr: float = 3e-3
    label_smoothing: float = 0.1
    dropout: float = 0.0


@dataclass
class RGCNConfig(KGEConfig):
    """R-GCN encoder (basis decomposition) + DistMult decoder."""

    dim: int = 100
    epochs: int = 200  # validation runs' latest best epoch: 140 (SELECTION)
    batch_size: int = 1024
    eval_every: int = 10
    patience: int = 3
    num_bases: int = 4
    num_layers: int = 2
    dropout: float = 0.2
    edge_dropout: float = 0.0


@dataclass
class LineBFSTransEConfig(TransEConfig):
    """LINE-BFS pretraining, then TransE with 1-N cross-entropy (paper section 5.2).

    Attributes:
        line: LINE-BFS hyperparameters (its ``dim`` is ignored: the TransE ``dim`` is used);
            the pretraining budget ``line.samples`` is 250,000 edge samples, selected on
            validation (:data:`SELECTION`; :class:`~kg.embedding.line_bfs.LineBFSConfig`'s
            own default, used by entity alignment, is unchanged).
        init_scale: Mean norm of the initial entity vectors; default: TransE's init.
    """

    epochs: int = 200  # validation runs' latest best epoch: 145 (SELECTION)
    line: LineBFSConfig = field(default_factory=lambda: LineBFSConfig(samples=250_000))
    init_scale: float | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        if isinstance(self.line, dict):
            self.line = LineBFSConfig(**self.line)


#: The command that selected the budgets, and its report.
BUDGET_COMMAND = (
    "skillkg bench link-prediction-budget --splits make-drink,paper --seeds 3 --max-epochs 1000 "
    "--line-samples 250000,500000,1000000,2000000 (report: results/link_prediction/budget.json)"
)

_EPOCHS_RULE = (
    "epochs: the smallest multiple of 50 >= 1.25 x the latest best-validation epoch of 6 "
    "validation runs (3 seeds on each of the make-drink and paper splits, at most 1000 epochs, "
    "every one ended by early stopping)"
)

#: How the defaults were selected, per model (``"*"``: the rule shared by every model).
SELECTION: dict[str, str] = {
    "hyperparameters": "dim, lr, batch_size, label_smoothing, dropout, eval_every and patience "
    "tuned by hand on the validation triples of the SkillKG paper split (never on test)",
    "*": f"{_EPOCHS_RULE}; early stopping on valid MRR (eval_every, patience) usually ends "
    f"training first; selected by {BUDGET_COMMAND}",
    "transe": f"epochs 250 (latest best epoch 185); {_EPOCHS_RULE}; selected by {BUDGET_COMMAND}",
    "distmult": f"epochs 150 (latest best epoch 120); {_EPOCHS_RULE}; selected by {BUDGET_COMMAND}",
    "rgcn": f"epochs 200 (latest best epoch 140); {_EPOCHS_RULE}; selected by {BUDGET_COMMAND}",
    "line-bfs": "line.samples 250,000: the smallest LINE-BFS pretraining budget whose "
    "validation MRR (mean over the make-drink and paper splits, 3 seeds) is within 0.002 of "
    "the best of 250k/500k/1M/2M (250k: 0.6103, 500k: 0.6066, 1M: 0.6016, 2M: 0.6023); "
    f"epochs 200 (latest best epoch 145 at 250k); {_EPOCHS_RULE}; selected by {BUDGET_COMMAND}",
}

#: Model name -> its config class.
CONFIGS: dict[str, type[KGEConfig]] = {
    "transe": TransEConfig,
    "distmult": DistMultConfig,
    "rgcn": RGCNConfig,
    "line-bfs": LineBFSTransEConfig,
}


def config_from_dict(name: str, values: dict[str, object]) -> KGEConfig:
    """Rebuild a model's config from :func:`dataclasses.asdict` output.

    Raises:
        ValueError: On an unknown model or an unknown field.
    """
    if name not in CONFIGS:
        raise ValueError(f"unknown model {name!r}; known: {', '.join(CONFIGS)}")
    cls = CONFIGS[name]
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ValueError(f"unknown {cls.__name__} field(s): {', '.join(unknown)}")
    return cls(**values)
