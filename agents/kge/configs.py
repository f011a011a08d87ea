"""Typed hyperparameters of the link-prediction models (CleanRL-style dataclasses).

The defaults are tuned on the validation triples of the SkillKG paper split for about 60 s
of training per seed on two CPU cores.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Literal

from kg.embedding.line_bfs import LineBFSConfig

__all__ = [
    "CONFIGS",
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
        epochs: Most passes over the training triples.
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
        time_budget: Seconds of training after which it stops (best state restored).
        num_threads: Torch threads while training (tiny ops are slower on more threads).
        progress: Show a tqdm progress bar.
    """

    dim: int = 200
    epochs: int = 1000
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
    time_budget: float = 55.0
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
        if not 0.0 <= self.label_smoothing < 1.0:
            raise ValueError(f"label_smoothing must lie in [0, 1), got {self.label_smoothing}")


@dataclass
class TransEConfig(KGEConfig):
    """TransE hyperparameters.

    ``p_norm`` is the distance order; ``normalize`` projects entities to the unit sphere;
    ``squared`` trains and scores with ``||.||_p^p`` (the same ranking as the plain distance).
    """

    dim: int = 100
    p_norm: float = 2.0
    normalize: bool = False
    squared: bool = False


@dataclass
class DistMultConfig(KGEConfig):
    """DistMult: ``dropout`` on the query vector."""

    lr: float = 3e-3
    label_smoothing: float = 0.1
    dropout: float = 0.0


@dataclass
class RGCNConfig(KGEConfig):
    """R-GCN encoder (basis decomposition) + DistMult decoder."""

    dim: int = 100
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
        line: LINE-BFS hyperparameters (its ``dim`` is ignored: the TransE ``dim`` is used).
        init_scale: Mean norm of the initial entity vectors; default: TransE's init.
    """

    line: LineBFSConfig = field(default_factory=LineBFSConfig)
    init_scale: float | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        if isinstance(self.line, dict):
            self.line = LineBFSConfig(**self.line)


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
