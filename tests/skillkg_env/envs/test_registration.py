"""Registration, docstrings and the errors of ids, keyword arguments and values."""

from __future__ import annotations

import importlib
import os
import subprocess
import sys

import gymnasium as gym
import pytest

from kg.makedrink import build_make_drink_kb
from skillkg_env.execution import ExecutionUnavailableError, available, register_executor
from skillkg_env.options import ARGUMENTS, OptionError
from tests.skillkg_env.envs.conftest import ENV_IDS, PRIMITIVE_ID, TEMPLATE_IDS

SECTIONS = (
    "Description",
    "Action Space",
    "Observation Space",
    "Rewards",
    "Success Conditions",
    "Randomizations",
    "Episode End",
    "Arguments",
    "Version History",
)


def _class_of(env_id: str) -> type:
    module, _, name = gym.spec(env_id).entry_point.partition(":")
    return getattr(importlib.import_module(module), name)


#: The task type each template-selection id samples (None: every task type).
TASK_TYPES = {
    "SkillKG/Pour-v0": "Pour_Drink",
    "SkillKG/Stir-v0": "Stir_Drink",
    "SkillKG/MakeDrink-v0": "Make_Drink",
    "SkillKG/AllTasks-v0": None,
}


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_registration_uses_string_entry_points(env_id: str) -> None:
    spec = gym.spec(env_id)
    assert isinstance(spec.entry_point, str)
    assert spec.namespace == "SkillKG" and spec.version == 0
    if env_id == PRIMITIVE_ID:
        assert spec.entry_point == "skillkg_env.envs.primitive_env:MakeDrinkPrimitivesEnv"
        assert env_id == _class_of(env_id).ENV_ID
    else:
        assert spec.entry_point == "skillkg_env.envs.template_env:TemplateSelectionEnv"
        assert spec.kwargs == {"task_type": TASK_TYPES[env_id], "env_id": env_id}


@pytest.mark.parametrize("env_id", TEMPLATE_IDS)
def test_each_variant_samples_its_task_type(env_id: str, catalogue) -> None:
    env = gym.make(env_id, split="all")
    assert env.unwrapped.env_id == env_id
    assert env.unwrapped.task_type == TASK_TYPES[env_id]
    types = {catalogue.template(task).task_type for task in env.unwrapped.task_names}
    expected = set(catalogue.task_types) if TASK_TYPES[env_id] is None else {TASK_TYPES[env_id]}
    assert types == expected
    assert len(env.unwrapped.task_names) == (36 if TASK_TYPES[env_id] is None else 12)
    with pytest.raises(OptionError, match=rf"{env_id} got unknown keyword argument"):
        gym.make(env_id, colour="red")


def test_a_variant_of_an_unknown_task_type_is_refused() -> None:
    with pytest.raises(OptionError, match="needs task type 'Boil_Water'"):
        gym.make("SkillKG/AllTasks-v0", task_type="Boil_Water")


def test_time_limits_belong_to_the_registration() -> None:
    assert gym.spec(PRIMITIVE_ID).max_episode_steps == 50
    for env_id in TEMPLATE_IDS:
        assert gym.spec(env_id).max_episode_steps is None  # one step, then terminated


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_docstring_has_every_section(env_id: str) -> None:
    doc = _class_of(env_id).__doc__
    for section in SECTIONS:
        assert f"## {section}" in doc, section


def test_import_registers_and_loads_nothing_else() -> None:
    code = (
        "import sys, skillkg_env, gymnasium as gym;"
        "assert 'SkillKG/AllTasks-v0' in gym.registry;"
        "assert not [m for m in sys.modules if m.startswith(('skillkg_env.envs', 'kg', "
        "'skillkg_env.sim', 'mujoco'))], 'imported at registration'"
    )
    env = {**os.environ, "PYTHONPATH": os.getcwd()}
    subprocess.run([sys.executable, "-c", code], check=True, env=env)


def test_unknown_id_is_an_error() -> None:
    with pytest.raises(gym.error.Error, match="Pours"):
        gym.make("SkillKG/Pours-v0")
    with pytest.raises(gym.error.Error):
        gym.make("SkillKG/Pour-v9")


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_unknown_kwarg_lists_the_allowed_ones(env_id: str) -> None:
    with pytest.raises(OptionError, match=r"unknown keyword argument.*'colour'") as error:
        gym.make(env_id, colour="red")
    for name in ("split", "obs_mode", "execution", "kb", "k_hops", "max_nodes"):
        assert name in str(error.value)


@pytest.mark.parametrize(
    ("kwarg", "value", "expected"),
    [
        ("split", "dev", "'train', 'test', 'all'"),
        ("obs_mode", "image", "'dict', 'graph'"),
        ("execution", "real", "'symbolic', 'physics'"),
        ("render_mode", "ansi", "None, 'rgb_array'"),
        ("k_hops", -1, "integer >= 0"),
        ("max_nodes", 0, "integer >= 1"),
        ("max_edges", 2.5, "integer >= 1"),
        ("log_instances", "yes", "bool"),
        ("catalogue", 3, "path of a make-drink TOML"),
        ("kb", 3, "KnowledgeBase"),
        ("reward_weights", {"speed": 1.0}, "execution_success"),
    ],
)
@pytest.mark.filterwarnings("ignore:.*not in the possible render_modes")
def test_bad_values_say_what_is_allowed(kwarg: str, value: object, expected: str) -> None:
    with pytest.raises(OptionError) as error:
        gym.make("SkillKG/Pour-v0", **{kwarg: value})
    assert expected in str(error.value)
    assert kwarg in str(error.value)


def test_kb_addresses_must_name_a_backend() -> None:
    with pytest.raises(OptionError, match="unknown knowledge-base address scheme 'ftp'"):
        gym.make("SkillKG/AllTasks-v0", kb="ftp://127.0.0.1/kb.db")
    with pytest.raises(OptionError, match="KnowledgeBase, a knowledge-base address"):
        gym.make("SkillKG/AllTasks-v0", kb=42)


def test_a_missing_physics_backend_fails_at_make() -> None:
    assert available("physics")
    register_executor("physics", lambda context: None, requires=("no_such_simulator",))
    try:
        for env_id in (TEMPLATE_IDS[0], PRIMITIVE_ID):
            with pytest.raises(ExecutionUnavailableError, match="needs no_such_simulator"):
                gym.make(env_id, execution="physics")
    finally:
        register_executor("physics")


def test_a_kb_holding_test_sequences_is_refused(catalogue) -> None:
    leaky = build_make_drink_kb(catalogue, include_tests="full")
    with pytest.raises(OptionError, match="leaks the answer"):
        gym.make("SkillKG/AllTasks-v0", kb=leaky)


def test_a_kb_without_test_nodes_is_refused(catalogue) -> None:
    bare = build_make_drink_kb(catalogue, include_tests="none")
    with pytest.raises(OptionError, match="lacks the task node"):
        gym.make("SkillKG/AllTasks-v0", kb=bare)
    gym.make("SkillKG/AllTasks-v0", kb=bare, split="train").reset(seed=0)


def test_every_argument_is_accepted_by_the_template_envs(catalogue) -> None:
    kwargs = {
        "split": "all",
        "obs_mode": "graph",
        "execution": "symbolic",
        "kb": build_make_drink_kb(catalogue),
        "catalogue": catalogue,
        "log_instances": True,
        "observe_instances": True,
        "render_mode": "rgb_array",
        "k_hops": 1,
        "max_nodes": 64,
        "max_edges": 128,
        "reward_weights": {"sequence_correct": 0.5},
    }
    assert set(kwargs) == set(ARGUMENTS)
    env = gym.make("SkillKG/AllTasks-v0", **kwargs)
    env.reset(seed=0)
    env.step(0)
