"""Environment speed: episodes per second of the registered environments.

Symbolic execution (the knowledge's pre- and postconditions) is timed for every registered
id through ``gym.make``, wrappers included, with seeded random actions on one thread. The
physics figures (MuJoCo steps/s, IK and planning time, one full execution per task type)
join this benchmark with the simulation.

Run ``python -m benchmarks.env_speed`` (see ``--help``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import gymnasium as gym

import skillkg_env  # noqa: F401  (registers the SkillKG/* ids)
from benchmarks.kb_query import machine_info

#: Goal of the symbolic template environments, episodes per second on one core.
SYMBOLIC_GOAL_EPS = 1000.0


def registered_ids() -> list[str]:
    """The SkillKG environment ids, sorted."""
    return sorted(env_id for env_id in gym.registry if env_id.startswith("SkillKG/"))


def time_symbolic(env_id: str, episodes: int, seed: int = 0, **kwargs: object) -> dict[str, float]:
    """Run ``episodes`` seeded episodes with random actions; return episodes/s and steps/s."""
    env = gym.make(env_id, execution="symbolic", **kwargs)
    env.action_space.seed(seed)
    env.reset(seed=seed)
    steps = 0
    begin = time.perf_counter()
    for episode in range(episodes):
        env.reset(seed=seed + episode)
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            steps += 1
            done = terminated or truncated
    seconds = time.perf_counter() - begin
    env.close()
    return {
        "episodes": episodes,
        "steps": steps,
        "seconds": seconds,
        "episodes_per_s": episodes / seconds,
        "steps_per_s": steps / seconds,
    }


def run_benchmark(episodes: int = 2000, seed: int = 0) -> dict[str, object]:
    """Time every registered id in symbolic mode."""
    import torch

    torch.set_num_threads(1)
    results = {}
    for env_id in registered_ids():
        count = episodes if "Primitives" not in env_id else max(1, episodes // 20)
        results[env_id] = time_symbolic(env_id, count, seed)
    return {
        "benchmark": "env_speed",
        "execution": "symbolic",
        "machine": machine_info(),
        "goal_episodes_per_s": SYMBOLIC_GOAL_EPS,
        "symbolic": results,
        "physics": "not built yet (simulation issue)",
    }


def format_report(report: dict[str, object]) -> str:
    """A Markdown table of the figures."""
    lines = [
        "| environment | execution | episodes/s | steps/s |",
        "|---|---|---:|---:|",
    ]
    for env_id, row in report["symbolic"].items():  # type: ignore[union-attr]
        lines.append(
            f"| {env_id} | symbolic | {row['episodes_per_s']:.0f} | {row['steps_per_s']:.0f} |"
        )
    template = [
        row["episodes_per_s"]
        for env_id, row in report["symbolic"].items()  # type: ignore[union-attr]
        if "Primitives" not in env_id
    ]
    if template:
        worst = min(template)
        verdict = "met" if worst >= SYMBOLIC_GOAL_EPS else "NOT met"
        lines += [
            "",
            f"goal >= {SYMBOLIC_GOAL_EPS:.0f} symbolic episodes/s: worst {worst:.0f} ({verdict})",
        ]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=2000, help="episodes per template env")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=None, help="write the JSON report here")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        print("error: --episodes must be >= 1", file=sys.stderr)
        return 2
    report = run_benchmark(args.episodes, args.seed)
    print(format_report(report))
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(report, indent=2) + "\n")
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
