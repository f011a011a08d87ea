"""Train SB3 PPO / DQN on an environment factory: seeded, curves and models written to disk.

The caller passes ``env_fn`` (a zero-argument callable returning a Gymnasium env, e.g.
``lambda: gym.make("SkillKG/AllTasks-v0", split="train")``); this module never names an
environment package. Each run writes, under ``out_dir / run_name`` (``run_name`` =
``env__agent__seed``, CleanRL style):

* ``monitor/0.monitor.csv``: SB3's ``Monitor`` log (reward, length, wall time, ``is_success``);
* ``curve.csv``: ``timestep, episode, reward, length, success`` per finished episode (no wall
  time, so the same seed writes the same file);
* ``model.zip``: ``model.save``; :func:`load_model` restores it with the same predictions.

Example:
    >>> result = train_ppo(env_fn, PPOConfig(total_timesteps=2048), seed=0, out_dir=Path("runs"))
    >>> model = load_model(result.model_path, "ppo")
"""

from __future__ import annotations

import copy
import csv
import re
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import gymnasium as gym
import torch
from stable_baselines3 import DQN, PPO
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.utils import set_random_seed

from agents.rl.extractor import GraphExtractor
from agents.rl.policies import (
    CandidateActorCriticPolicy,
    CandidateDQNPolicy,
    MaskedActorCriticPolicy,
)

__all__ = [
    "ALGORITHMS",
    "DQNConfig",
    "ExtractorConfig",
    "PPOConfig",
    "TrainResult",
    "load_model",
    "run_name",
    "train_dqn",
    "train_ppo",
]

ALGORITHMS: dict[str, type[BaseAlgorithm]] = {"ppo": PPO, "dqn": DQN}
EXTRACTORS: tuple[str, ...] = ("mlp", "gnn")
HEADS: tuple[str, ...] = ("scorer", "mlp")
CURVE_FIELDS: tuple[str, ...] = ("timestep", "episode", "reward", "length", "success")


@dataclass
class ExtractorConfig:
    """How observations become features.

    Attributes:
        kind: ``"mlp"`` (SB3's ``CombinedExtractor``: every key flattened) or ``"gnn"``
            (:class:`~agents.rl.extractor.GraphExtractor`).
        head: With ``"gnn"``: ``"scorer"`` (per-candidate scores,
            :mod:`agents.rl.policies`) or ``"mlp"`` (plain ``MultiInputPolicy`` on the features).
        hidden: GNN node embedding size.
        layers: GNN message-passing layers.
        conv: ``"gine"`` (default: about 4x faster on the CPU) or ``"rgcn"``.
        node_id_dim: Size of the learnt node-identity embedding (0: none).
    """

    kind: str = "gnn"
    head: str = "scorer"
    hidden: int = 32
    layers: int = 2
    conv: str = "gine"
    node_id_dim: int = 16

    def __post_init__(self) -> None:
        if self.kind not in EXTRACTORS:
            raise ValueError(f"extractor kind={self.kind!r}; use one of {', '.join(EXTRACTORS)}")
        if self.head not in HEADS:
            raise ValueError(f"extractor head={self.head!r}; use one of {', '.join(HEADS)}")

    @property
    def tag(self) -> str:
        """Short name used in run names: ``mlp``, ``gnn`` or ``gnn-mlphead``."""
        if self.kind == "mlp":
            return "mlp"
        return "gnn" if self.head == "scorer" else "gnn-mlphead"

    def extractor_kwargs(self) -> dict[str, Any]:
        """``features_extractor_kwargs`` for :class:`GraphExtractor`."""
        return {
            "hidden": self.hidden,
            "layers": self.layers,
            "conv": self.conv,
            "node_id_dim": self.node_id_dim,
        }


@dataclass
class PPOConfig:
    """PPO hyper-parameters (SB3 names); ``masked`` uses :class:`MaskedActorCriticPolicy`."""

    total_timesteps: int = 4096
    extractor: ExtractorConfig = field(default_factory=ExtractorConfig)
    n_envs: int = 8
    n_steps: int = 64
    batch_size: int = 128
    n_epochs: int = 4
    learning_rate: float = 1e-3
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.01
    net_arch: list[int] = field(default_factory=lambda: [64, 64])
    masked: bool = False
    torch_threads: int = 1


@dataclass
class DQNConfig:
    """DQN hyper-parameters (SB3 names)."""

    total_timesteps: int = 4096
    extractor: ExtractorConfig = field(default_factory=ExtractorConfig)
    n_envs: int = 8
    learning_rate: float = 1e-3
    buffer_size: int = 10_000
    learning_starts: int = 256
    batch_size: int = 64
    train_freq: int = 2
    gradient_steps: int = 1
    target_update_interval: int = 256
    exploration_fraction: float = 0.4
    exploration_final_eps: float = 0.05
    gamma: float = 0.99
    net_arch: list[int] = field(default_factory=lambda: [64, 64])
    torch_threads: int = 1


@dataclass
class TrainResult:
    """One training run.

    Attributes:
        run_name: ``env__agent__seed``.
        algo: ``"ppo"`` or ``"dqn"``.
        agent: ``algo-extractor`` (e.g. ``ppo-gnn``).
        seed: The seed.
        model_path: The saved model (``model.zip``).
        curve_path: ``curve.csv``.
        monitor_dir: SB3 ``Monitor`` logs.
        train_seconds: Wall time of ``learn``.
        timesteps: Environment steps trained.
        curve: The rows of ``curve.csv``.
        model: The trained model (not serialised by :meth:`as_dict`).
    """

    run_name: str
    algo: str
    agent: str
    seed: int
    model_path: str
    curve_path: str
    monitor_dir: str
    train_seconds: float
    timesteps: int
    curve: list[dict[str, float]]
    model: BaseAlgorithm | None = field(default=None, repr=False, compare=False)

    def as_dict(self) -> dict[str, Any]:
        """JSON-serialisable form, without the model."""
        return {
            f.name: copy.deepcopy(getattr(self, f.name)) for f in fields(self) if f.name != "model"
        }


class CurveCallback(BaseCallback):
    """Collects one row per finished episode (from ``Monitor``'s ``info["episode"]``)."""

    def __init__(self) -> None:
        super().__init__()
        self.rows: list[dict[str, float]] = []

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", ()):
            episode = info.get("episode")
            if episode is None:
                continue
            success = episode.get("is_success", info.get("is_success", False))
            self.rows.append(
                {
                    "timestep": int(self.num_timesteps),
                    "episode": len(self.rows),
                    "reward": round(float(episode["r"]), 6),
                    "length": int(episode["l"]),
                    "success": float(bool(success)),
                }
            )
        return True


def run_name(env: gym.Env, agent: str, seed: int) -> str:
    """``env__agent__seed`` with a path-safe env id (``SkillKG/Pour-v0``: ``SkillKG-Pour-v0``)."""
    spec = getattr(env, "spec", None) or getattr(env.unwrapped, "spec", None)
    env_id = spec.id if spec is not None else type(env.unwrapped).__name__
    return f"{re.sub(r'[^A-Za-z0-9_.-]+', '-', env_id)}__{agent}__{seed}"


def _policy(algo: str, config: PPOConfig | DQNConfig) -> tuple[Any, dict[str, Any]]:
    extractor = config.extractor
    kwargs: dict[str, Any] = {}
    if extractor.kind == "gnn":
        kwargs["features_extractor_class"] = GraphExtractor
        kwargs["features_extractor_kwargs"] = extractor.extractor_kwargs()
    if algo == "ppo" and getattr(config, "masked", False):
        return MaskedActorCriticPolicy, {**kwargs, "net_arch": list(config.net_arch)}
    if extractor.kind == "gnn" and extractor.head == "scorer":
        if algo == "ppo":
            return CandidateActorCriticPolicy, {**kwargs, "net_arch": {"pi": [], "vf": [64, 64]}}
        return CandidateDQNPolicy, {**kwargs, "net_arch": [64]}
    return "MultiInputPolicy", {**kwargs, "net_arch": list(config.net_arch)}


def _train(
    algo: str,
    env_fn: Callable[[], gym.Env],
    config: PPOConfig | DQNConfig,
    seed: int,
    out_dir: Path,
    name: str | None,
) -> TrainResult:
    torch.set_num_threads(config.torch_threads)
    set_random_seed(seed)
    agent = f"{algo}-{config.extractor.tag}" + (
        "-masked" if getattr(config, "masked", False) else ""
    )
    probe = env_fn()
    name = name or run_name(probe, agent, seed)
    probe.close()
    run_dir = Path(out_dir) / name
    monitor_dir = run_dir / "monitor"
    monitor_dir.mkdir(parents=True, exist_ok=True)
    vec_env = make_vec_env(
        env_fn,
        n_envs=getattr(config, "n_envs", 1),
        seed=seed,
        monitor_dir=str(monitor_dir),
        monitor_kwargs={"info_keywords": ("is_success",)},
    )
    policy, policy_kwargs = _policy(algo, config)
    hyper = {
        k: v
        for k, v in asdict(config).items()
        if k not in {"total_timesteps", "extractor", "net_arch", "masked", "torch_threads"}
    }
    hyper.pop("n_envs", None)
    model = ALGORITHMS[algo](
        policy, vec_env, seed=seed, device="cpu", policy_kwargs=policy_kwargs, verbose=0, **hyper
    )
    callback = CurveCallback()
    start = time.perf_counter()
    model.learn(total_timesteps=config.total_timesteps, callback=callback)
    seconds = time.perf_counter() - start
    model_path = run_dir / "model.zip"
    model.save(model_path)
    curve_path = run_dir / "curve.csv"
    with curve_path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=CURVE_FIELDS)
        writer.writeheader()
        writer.writerows(callback.rows)
    vec_env.close()
    return TrainResult(
        run_name=name,
        algo=algo,
        agent=agent,
        seed=seed,
        model_path=str(model_path),
        curve_path=str(curve_path),
        monitor_dir=str(monitor_dir),
        train_seconds=round(seconds, 3),
        timesteps=int(model.num_timesteps),
        curve=callback.rows,
        model=model,
    )


def train_ppo(
    env_fn: Callable[[], gym.Env],
    config: PPOConfig,
    seed: int,
    out_dir: Path,
    name: str | None = None,
) -> TrainResult:
    """Train PPO on ``env_fn``'s environment.

    Args:
        env_fn: Zero-argument factory of the (training) environment.
        config: Hyper-parameters and extractor.
        seed: Seeds torch, numpy, Python, the env resets and the action space.
        out_dir: Parent folder of the run folder.
        name: Run name (default :func:`run_name`).

    Returns:
        The run, with the trained model in ``model``.
    """
    return _train("ppo", env_fn, config, seed, out_dir, name)


def train_dqn(
    env_fn: Callable[[], gym.Env],
    config: DQNConfig,
    seed: int,
    out_dir: Path,
    name: str | None = None,
) -> TrainResult:
    """Train DQN on ``env_fn``'s environment (``Discrete`` actions); as :func:`train_ppo`."""
    return _train("dqn", env_fn, config, seed, out_dir, name)


def load_model(path: str | Path, algo: str) -> BaseAlgorithm:
    """Load a saved model (``"ppo"`` or ``"dqn"``) on the CPU.

    Raises:
        ValueError: For an unknown algorithm.
        FileNotFoundError: If the file does not exist.
    """
    if algo not in ALGORITHMS:
        raise ValueError(f"algo={algo!r}; use one of {', '.join(ALGORITHMS)}")
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no saved model at {path}; train one with train_{algo}()")
    return ALGORITHMS[algo].load(path, device="cpu")
