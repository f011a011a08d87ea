"""Template-selection envs: oracle sanity, failures, rewards, errors, instance logging."""

from __future__ import annotations

import shutil

import gymnasium as gym
import numpy as np
import pytest

from kg.makedrink import build_make_drink_kb, default_path, oracle_bound
from tests.skillkg_env.envs.conftest import TEMPLATE_IDS

ALL = "SkillKG/AllTasks-v0"


def _run(env: gym.Env, task: str, prior: str) -> dict:
    env.reset(seed=0, options={"task": task})
    action = env.unwrapped.candidate_names.index(prior)
    _, reward, terminated, truncated, info = env.step(action)
    assert terminated and not truncated
    assert reward == pytest.approx(sum(info["reward_terms"].values()))
    return info


def test_the_best_prior_solves_every_test_task(catalogue) -> None:
    env = gym.make(ALL, split="test")
    best = oracle_bound(catalogue).best_prior
    assert len(best) == 27
    outcomes = [_run(env, task, prior) for task, prior in best.items()]
    assert sum(info["execution_success"] for info in outcomes) == 27
    assert sum(info["sequence_correct"] for info in outcomes) == 27
    assert all(info["failure_reason"] is None for info in outcomes)


def test_a_canned_soda_prior_fails_on_a_tea_bag() -> None:
    info = _run(gym.make("SkillKG/Pour-v0"), "Pour_Coffee_c", "Pour_Soda_a")
    assert not info["execution_success"] and not info["sequence_correct"]
    assert info["failure_reason"] == "precondition_failed: affords(?object, pourable)"
    assert [o["success"] for o in info["step_outcomes"]] == [True, False]
    assert info["step_outcomes"][1]["step"] == "pour(ur5.i, coffee_c.o, into cup.o)"
    assert info["reward_terms"] == {"execution_success": 0.0, "sequence_correct": 0.0}


def test_a_prior_of_another_task_type_misses_the_goal() -> None:
    info = _run(gym.make(ALL), "Make_Coffee_d", "Pour_Coffee_a")
    assert info["failure_reason"] == "goal_not_met: contains(cup.o, water.o), mixed(cup.o)"
    assert all(o["success"] for o in info["step_outcomes"])


def test_info_of_a_step(catalogue) -> None:
    info = _run(gym.make("SkillKG/Stir-v0"), "Stir_Milk_e", "Stir_Soda_c")
    assert info["task"] == "Stir_Milk_e" and info["chosen_template"] == "Stir_Soda_c"
    assert info["predicted_sequence"] == info["ground_truth_sequence"]
    assert info["predicted_sequence"][1] == "swirl(ur5.i, cup.o, on production_area.l)"
    assert info["is_success"] and info["sim_time_s"] == 0.0
    assert "instance" not in info


def test_reward_weights_change_the_terms() -> None:
    env = gym.make(ALL, reward_weights={"execution_success": 2.0, "sequence_correct": 0.5})
    info = _run(env, "Pour_Coffee_e", "Pour_Soda_a")
    assert info["reward_terms"] == {"execution_success": 2.0, "sequence_correct": 0.5}


def test_train_tasks_are_solved_by_their_own_template(catalogue) -> None:
    env = gym.make(ALL, split="train")
    assert env.unwrapped.task_names == env.unwrapped.candidate_names
    for prior in catalogue.priors():
        info = _run(env, prior.key, prior.key)
        assert info["execution_success"] and info["sequence_correct"]


@pytest.mark.parametrize("env_id", TEMPLATE_IDS)
def test_splits_and_task_types(env_id: str, catalogue) -> None:
    counts = {s: len(gym.make(env_id, split=s).unwrapped.task_names) for s in ("train", "test")}
    per_type = env_id != ALL
    assert counts == ({"train": 3, "test": 9} if per_type else {"train": 9, "test": 27})
    assert gym.make(env_id).unwrapped.options.split == "test"
    assert gym.make(env_id).action_space.n == 9


def test_the_kb_never_holds_a_test_sequence(catalogue) -> None:
    kb = gym.make(ALL).unwrapped.kb
    for test in catalogue.tests():
        assert kb.has_entity(test.name) and not kb.neighbours(test.name, "start")
    for prior in catalogue.priors():
        assert kb.neighbours(prior.name, "start")


def test_reset_with_a_task() -> None:
    env = gym.make(ALL)
    assert env.reset(options={"task": "Make_Tea_b.t"})[1]["task"] == "Make_Tea_b"
    with pytest.raises(ValueError, match=r"unknown task 'Make_Tea_z'.*valid tasks: Pour_Coffee_e"):
        env.reset(options={"task": "Make_Tea_z"})
    with pytest.raises(ValueError, match=r"unknown task 'Pour_Soda_a'.*split='test'"):
        env.reset(options={"task": "Pour_Soda_a"})  # a prior: not in the test split
    with pytest.raises(ValueError, match="unknown task 'Make_Tea_b'"):
        gym.make("SkillKG/Pour-v0").reset(options={"task": "Make_Tea_b"})
    with pytest.raises(ValueError, match=r"unknown reset option.*'prior'.*allowed: task"):
        env.reset(options={"prior": "x"})


def test_bad_actions_are_clear_errors() -> None:
    env = gym.make(ALL).unwrapped
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(
        ValueError, match=r"out of range for Discrete\(9\); use 0..8: 0=Pour_Soda_a"
    ):
        env.step(9)
    with pytest.raises(ValueError, match="out of range"):
        env.step(-1)
    with pytest.raises(ValueError, match="must be an integer"):
        env.step("Pour_Soda_a")
    with pytest.raises(ValueError, match="must be an integer"):
        env.step(0.5)
    env.step(np.int64(0))
    with pytest.raises(RuntimeError, match="episode is over"):
        env.step(0)


def test_log_instances_writes_the_instance_layer(catalogue) -> None:
    kb = build_make_drink_kb(catalogue)
    env = gym.make(ALL, kb=kb, log_instances=True)
    assert env.unwrapped.kb is kb
    env.reset(seed=3, options={"task": "Pour_Coffee_c"})
    _, _, _, _, info = env.step(env.unwrapped.candidate_names.index("Pour_Soda_a"))
    env.reset(options={"task": "Pour_Coffee_c"})
    env.step(env.unwrapped.candidate_names.index("Pour_Tea_a"))
    env.reset(options={"task": "Pour_Coffee_e"})
    env.step(env.unwrapped.candidate_names.index("Pour_Soda_a"))
    soda = kb.instances("Pour_Soda_a.t")
    assert info["instance"] in {r.name for r in soda}
    assert len(soda) == 2 and len(kb.instances("Pour_Tea_a.t")) == 1
    by_task = {r.parameters["task"]: r for r in soda}
    failed, done = by_task["Pour_Coffee_c.t"], by_task["Pour_Coffee_e.t"]
    assert failed.parameters["seed"] == 3 and failed.parameters["episode"] == 0
    assert done.parameters["episode"] == 2 and done.parameters["execution"] == "symbolic"
    assert failed.parameters["position.cup.o"] == [0.5, 0.0]
    assert failed.parameters["position.coffee_c.o"] == [0.35, 0.3]
    assert failed.outcome == {
        "success": False,
        "failure_reason": "precondition_failed: affords(?object, pourable)",
        "sequence_correct": False,
        "sim_time_s": 0.0,
    }
    assert done.outcome["success"] is True and done.outcome["failure_reason"] == ""
    assert failed.timestamp and len(failed.actions) == 3


def test_logged_instances_enter_a_train_task_observation(catalogue) -> None:
    env = gym.make(ALL, split="train", log_instances=True, observe_instances=True)
    obs, info = env.reset(seed=0, options={"task": "Pour_Soda_a"})
    before = int(obs["node_mask"].sum())
    obs, _, _, _, info = env.step(0)
    assert int(obs["node_mask"].sum()) == before + 4  # the instance and its 3 actions
    _, again = env.reset(options={"task": "Pour_Soda_a"})
    assert again["node_names"].index(info["instance"]) < before + 4


def test_logging_stays_deterministic_apart_from_names(catalogue) -> None:
    runs = []
    for _ in range(2):
        env = gym.make(ALL, log_instances=True)
        env.reset(seed=5)
        _, reward, _, _, info = env.step(1)
        info.pop("instance")
        runs.append((reward, info))
    assert runs[0] == runs[1]


def test_a_user_catalogue_file(tmp_path) -> None:
    path = tmp_path / "my_drinks.toml"
    shutil.copy(default_path(), path)
    env = gym.make("SkillKG/MakeDrink-v0", catalogue=str(path))
    assert env.unwrapped.catalogue.path == path
    env.reset(seed=0)
    env.step(0)
    with pytest.raises(FileNotFoundError):
        gym.make(ALL, catalogue=str(tmp_path / "missing.toml"))


def test_correct_actions_are_the_steps_judged_correct() -> None:
    env = gym.make("SkillKG/AllTasks-v0")
    for task in ("Pour_Tea_e", "Stir_Milk_d", "Make_Tea_c"):
        judged = []
        for action in range(int(env.action_space.n)):
            env.reset(seed=0, options={"task": task})
            judged.append(env.step(action)[4]["sequence_correct"])
        correct = env.unwrapped.correct_actions(task)
        assert correct and correct == tuple(a for a, ok in enumerate(judged) if ok)
    assert env.unwrapped.candidate_names[env.unwrapped.correct_actions("Pour_Tea_e")[0]] == (
        "Pour_Soda_a"
    )
    with pytest.raises(KeyError):
        env.unwrapped.correct_actions("Nope")
    env.close()
