"""Where the episodes of a benchmark run: this machine's process pool, or a Ray cluster.

A benchmark hands a backend one picklable function and the list of its distinct work items
(physics episodes); the backend returns the results **in the order of the items**, whatever
order the workers finished them in. The function is the same for every backend (one episode
runner: :func:`benchmarks.skill_transfer.physics.run_job`,
:func:`benchmarks.skill_transfer.oracle_execution.run_episode`), so a run on a Ray cluster and
a run on the local pool with the same seeds give the same records.

* ``pool``: :class:`concurrent.futures.ProcessPoolExecutor` with ``workers`` processes
  (``workers=1``: in this process, no pool).
* ``ray``: each item a Ray task (``num_cpus=1``). Without ``address`` a local Ray instance with
  ``workers`` CPUs is started (bound to 127.0.0.1) and shut down at the end; with
  ``address`` (``HOST:PORT`` of a head started by ``ray start --head``) the tasks spread over
  that cluster's CPUs and ``workers`` is not used. Ray is the optional extra
  ``pip install 'skillkg-gym[ray]'``.

:func:`check_backend` validates the choice before any work (Ray installed, the address
answers) and raises :class:`BackendError` naming the fix within a few seconds, so a command can
refuse bad input before it writes anything.

Example:
    >>> with open_backend("pool", workers=1) as backend:
    ...     backend.map(abs, [-2, 3, -1])
    [2, 3, 1]
"""

from __future__ import annotations

import importlib.util
import os
import socket
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from typing import Any

from tqdm.auto import tqdm

#: The backends, by the name ``--backend`` takes.
BACKENDS: tuple[str, ...] = ("pool", "ray")
#: How to install Ray (the optional extra).
RAY_INSTALL = "pip install 'skillkg-gym[ray]'"
#: Seconds to wait for a Ray address to accept a TCP connection.
PROBE_TIMEOUT_S = 3.0
#: Seconds to wait for ``ray.init`` to join an existing cluster (a local start is not limited).
CONNECT_TIMEOUT_S = 5.0
#: Object store of a local Ray instance, bytes (episodes return small dicts).
LOCAL_OBJECT_STORE = 100 * 2**20


class BackendError(ValueError):
    """A backend that cannot be used: the message names the problem and the fix."""


def ray_installed() -> bool:
    """Whether Ray can be imported (the ``ray`` extra)."""
    return importlib.util.find_spec("ray") is not None


def split_address(address: str) -> tuple[str, int]:
    """``"10.0.0.5:6379"`` -> ``("10.0.0.5", 6379)``.

    Raises:
        BackendError: If ``address`` is not ``HOST:PORT``.
    """
    host, _, port = address.rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise BackendError(
            f"Ray address {address!r} is not HOST:PORT; give the address `ray start --head` "
            "printed on the head machine, e.g. --address 10.0.0.5:6379"
        )
    return host.strip("[]"), int(port)


def check_backend(name: str, address: str | None = None, workers: int = 1) -> None:
    """Refuse a backend that cannot run, before any work.

    Args:
        name: ``"pool"`` or ``"ray"``.
        address: A Ray head's ``HOST:PORT`` (``ray`` only).
        workers: Processes (pool) or local Ray CPUs.

    Raises:
        BackendError: Unknown backend, ``address`` without ``ray``, Ray not installed, or
            nothing answering at ``address`` (within :data:`PROBE_TIMEOUT_S`).
    """
    if name not in BACKENDS:
        raise BackendError(f"unknown backend {name!r}; use {' or '.join(BACKENDS)}")
    if workers < 1:
        raise BackendError(f"workers must be >= 1, got {workers}")
    if name == "pool":
        if address is not None:
            raise BackendError("--address names a Ray cluster: add --backend ray, or drop it")
        return
    if not ray_installed():
        raise BackendError(
            f"--backend ray needs Ray, which is not installed: {RAY_INSTALL} "
            "(or use --backend pool)"
        )
    if address is not None:
        host, port = split_address(address)
        try:
            socket.create_connection((host, port), timeout=PROBE_TIMEOUT_S).close()
        except OSError as error:
            raise BackendError(
                f"no Ray cluster answers at {address} ({error.strerror or error}); start its "
                "head there with `ray start --head --port "
                f"{port}`, check the address and firewall, or drop --address to start a "
                "local Ray"
            ) from None


class Backend:
    """Runs a function over work items and returns the results in the items' order.

    Use as a context manager (:func:`open_backend`); :meth:`map` runs and gathers,
    :meth:`submit` starts a batch whose :meth:`Batch.results` gathers it later (so a caller can
    do other work, e.g. train models, while the episodes run).
    """

    name = "serial"

    def __init__(self, workers: int = 1) -> None:
        self.workers = workers
        self.started_s = 0.0

    def __enter__(self) -> Backend:
        begin = time.perf_counter()
        self.start()
        self.started_s = time.perf_counter() - begin
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def start(self) -> None:
        """Start the workers (nothing for the serial backend)."""

    def close(self) -> None:
        """Stop the workers this backend started."""

    def submit(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Batch:
        """Start ``fn`` on every item; the :class:`Batch` gathers them in order."""
        return Batch([_Done(fn, item) for item in items])

    def map(self, fn: Callable[[Any], Any], items: Sequence[Any], desc: str = "") -> list[Any]:
        """``[fn(item) for item in items]``, run by the workers, in the items' order."""
        return self.submit(fn, items).results(desc)

    def describe(self) -> dict[str, object]:
        """What ran the work, for the report's run section (not compared between runs)."""
        return {"backend": self.name, "workers": self.workers, "start_s": round(self.started_s, 1)}


class Batch:
    """Work started by :meth:`Backend.submit`; :meth:`results` waits for it, in order."""

    def __init__(self, handles: list[Any], wait: Callable[[list[Any]], Any] | None = None) -> None:
        self.handles = handles
        self._wait = wait

    def __len__(self) -> int:
        return len(self.handles)

    def results(self, desc: str = "") -> list[Any]:
        """Every item's result in the items' order (a progress bar when ``desc`` is given)."""
        bar = tqdm(total=len(self.handles), desc=desc, unit="ep", leave=False, disable=not desc)
        out = []
        try:
            for handle in self.handles:
                out.append(self._wait([handle])[0] if self._wait else handle.result())
                bar.update()
        finally:
            bar.close()
        return out


class _Done:
    """A result computed at once (the serial backend's future)."""

    def __init__(self, fn: Callable[[Any], Any], item: Any) -> None:
        self._value = fn(item)

    def result(self) -> Any:
        return self._value


class PoolBackend(Backend):
    """This machine's process pool (``workers`` processes; one runs in this process)."""

    name = "pool"

    def start(self) -> None:
        """Start the pool."""
        self._pool = ProcessPoolExecutor(max_workers=self.workers) if self.workers > 1 else None

    def close(self) -> None:
        """Stop the pool's processes."""
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)

    def submit(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Batch:
        """Queue every item on the pool."""
        if self._pool is None:
            return super().submit(fn, items)
        futures: list[Future] = [self._pool.submit(fn, item) for item in items]
        return Batch(futures)


class RayBackend(Backend):
    """Each item a Ray task: a local Ray instance, or the cluster at ``address``."""

    name = "ray"

    def __init__(self, workers: int = 1, address: str | None = None) -> None:
        super().__init__(workers)
        self.address = address
        self._owned = False
        self._remote: dict[Callable[[Any], Any], Any] = {}

    def start(self) -> None:
        """Join the cluster at ``address`` or start a local instance.

        Raises:
            BackendError: If the cluster does not let us join within
                :data:`CONNECT_TIMEOUT_S` (e.g. the port is not a Ray head's).
        """
        import ray

        if ray.is_initialized():  # a caller's own Ray session: use it, leave it running
            return
        options: dict[str, Any] = {"log_to_driver": False, "configure_logging": False}
        if self.address is None:
            os.environ.setdefault("RAY_DISABLE_USAGE_STATS", "1")
            ray.init(
                address="local",
                num_cpus=self.workers,
                include_dashboard=False,
                object_store_memory=LOCAL_OBJECT_STORE,
                _node_ip_address="127.0.0.1",
                **options,
            )
            self._owned = True
            return
        failure: list[BaseException] = []

        def connect() -> None:
            try:
                ray.init(address=self.address, **options)
            except BaseException as error:  # reported below
                failure.append(error)

        thread = threading.Thread(target=connect, daemon=True)
        thread.start()
        thread.join(CONNECT_TIMEOUT_S)
        if thread.is_alive() or failure:
            why = f": {failure[0]}" if failure else f" within {CONNECT_TIMEOUT_S:.0f} s"
            raise BackendError(
                f"could not join the Ray cluster at {self.address}{why}; is it the GCS "
                "address `ray start --head` printed (default port 6379), with the same Ray "
                "version? Or drop --address to start a local Ray"
            )
        self._owned = True

    def close(self) -> None:
        """Leave the cluster (and stop the local instance we started)."""
        if self._owned:
            import ray

            ray.shutdown()
            self._owned = False

    def submit(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Batch:
        """One Ray task per item (``num_cpus=1``)."""
        import ray

        remote = self._remote.get(fn)
        if remote is None:
            remote = self._remote[fn] = ray.remote(num_cpus=1)(fn)
        return Batch([remote.remote(item) for item in items], wait=ray.get)

    def describe(self) -> dict[str, object]:
        """Backend, address and the cluster's CPUs."""
        import ray

        cpus = int(ray.cluster_resources().get("CPU", 0)) if ray.is_initialized() else None
        return {
            "backend": self.name,
            "address": self.address or "local",
            "cpus": cpus,
            "ray": ray.__version__,
            "start_s": round(self.started_s, 1),
        }


def open_backend(name: str = "pool", workers: int = 1, address: str | None = None) -> Backend:
    """The backend ``name`` (checked by :func:`check_backend`), to use as a context manager.

    Raises:
        BackendError: See :func:`check_backend`.
    """
    check_backend(name, address, workers)
    if name == "ray":
        return RayBackend(workers, address)
    return PoolBackend(workers)
