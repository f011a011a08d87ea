"""Keyword arguments of the environments: validation, the catalogue and the knowledge base.

``gymnasium.make(id, **kwargs)`` passes every keyword to the environment's ``__init__``, which
hands them to :func:`parse_options`: an unknown keyword or value raises :class:`OptionError`
naming the environment, the problem and what is allowed.

================== ============ ========================================================
argument           default      allowed
================== ============ ========================================================
``split``          env-specific ``"train"`` (priors), ``"test"`` (tests), ``"all"``
``obs_mode``       ``"dict"``   ``"dict"`` (padded arrays), ``"graph"`` (``spaces.Graph``)
``execution``      symbolic     ``"symbolic"``, ``"physics"`` (the MuJoCo simulation)
``kb``             ``None``     a :class:`~kg.store.base.KnowledgeBase` (built when ``None``)
``catalogue``      ``None``     a make-drink TOML path or a ``Catalogue`` (packaged: ``None``)
``log_instances``  ``False``    ``bool``: log each episode in the KB's instance layer
``render_mode``    ``None``     ``None``, ``"rgb_array"``
``k_hops``         ``2``        ``int >= 0``: depth of the observed KG neighbourhood
``max_nodes``      ``128``      ``int >= 1``: node padding of the observation
``max_edges``      ``512``      ``int >= 1``: edge padding of the observation
``reward_weights`` ``None``     mapping of reward term to weight (:mod:`skillkg_env.rewards`)
================== ============ ========================================================
"""

from __future__ import annotations

import functools
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any
from urllib.parse import parse_qs, urlsplit, urlunsplit

from kg.makedrink import Catalogue, build_make_drink_kb, load_catalogue
from kg.makedrink.model import Template
from kg.store.base import KnowledgeBase
from skillkg_env.execution.registry import EXECUTIONS
from skillkg_env.rewards import check_weights

SPLITS: tuple[str, ...] = ("train", "test", "all")
SPLIT_ROLES: dict[str, tuple[str, ...]] = {
    "train": ("prior",),
    "test": ("test",),
    "all": ("prior", "test"),
}
OBS_MODES: tuple[str, ...] = ("dict", "graph")
RENDER_MODES: tuple[str | None, ...] = (None, "rgb_array")
#: Every keyword argument an environment may accept.
ARGUMENTS: tuple[str, ...] = (
    "split",
    "obs_mode",
    "execution",
    "kb",
    "catalogue",
    "log_instances",
    "render_mode",
    "k_hops",
    "max_nodes",
    "max_edges",
    "reward_weights",
)
DEFAULTS: dict[str, Any] = {
    "split": "test",
    "obs_mode": "dict",
    "execution": "symbolic",
    "kb": None,
    "catalogue": None,
    "log_instances": False,
    "render_mode": None,
    "k_hops": 2,
    "max_nodes": 128,
    "max_edges": 512,
    "reward_weights": None,
}


class OptionError(ValueError):
    """A keyword argument or value an environment does not accept."""


@dataclass(frozen=True)
class EnvOptions:
    """The validated keyword arguments of an environment (see the module docstring)."""

    split: str
    obs_mode: str
    execution: str
    kb: KnowledgeBase | None
    catalogue: Catalogue | str | os.PathLike | None
    log_instances: bool
    render_mode: str | None
    k_hops: int
    max_nodes: int
    max_edges: int
    reward_weights: Mapping[str, float] = field(default_factory=dict)


def _choice(env_id: str, name: str, value: object, allowed: Sequence[object]) -> None:
    if not isinstance(value, (str, type(None))) or value not in allowed:
        raise OptionError(
            f"{env_id}: {name}={value!r} is not allowed; use one of {', '.join(map(repr, allowed))}"
        )


def _integer(env_id: str, name: str, value: object, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise OptionError(f"{env_id}: {name}={value!r} must be an integer >= {minimum}")


#: URI schemes of the Neo4j driver that ``kb`` accepts.
NEO4J_SCHEMES: tuple[str, ...] = ("bolt", "bolt+s", "bolt+ssc", "neo4j", "neo4j+s", "neo4j+ssc")
#: The Neo4j namespace the environments use unless the address names one (``?namespace=``).
DEFAULT_NEO4J_NAMESPACE = "skillkg-env"


def _kb(env_id: str, value: object) -> None:
    if value is None or isinstance(value, KnowledgeBase):
        return
    if isinstance(value, str):
        scheme = urlsplit(value).scheme
        if scheme in NEO4J_SCHEMES:
            return
        raise OptionError(
            f"{env_id}: kb={value!r}: a knowledge-base address must be a Neo4j URI "
            f"({', '.join(s + '://' for s in NEO4J_SCHEMES)}), e.g. 'bolt://127.0.0.1:7687'; "
            "or pass a KnowledgeBase object, or leave kb unset for the embedded store"
        )
    raise OptionError(
        f"{env_id}: kb must be a kg.store.KnowledgeBase, a Neo4j URI or None, "
        f"got {type(value).__name__}"
    )


def open_kb_address(address: str, catalogue: Catalogue) -> KnowledgeBase:
    """Open a Neo4j knowledge base from ``bolt://host:port[?namespace=NAME]``.

    User and password come from ``SKILLKG_NEO4J_USER`` / ``SKILLKG_NEO4J_PASSWORD`` (or the
    running test server's settings). A namespace that holds nothing yet is filled with the
    make-drink knowledge (test templates as task nodes only), so the first environment on a
    fresh server builds it and later ones reuse it.
    """
    from kg.store.neo4j import Neo4jStore

    parts = urlsplit(address)
    namespace = parse_qs(parts.query).get("namespace", [DEFAULT_NEO4J_NAMESPACE])[0]
    uri = urlunsplit((parts.scheme, parts.netloc, parts.path, "", ""))
    store = Neo4jStore(uri=uri, namespace=namespace)
    try:
        if store.stats().entities == 0:
            build_make_drink_kb(catalogue, kb=store, include_tests="task_nodes")
    except BaseException:
        store.close()
        raise
    return store


def _catalogue(env_id: str, value: object) -> None:
    if value is None or isinstance(value, (Catalogue, str, os.PathLike)):
        return
    raise OptionError(
        f"{env_id}: catalogue must be the path of a make-drink TOML file, a "
        f"kg.makedrink.Catalogue or None, got {type(value).__name__}"
    )


def parse_options(
    env_id: str,
    kwargs: Mapping[str, Any],
    reward_defaults: Mapping[str, float],
    defaults: Mapping[str, Any] | None = None,
    allowed: Iterable[str] = ARGUMENTS,
) -> EnvOptions:
    """Validate an environment's keyword arguments.

    Args:
        env_id: The environment id, named in errors.
        kwargs: The keyword arguments given.
        reward_defaults: The environment's reward terms and default weights.
        defaults: Defaults overriding :data:`DEFAULTS` for this environment.
        allowed: The arguments this environment accepts.

    Returns:
        The options, defaults filled in.

    Raises:
        OptionError: For an unknown argument or a value that is not allowed.
    """
    allowed = tuple(allowed)
    unknown = sorted(set(kwargs) - set(allowed))
    if unknown:
        raise OptionError(
            f"{env_id} got unknown keyword argument(s) {', '.join(map(repr, unknown))}; "
            f"allowed: {', '.join(allowed)}"
        )
    values = {**DEFAULTS, **(defaults or {}), **kwargs}
    _choice(env_id, "split", values["split"], SPLITS)
    _choice(env_id, "obs_mode", values["obs_mode"], OBS_MODES)
    _choice(env_id, "execution", values["execution"], EXECUTIONS)
    _choice(env_id, "render_mode", values["render_mode"], RENDER_MODES)
    if not isinstance(values["log_instances"], bool):
        raise OptionError(f"{env_id}: log_instances={values['log_instances']!r} must be a bool")
    _integer(env_id, "k_hops", values["k_hops"], 0)
    _integer(env_id, "max_nodes", values["max_nodes"], 1)
    _integer(env_id, "max_edges", values["max_edges"], 1)
    _kb(env_id, values["kb"])
    _catalogue(env_id, values["catalogue"])
    try:
        weights = check_weights(values["reward_weights"], reward_defaults, env_id)
    except ValueError as error:
        raise OptionError(str(error)) from None
    values["reward_weights"] = weights
    return EnvOptions(**{name: values[name] for name in ARGUMENTS})


@functools.cache
def packaged_catalogue() -> Catalogue:
    """The packaged make-drink catalogue, loaded once per process (it is immutable)."""
    return load_catalogue()


def resolve_catalogue(value: Catalogue | str | os.PathLike | None) -> Catalogue:
    """The catalogue an environment uses: the packaged one, a given one, or one read from a path.

    Raises:
        kg.errors.DataFormatError: If the file is malformed (naming file, line and entry).
        kg.errors.DataNotFoundError: If it does not exist.
    """
    if value is None:
        return packaged_catalogue()
    if isinstance(value, Catalogue):
        return value
    return load_catalogue(value)


def task_pool(
    catalogue: Catalogue, split: str, task_type: str | None, env_id: str
) -> tuple[Template, ...]:
    """The templates an environment samples its tasks from, in catalogue order.

    Raises:
        OptionError: If the catalogue lacks the task type, or the split has no task of it.
    """
    if task_type is not None and task_type not in catalogue.task_types:
        raise OptionError(
            f"{env_id} needs task type {task_type!r}, which catalogue {catalogue.path} lacks; "
            f"it has {', '.join(catalogue.task_types)}"
        )
    roles = SPLIT_ROLES[split]
    pool = tuple(
        t
        for t in catalogue.templates.values()
        if t.role in roles and (task_type is None or t.task_type == task_type)
    )
    if not pool:
        raise OptionError(
            f"{env_id}: split={split!r} has no template of task type {task_type!r} in "
            f"{catalogue.path}"
        )
    return pool


def resolve_kb(
    kb: KnowledgeBase | str | None,
    catalogue: Catalogue,
    tasks: Sequence[Template],
    env_id: str,
) -> KnowledgeBase:
    """The knowledge base an environment observes: built from the catalogue, opened, or checked.

    ``kb`` may be a store, a Neo4j address (see :func:`open_kb_address`) or ``None`` (the
    embedded store built from the catalogue).

    A given store must hold every prior template with its action sequence and every task's
    node, and no test template's action sequence (that would leak the answer).

    Raises:
        OptionError: Naming what the given store lacks or leaks, and how to build one.
    """
    if kb is None:
        return build_make_drink_kb(catalogue, include_tests="task_nodes")
    if isinstance(kb, str):
        kb = open_kb_address(kb, catalogue)
    hint = "build it with kg.makedrink.build_make_drink_kb(catalogue, include_tests='task_nodes')"
    for prior in catalogue.priors():
        if not kb.has_entity(prior.name) or not kb.neighbours(prior.name, "start"):
            raise OptionError(
                f"{env_id}: the knowledge base lacks prior template {prior.name} with its "
                f"action sequence; {hint}"
            )
    for test in catalogue.tests():
        if kb.has_entity(test.name) and kb.neighbours(test.name, "start"):
            raise OptionError(
                f"{env_id}: the knowledge base holds the action sequence of test template "
                f"{test.name}, which leaks the answer; {hint}"
            )
    for task in tasks:
        if not kb.has_entity(task.name):
            raise OptionError(
                f"{env_id}: the knowledge base lacks the task node {task.name}; {hint}"
            )
    return kb
