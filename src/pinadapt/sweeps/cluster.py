"""Dask clusters for sweeps: a local one, or a client of an existing scheduler."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from typing import Any

from ..exceptions import ClusterError, MissingDependencyError

#: Seconds to wait for a scheduler (and for its first worker) by default.
CONNECT_TIMEOUT = 10.0


def import_distributed() -> Any:
    """Dask's ``distributed``, or :class:`MissingDependencyError` naming the ``sweep`` extra."""
    try:
        import distributed
    except ImportError:
        raise MissingDependencyError("dask[distributed]", "sweep", "running a sweep") from None
    return distributed


@contextlib.contextmanager
def local_client(workers: int | None = None, *, retries: int = 3) -> Iterator[Any]:
    """A client of a new local cluster, closed on exit.

    The cluster has ``workers`` processes (default: the cores) of one thread each and listens
    on 127.0.0.1 only (its dashboard, if bokeh is installed, on a free loopback port).
    """
    distributed = import_distributed()
    import dask

    count = workers if workers is not None else (os.cpu_count() or 1)
    with dask.config.set({"distributed.scheduler.allowed-failures": retries}):
        cluster = distributed.LocalCluster(
            n_workers=count,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address="127.0.0.1:0",  # loopback only, a free port
            silence_logs=50,  # logging.CRITICAL: restarts and shutdown noise are not news
        )
    try:
        client = distributed.Client(cluster, set_as_default=False)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


@contextlib.contextmanager
def remote_client(address: str, *, timeout: float = CONNECT_TIMEOUT) -> Iterator[Any]:
    """A client of the scheduler at ``address``; closed (the cluster kept) on exit.

    Raises:
        ClusterError: No scheduler answers within ``timeout`` seconds.
    """
    distributed = import_distributed()
    try:
        client = distributed.Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as error:
        raise ClusterError(
            address,
            f"cannot connect within {timeout:g} s ({error}); is 'dask scheduler' running there?",
        ) from None
    try:
        yield client
    finally:
        client.close()


def wait_for_workers(client: Any, timeout: float) -> None:
    """Return once the cluster has a worker; after ``timeout`` [s] raise :class:`ClusterError`."""
    if client.nthreads():
        return
    try:
        client.wait_for_workers(1, timeout=timeout)
    except TimeoutError:
        address = client.scheduler.address
        raise ClusterError(
            address,
            f"no worker joined within {timeout:g} s; start some with 'dask worker {address}'",
        ) from None
