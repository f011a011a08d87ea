"""What the RL baselines train and evaluate (a light module: the CLI reads it at start-up)."""

from __future__ import annotations

from dataclasses import dataclass

#: Execution backends of the evaluation (symbolic always, physics on request).
EXECUTIONS: tuple[str, ...] = ("symbolic", "physics")


def parse_executions(value: str) -> tuple[str, ...]:
    """``"physics"`` / ``"symbolic,physics"`` -> ``("symbolic", "physics")`` (symbolic always)."""
    names = [v.strip() for v in value.split(",") if v.strip()]
    unknown = sorted(set(names) - set(EXECUTIONS))
    if unknown:
        raise ValueError(f"unknown execution(s) {unknown}; use {', '.join(EXECUTIONS)}")
    return tuple(e for e in EXECUTIONS if e == "symbolic" or e in names)


#: Algorithms and feature extractors of the template-selection agents.
ALGOS: tuple[str, ...] = ("ppo", "dqn")
EXTRACTORS: tuple[str, ...] = ("mlp", "gnn")
#: PPO variants on the primitive environment: without and with action masking.
VARIANTS: tuple[str, ...] = ("unmasked", "masked")


@dataclass(frozen=True)
class RLBaselineConfig:
    """What the driver trains and evaluates.

    Attributes:
        algos: ``ppo`` and/or ``dqn`` (template selection).
        extractors: ``mlp`` and/or ``gnn``.
        seeds: Seeds per agent (0 .. seeds-1).
        timesteps: Training steps per template-selection run.
        learning_starts: DQN steps before learning.
        primitive_variants: ``unmasked`` and/or ``masked`` PPO on the primitive env.
        primitive_timesteps: Training steps per primitive run.
        eval_trials: Trials over the 27 test tasks (the paper: 5).
        eval_executions: Execution backends of the evaluation (symbolic always first).
    """

    algos: tuple[str, ...] = ("ppo", "dqn")
    extractors: tuple[str, ...] = ("mlp", "gnn")
    seeds: int = 3
    timesteps: int = 3072
    learning_starts: int = 256
    primitive_variants: tuple[str, ...] = ("unmasked", "masked")
    primitive_timesteps: int = 12_000
    eval_trials: int = 5
    eval_executions: tuple[str, ...] = ("symbolic",)

    @classmethod
    def quick(cls) -> RLBaselineConfig:
        """One seed and tiny budgets (a smoke test: the figures mean little)."""
        return cls(
            seeds=1,
            timesteps=512,
            learning_starts=128,
            primitive_variants=("masked",),
            primitive_timesteps=1024,
            eval_trials=1,
        )
