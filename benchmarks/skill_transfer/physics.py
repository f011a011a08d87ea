"""Skill transfer in physics (the paper's Table 3): every agent through ``gym.make``.

Each agent chooses a prior template for each of the make-drink test templates, in
``SkillKG/AllTasks-v0`` with ``split="test"``: knowledge-graph agents (:mod:`agents.registry`)
are fitted on the environment's knowledge base and asked once per task; the RL agents (``ppo``,
``dqn``: SB3 with the graph features extractor, trained on the prior tasks with symbolic
execution) act on each trial's observation. Every trial is an episode of the physics
environment: ``reset(seed=trial_seed, options={"task": ...})`` then ``step(choice)``; the
environment transfers the prior to the task's objects, runs the sequence in MuJoCo and reads
the goal from the final state.

Each distinct episode is one task on a backend (:mod:`benchmarks.common.backends`: the local
process pool, or Ray), gathered in the same order whatever ran it
(:mod:`benchmarks.skill_transfer.episodes` holds the one episode runner). Episodes that agree
in (task, action, reset seed) are played once and shared between agents and seeds: the
physics environment is deterministic in these three (a tested property), so replaying it
would only repeat the same simulation. The trial seeds are the same for every
agent (common random numbers), so agents are compared on the same randomised worlds.

Figures per agent: action-sequence accuracy and execution accuracy (over template x trial;
for the knowledge-graph agents the choice does not depend on the trial, so the sequence
accuracy is the one over templates), mean ± std over seeds, per task type, a histogram of the
failure reasons. Beside them: the oracle bound (for each task the first prior whose transfer
equals the ground truth, run through the environment like an agent's choice) and the scripted
ground-truth execution rate (:class:`~skillkg_env.sim.executor.PhysicsExecutor` on the test
templates' own sequences, the same trial seeds).
"""

from __future__ import annotations

import statistics
import time
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import gymnasium as gym

import skillkg_env  # noqa: F401 - registers the ids
from benchmarks.common.backends import Backend, open_backend
from benchmarks.common.stats import aggregate
from benchmarks.skill_transfer.episodes import ENV_ID, EpisodeQueue
from benchmarks.skill_transfer.symbolic import PAPER_TABLE3

RL_AGENTS = ("ppo", "dqn")
ORACLE = "oracle"
#: Goals of the issue: LINE-BFS sequence and execution accuracy.
GOAL_LINE_BFS_SEQUENCE = 1.0
GOAL_LINE_BFS_EXECUTION = 0.95
#: The strongest agent (issue 12): 26 of the 27 packaged tests chosen right, and its
#: execution accuracy at least 95% of its sequence accuracy.
STRONGEST = "handling"
GOAL_STRONGEST_SEQUENCE = 26 / 27
GOAL_STRONGEST_EXECUTION_SHARE = 0.95

#: Report keys that describe the run (machine, backend, wall times), not the figures: two runs
#: with the same configuration and seeds agree in everything else, whatever the backend.
RUN_KEYS: tuple[str, ...] = ("machine", "timing")


@dataclass(frozen=True)
class PhysicsConfig:
    """What the physical skill-transfer benchmark runs.

    Attributes:
        agents: Agent names (:mod:`agents.registry` names, ``module:Class``, ``ppo``, ``dqn``).
        seeds: Seeds per agent (0 .. seeds-1).
        trials: Seeded physics trials per test template.
        base_seed: Offset of the trial seeds.
        workers: Processes running the physics episodes (one per core).
        tasks: Only these test templates (default: all of the split).
        rl_timesteps: Training steps of each RL agent (symbolic execution, prior tasks).
        out_dir: Where RL models and curves are saved (default: a temporary directory).
        rl_models: Already trained RL models, ``{"ppo:0": path}`` (agent name and seed), loaded
            instead of training (the leaderboard passes its RL stage's models).
        catalogue: The make-drink catalogue file (``None``: the packaged one): its knowledge
            base, test templates and worlds; the RL agents train on its priors.
    """

    agents: tuple[str, ...]
    seeds: int = 3
    trials: int = 5
    base_seed: int = 0
    workers: int = 2
    tasks: tuple[str, ...] | None = None
    rl_timesteps: int = 3072
    out_dir: Path | None = None
    rl_models: dict[str, str] | None = None
    catalogue: str | None = None

    def env_kwargs(self) -> dict[str, Any]:
        """The catalogue keyword of ``gym.make`` (none for the packaged catalogue)."""
        return {} if self.catalogue is None else {"catalogue": self.catalogue}


def trial_seed(base: int, task_index: int, trial: int) -> int:
    """The reset seed of trial ``trial`` of the ``task_index``-th test template."""
    return base + 1000 * trial + task_index


# ----------------------------------------------------------------------------- choosing
def _kg_chooser(name: str, seed: int, env: gym.Env) -> Callable[[Any, str], int]:
    from agents.registry import make_agent

    unwrapped = env.unwrapped
    agent = make_agent(name, seed=seed)
    agent.fit(unwrapped.kb)
    priors = [c.name for c in unwrapped.candidates]
    index = {c.name: i for i, c in enumerate(unwrapped.candidates)}
    index.update({c.key: i for i, c in enumerate(unwrapped.candidates)})
    memo: dict[str, int] = {}

    def choose(obs: Any, task: str) -> int:
        if task not in memo:
            node = unwrapped.catalogue.template(task).name
            chosen = agent.choose(unwrapped.kb, node, priors)
            if chosen not in index:
                raise ValueError(f"agent {name!r} chose {chosen!r}, not one of the priors")
            memo[task] = index[chosen]
        return memo[task]

    return choose


def _rl_chooser(name: str, seed: int, config: PhysicsConfig) -> Callable[[Any, str], int]:
    import tempfile

    from agents.rl import DQNConfig, ExtractorConfig, PPOConfig, load_model, train_dqn, train_ppo

    saved = (config.rl_models or {}).get(f"{name}:{seed}")
    if saved is not None:
        model = load_model(saved, name)
        return lambda obs, task: int(model.predict(obs, deterministic=True)[0])
    extractor = ExtractorConfig(kind="gnn")
    out = config.out_dir or Path(tempfile.mkdtemp(prefix="skillkg-rl-"))
    kwargs = config.env_kwargs()
    env_fn = lambda: gym.make(ENV_ID, split="train", execution="symbolic", **kwargs)  # noqa: E731
    if name == "ppo":
        algo = PPOConfig(total_timesteps=config.rl_timesteps, extractor=extractor)
        result = train_ppo(env_fn, algo, seed, out / "runs")
    else:
        algo = DQNConfig(total_timesteps=config.rl_timesteps, extractor=extractor)
        result = train_dqn(env_fn, algo, seed, out / "runs")
    model = result.model
    return lambda obs, task: int(model.predict(obs, deterministic=True)[0])


def _oracle_chooser(env: gym.Env) -> Callable[[Any, str], int]:
    """The first prior whose transfer equals the task's ground truth (else prior 0)."""

    def choose(obs: Any, task: str) -> int:
        correct = env.unwrapped.correct_actions(task)
        return correct[0] if correct else 0

    return choose


def check_config(config: PhysicsConfig) -> None:
    """Refuse a configuration naming the oracle as an agent or an agent twice.

    Raises:
        ValueError: Naming the agent.
    """
    if ORACLE in config.agents:
        raise ValueError(f"{ORACLE!r} is the benchmark's bound, reported beside the agents")
    twice = sorted({name for name in config.agents if config.agents.count(name) > 1})
    if twice:
        raise ValueError(f"agent(s) {', '.join(twice)} named twice")


def choose_all(
    config: PhysicsConfig,
    progress: Callable[[str], None] = print,
    agents: Sequence[str] | None = None,
    oracle: bool = True,
) -> list[dict[str, Any]]:
    """Every agent's (and the oracle's) choice for every seed, test template and trial.

    Args:
        config: The benchmark's configuration.
        progress: Receives one line per agent and seed.
        agents: Only these of ``config.agents`` (default: all).
        oracle: Also the oracle's choices.
    """
    check_config(config)
    env = gym.make(ENV_ID, split="test", execution="symbolic", **config.env_kwargs())
    tasks = list(config.tasks or env.unwrapped.task_names)
    unknown = sorted(set(tasks) - set(env.unwrapped.task_names))
    if unknown:
        raise ValueError(f"unknown test template(s) {unknown}")
    chosen = config.agents if agents is None else agents
    runs = [(name, seed) for name in chosen for seed in range(config.seeds)]
    if oracle:
        runs.append((ORACLE, 0))
    choices = []
    for name, seed in runs:
        progress(f"[skill transfer] choosing: {name} seed {seed}")
        if name == ORACLE:
            choose = _oracle_chooser(env)
        elif name in RL_AGENTS:
            choose = _rl_chooser(name, seed, config)
        else:
            choose = _kg_chooser(name, seed, env)
        for i, task in enumerate(tasks):
            for trial in range(config.trials):
                reset_seed = trial_seed(config.base_seed, i, trial)
                obs, _ = env.reset(seed=reset_seed, options={"task": task})
                action = choose(obs, task)
                choices.append(
                    {
                        "agent": name,
                        "seed": seed,
                        "template": task,
                        "trial": trial,
                        "reset_seed": reset_seed,
                        "action": action,
                        "chosen": env.unwrapped.candidate_names[action],
                    }
                )
    env.close()
    return choices


# ----------------------------------------------------------------------------- summarising
def failure_kind(reason: str | None) -> str | None:
    """``"grasp_failed: ..."`` -> ``"grasp_failed"``."""
    return None if reason is None else reason.split(":", 1)[0]


def summarise_agent(records: Sequence[dict[str, Any]], seeds: int) -> dict[str, Any]:
    """Accuracies per seed (over template x trial), mean ± std, per task type, failures."""

    def rate(rows: Sequence[dict[str, Any]], key: str) -> float:
        return statistics.fmean(bool(r[key]) for r in rows)

    per_seed = [[r for r in records if r["seed"] == s] for s in range(seeds)]
    types = sorted({r["task_type"] for r in records})
    return {
        "sequence_accuracy": aggregate([rate(rows, "sequence_correct") for rows in per_seed]),
        "execution_accuracy": aggregate([rate(rows, "execution_success") for rows in per_seed]),
        "execution_accuracy_measured": aggregate(
            [rate(rows, "execution_success_measured") for rows in per_seed]
        ),
        "decided_by": dict(sorted(Counter("+".join(r["decided_by"]) for r in records).items())),
        "by_task_type": {
            t: {
                "sequence_accuracy": rate(
                    [r for r in records if r["task_type"] == t], "sequence_correct"
                ),
                "execution_accuracy": rate(
                    [r for r in records if r["task_type"] == t], "execution_success"
                ),
            }
            for t in types
        },
        "failure_reasons": dict(
            sorted(
                Counter(
                    failure_kind(r["failure_reason"]) for r in records if r["failure_reason"]
                ).items()
            )
        ),
        "records": list(records),
    }


def run_physics(
    config: PhysicsConfig,
    progress: Callable[[str], None] = print,
    backend: Backend | None = None,
    train_rl: Callable[[], Mapping[str, str]] | None = None,
) -> dict[str, Any]:
    """Run the benchmark (see the module docstring); the report is JSON-serialisable.

    Everything that depends on the run rather than on the seeds (the machine, the backend,
    wall times) is in the report's :data:`RUN_KEYS`; the rest is the same for every backend.

    Args:
        config: What to run.
        progress: Receives one line per step.
        backend: Where the episodes run (default: a process pool of ``config.workers``).
        train_rl: Called once the episodes of every other agent are queued; returns the RL
            models (``{"ppo:0": path}``), so that RL training overlaps those episodes (the
            leaderboard runs its RL stage here). Without it, RL agents use
            ``config.rl_models`` or are trained first.
    """
    if backend is None:
        with open_backend("pool", config.workers) as pool:
            return run_physics(config, progress, pool, train_rl)
    from benchmarks.common.catalogue import describe
    from benchmarks.common.machine import machine_info
    from kg.makedrink import load_catalogue

    begin = time.perf_counter()
    check_config(config)
    catalogue = load_catalogue(config.catalogue)
    later = [a for a in config.agents if a in RL_AGENTS] if train_rl is not None else []
    first = [a for a in config.agents if a not in later]
    choices = choose_all(config, progress, first)
    chosen_at = time.perf_counter()
    scripts = sorted({(c["template"], c["reset_seed"]) for c in choices})
    queue = EpisodeQueue(backend, config.catalogue)
    queue.add(choices, scripts)
    if train_rl is not None:  # while the episodes started so far run
        progress(f"[skill transfer] {len(queue.jobs)} episodes started; training {later}")
        config = replace(config, rl_models={**(config.rl_models or {}), **train_rl()})
    if later:
        extra = choose_all(config, progress, later, oracle=False)
        choices += extra
        queue.add(extra, [])
    jobs = queue.jobs
    progress(f"[skill transfer] {len(jobs)} distinct physics episodes")
    results = queue.results()
    walls = [results[j].pop("wall_time_s") for j in jobs]
    records: dict[str, list[dict[str, Any]]] = {}
    for choice in choices:
        row = results[("env", choice["template"], choice["action"], choice["reset_seed"])]
        task_type = catalogue.template(choice["template"]).task_type
        records.setdefault(choice["agent"], []).append({**choice, "task_type": task_type, **row})
    script_rows = [
        {"template": t, "reset_seed": s, "task_type": catalogue.template(t).task_type}
        | results[("script", t, -1, s)]
        | {"seed": 0}
        for t, s in scripts
    ]
    agents = {name: summarise_agent(records[name], config.seeds) for name in config.agents}
    return {
        "benchmark": "skill_transfer",
        "execution": "physics",
        "env_id": ENV_ID,
        "catalogue": describe(config.catalogue),
        "machine": machine_info(),
        "seeds": config.seeds,
        "trials": config.trials,
        "base_seed": config.base_seed,
        "tests": sorted({c["template"] for c in choices}),
        "paper_table3": {k: {"sequence": v[0], "execution": v[1]} for k, v in PAPER_TABLE3.items()},
        "agents": agents,
        "oracle": summarise_agent(records[ORACLE], 1),
        "scripted_ground_truth": summarise_agent(script_rows, 1),
        "goals": goals(agents),
        "timing": {
            "wall_s": round(time.perf_counter() - begin, 1),
            "choosing_s": round(chosen_at - begin, 1),
            "distinct_episodes": len(jobs),
            "episodes": len(choices) + len(scripts),
            "mean_episode_wall_s": round(statistics.fmean(walls), 2),
            "episode_wall_s": round(sum(walls), 1),
            "workers": config.workers,
            **backend.describe(),
        },
    }


def goals(agents: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The issue's goals, checked on the figures (missing agents: ``None``)."""
    out: dict[str, Any] = {}
    if "line-bfs" in agents:
        entry = agents["line-bfs"]
        out["line_bfs_sequence_100"] = entry["sequence_accuracy"]["mean"] >= GOAL_LINE_BFS_SEQUENCE
        out["line_bfs_execution_95"] = (
            entry["execution_accuracy"]["mean"] >= GOAL_LINE_BFS_EXECUTION
        )
    if STRONGEST in agents:
        entry = agents[STRONGEST]
        sequence = entry["sequence_accuracy"]["mean"]
        out["strongest_sequence_26_of_27"] = sequence >= GOAL_STRONGEST_SEQUENCE
        out["strongest_execution_95_percent_of_sequence"] = (
            entry["execution_accuracy"]["mean"] >= GOAL_STRONGEST_EXECUTION_SHARE * sequence
        )
    if "pattern" in agents:
        base = agents["pattern"]
        embedding = [a for a in ("distmult", "transe", "line-bfs", "rgcn") if a in agents]
        out["embedding_above_pattern"] = all(
            agents[a]["sequence_accuracy"]["mean"] > base["sequence_accuracy"]["mean"]
            and agents[a]["execution_accuracy"]["mean"] > base["execution_accuracy"]["mean"]
            for a in embedding
        )
    return out
