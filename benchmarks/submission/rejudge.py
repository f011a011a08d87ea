"""Re-judging a skill-transfer submission instead of trusting its episodes.

The arithmetic checks (:mod:`benchmarks.submission.checks`) recompute the accuracies from the
episodes; this module checks the episodes themselves:

* **Sequences** (:func:`rejudge_sequences`): every episode's ``sequence_correct`` is judged
  again by transferring the chosen prior to the template's objects in the make-drink knowledge
  base (:func:`kg.transfer.transfer`) and comparing the result with the catalogue's ground
  truth (:func:`kg.makedrink.ground_truth`); the template must be a test template and the
  choice a prior of the catalogue.
* **Physics** (:func:`resimulate`): a seeded sample of the physics episodes is played again
  through ``gym.make`` (the environment is deterministic in task, action and reset seed), and
  ``sequence_correct`` and ``execution_success`` must come out the same.

Every mismatch is a problem naming the episode
(``episodes[3] (seed 0, template 'Pour_Tea_e', trial 0): ...``). A different
``failure_reason`` of an episode that failed either way is a note, not a problem: on another
machine (other floating-point kernels) a failing sequence can fail a few steps earlier or in
another way (``collision`` instead of ``timeout``, 54 particles instead of 55), while whether
the drink got made is the figure the accuracies count.
"""

from __future__ import annotations

import random
from collections.abc import Mapping
from functools import cache
from pathlib import Path
from typing import Any

from kg.errors import StoreError

#: The environment of the physics episodes when the submission names none.
DEFAULT_ENV_ID = "SkillKG/AllTasks-v0"

__all__ = ["DEFAULT_ENV_ID", "rejudge_sequences", "resimulate"]


def _where(index: int, episode: Mapping[str, Any]) -> str:
    seed = f", reset_seed {episode['reset_seed']}" if episode.get("reset_seed") is not None else ""
    return (
        f"episodes[{index}] (seed {episode['seed']}, template {episode['template']!r}, "
        f"trial {episode['trial']}{seed})"
    )


def _key(name: str) -> str:
    """``"Pour_Soda_a.t"`` -> ``"Pour_Soda_a"``."""
    return name[:-2] if name.endswith(".t") else name


@cache
def _knowledge(catalogue: Path | None) -> tuple[Any, Any]:
    """The catalogue and its make-drink knowledge base (built once per catalogue)."""
    from kg.makedrink import build_make_drink_kb, load_catalogue

    loaded = load_catalogue(catalogue)
    return loaded, build_make_drink_kb(loaded)


@cache
def _judged(catalogue: Path | None, template: str, chosen: str) -> bool:
    from kg.makedrink import ground_truth
    from kg.transfer import sequence_matches, transfer

    loaded, kb = _knowledge(catalogue)
    task = loaded.template(template).name
    try:
        predicted = transfer(kb, f"{chosen}.t", task)
    except StoreError:  # a transfer that fails is not a correct sequence
        return False
    return sequence_matches(predicted, ground_truth(loaded, template))


def rejudge_sequences(submission: Mapping[str, Any], catalogue: Path | None = None) -> list[str]:
    """Judge every episode's sequence again; one problem per episode that disagrees.

    Args:
        submission: A skill-transfer submission that passed the schema.
        catalogue: The make-drink catalogue the benchmark ran on (default: the packaged one).

    Returns:
        Problems naming each episode whose template, choice or ``sequence_correct`` is wrong.
    """
    loaded, _ = _knowledge(catalogue)
    tests = {t.key: t for t in loaded.tests()}
    priors = {t.key for t in loaded.priors()}
    problems = []
    for index, episode in enumerate(submission["episodes"]):
        template, chosen = str(episode["template"]), _key(str(episode["chosen"]))
        where = _where(index, episode)
        if template not in tests:
            problems.append(f"{where}: {template!r} is not a test template of {loaded.path}")
            continue
        if chosen not in priors:
            problems.append(
                f"{where}: chose {chosen!r}, which is not a prior template of {loaded.path} "
                f"(priors: {', '.join(sorted(priors))})"
            )
            continue
        task_type = episode.get("task_type")
        if task_type is not None and task_type != tests[template].task_type:
            problems.append(
                f"{where}: task_type {task_type!r}, but {template!r} is a "
                f"{tests[template].task_type}"
            )
        correct = _judged(catalogue, template, chosen)
        if bool(episode["sequence_correct"]) != correct:
            problems.append(
                f"{where}: sequence_correct is {_json(episode['sequence_correct'])}, but "
                f"transferring {chosen!r} to {template!r} gives "
                f"{'its' if correct else 'a different sequence than its'} ground-truth sequence"
            )
    return problems


def _json(value: object) -> str:
    return "true" if value is True else "false" if value is False else repr(value)


def resimulate(
    submission: Mapping[str, Any],
    count: int,
    seed: int = 0,
    catalogue: Path | None = None,
) -> tuple[list[str], list[str], int]:
    """Play a seeded sample of ``count`` physics episodes again and compare their outcomes.

    Episodes that agree in template, choice and reset seed are one simulation; the sample is
    drawn among these (``random.Random(seed)``), and each simulated outcome is compared with
    every episode that shares it.

    Args:
        submission: A skill-transfer submission with ``execution: physics`` (else nothing is
            simulated).
        count: How many distinct episodes to simulate (``0``: none).
        seed: Seed of the sample.
        catalogue: The make-drink catalogue (default: the packaged one).

    Returns:
        ``(problems, notes, simulated)``: one problem per episode whose stated
        ``sequence_correct`` or ``execution_success`` differs from the simulated one (or that
        cannot be simulated), one note per other ``failure_reason``, and how many simulations
        ran.
    """
    if count <= 0 or submission.get("execution") != "physics":
        return [], [], 0
    episodes = submission["episodes"]
    groups: dict[tuple[str, str, int], list[int]] = {}
    for index, episode in enumerate(episodes):
        if episode.get("reset_seed") is not None:
            key = (str(episode["template"]), _key(str(episode["chosen"])), episode["reset_seed"])
            groups.setdefault(key, []).append(index)
    if not groups:
        return ["episodes: no episode has a reset_seed, so none can be re-simulated"], [], 0
    sample = random.Random(seed).sample(sorted(groups), min(count, len(groups)))
    env = _physics_env(str(submission.get("env_id") or DEFAULT_ENV_ID), catalogue)
    names = list(env.unwrapped.candidate_names)
    tasks = set(env.unwrapped.task_names)
    problems: list[str] = []
    notes: list[str] = []
    for template, chosen, reset_seed in sample:
        indices = groups[(template, chosen, reset_seed)]
        if template not in tasks or chosen not in names:
            problems += [
                f"{_where(i, episodes[i])}: cannot be re-simulated ({template!r} is not a test "
                f"task or {chosen!r} not a prior of the environment)"
                for i in indices
            ]
            continue
        env.reset(seed=int(reset_seed), options={"task": template})
        *_, info = env.step(names.index(chosen))
        for index in indices:
            for key in ("sequence_correct", "execution_success", "failure_reason"):
                stated, simulated = episodes[index][key], info[key]
                if stated != simulated:
                    line = (
                        f"{_where(index, episodes[index])}: {key} is {_json(stated)} in the "
                        f"submission, but re-simulating it gives {_json(simulated)}"
                    )
                    (notes if key == "failure_reason" else problems).append(line)
    return problems, notes, len(sample)


_ENVS: dict[tuple[str, Path | None], Any] = {}


def _physics_env(env_id: str, catalogue: Path | None) -> Any:
    """One physics environment per (id, catalogue), kept for the process (worlds are cached)."""
    key = (env_id, catalogue)
    if key not in _ENVS:
        import gymnasium as gym

        import skillkg_env  # noqa: F401 - registers the ids

        kwargs: dict[str, Any] = {"split": "test", "execution": "physics"}
        if catalogue is not None:
            kwargs["catalogue"] = str(catalogue)
        _ENVS[key] = gym.make(env_id, **kwargs)
    return _ENVS[key]
