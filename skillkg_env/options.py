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
``kb``             ``None``     a :class:`~kg.store.base.KnowledgeBase`, or an address
                                ``kg.store.open`` takes (``"sqlite:///kb.sqlite"``,
                                ``"bolt://host:7687?namespace=NS"``, ``"memory:"``); an
                                empty store is filled with the make-drink knowledge, once
                                however many environments open it at the same time;
                                ``None``: the embedded store built from the catalogue
``catalogue``      ``None``     a make-drink TOML path or a ``Catalogue`` (packaged: ``None``)
``log_instances``  ``False``    ``bool``: log each episode in the KB's instance layer
``observe_instances`` ``False`` ``bool``: let the observed neighbourhood walk the instance
                                layer (logged executions); by default it does not, so an
                                observation stays the same size and costs the same however
                                many instances are logged
``render_mode``    ``None``     ``None``, ``"rgb_array"``
``k_hops``         ``2``        ``0 <= int <= 16``: depth of the observed KG neighbourhood
``max_nodes``      ``128``      ``1 <= int <= 65536``: node padding of the observation
``max_edges``      ``512``      ``1 <= int <= 262144``: edge padding of the observation
``reward_weights`` ``None``     mapping of reward term to weight (:mod:`skillkg_env.rewards`)
================== ============ ========================================================

The upper bounds keep one observation bounded (at the limits a ``dict`` observation is about
13 MB with the packaged catalogue's 24 node features: 65,536 x 24 float32 features and
3 x 262,144 int64 edge entries) and lie far above any neighbourhood of these knowledge bases
(a make-drink task's 2-hop neighbourhood has under 200 nodes); a padding of ``10**9`` would
ask for about 100 GB per observation and end in a ``MemoryError``.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from kg.makedrink import Catalogue, build_make_drink_kb, load_catalogue
from kg.makedrink.model import Template
from kg.store import AddressError, parse_address
from kg.store import open as open_store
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
    "observe_instances",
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
    "observe_instances": False,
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
    kb: KnowledgeBase | str | None
    catalogue: Catalogue | str | os.PathLike | None
    log_instances: bool
    observe_instances: bool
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


#: Upper bounds of the sizes (see the module docstring for the reason).
MAX_K_HOPS = 16
MAX_NODES = 65_536
MAX_EDGES = 262_144
_SIZE_REASON = (
    "larger paddings make every observation (and its space) huge for no neighbourhood of "
    "these knowledge bases, which stay under a few hundred nodes"
)


def _integer(
    env_id: str, name: str, value: object, minimum: int, maximum: int | None = None
) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise OptionError(f"{env_id}: {name}={value!r} must be an integer >= {minimum}")
    if maximum is not None and value > maximum:
        raise OptionError(
            f"{env_id}: {name}={value!r} is above the limit {maximum}: {_SIZE_REASON}"
        )


#: The Neo4j namespace the environments use unless the address names one (``?namespace=``).
DEFAULT_NEO4J_NAMESPACE = "skillkg-env"


def _kb(env_id: str, value: object) -> None:
    if value is None or isinstance(value, KnowledgeBase):
        return
    if isinstance(value, str | os.PathLike):
        try:
            parse_address(value)
        except AddressError as error:
            raise OptionError(
                f"{env_id}: kb={value!r}: {error}; or pass a kg.store.KnowledgeBase, or leave "
                "kb unset for the embedded store"
            ) from None
        return
    raise OptionError(
        f"{env_id}: kb must be a kg.store.KnowledgeBase, a knowledge-base address (e.g. "
        f"'sqlite:///kb.sqlite', 'bolt://127.0.0.1:7687?namespace=NS') or None, "
        f"got {type(value).__name__}"
    )


def open_kb_address(address: str, catalogue: Catalogue) -> KnowledgeBase:
    """Open the store at an address (:func:`kg.store.open`), filling it when it is empty.

    A store that holds nothing yet is filled with the make-drink knowledge (test templates as
    task nodes only), in one write that the store makes atomic with its emptiness check
    (:meth:`~kg.store.base.KnowledgeBase.fill_if_empty`): of several environments opening a
    new file or Neo4j namespace at once, exactly one fills it and the others use it. A Neo4j
    address without ``?namespace=`` uses :data:`DEFAULT_NEO4J_NAMESPACE`; user and password
    come from ``SKILLKG_NEO4J_USER`` / ``SKILLKG_NEO4J_PASSWORD`` or the test server's
    connection file.
    """
    store = open_store(address, default_namespace=DEFAULT_NEO4J_NAMESPACE)
    try:
        if store.is_empty():
            knowledge = build_make_drink_kb(catalogue, include_tests="task_nodes")
            store.fill_if_empty(knowledge.entities(), knowledge.triples())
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
    for name in ("log_instances", "observe_instances"):
        if not isinstance(values[name], bool):
            raise OptionError(f"{env_id}: {name}={values[name]!r} must be a bool")
    _integer(env_id, "k_hops", values["k_hops"], 0, MAX_K_HOPS)
    _integer(env_id, "max_nodes", values["max_nodes"], 1, MAX_NODES)
    _integer(env_id, "max_edges", values["max_edges"], 1, MAX_EDGES)
    _kb(env_id, values["kb"])
    if isinstance(values["kb"], os.PathLike):
        values["kb"] = os.fspath(values["kb"])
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

    ``kb`` may be a store, an address (see :func:`open_kb_address`) or ``None`` (the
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
