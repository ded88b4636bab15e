"""Running a sweep on Dask: a local cluster by default, any ``dask.distributed.Client``.

Each scenario is one Dask task (:func:`run_task`, a :func:`pinadapt.scenario.run_scenario`
on a worker) whose key is ``pinadapt-<id>``. Tasks are submitted a window at a time, so Ctrl-C
stops submitting at once; a row is appended to ``sweep.csv`` by this process when its task
finishes, once per id. A worker that dies mid-task has its task rerun by the scheduler (up
to ``allowed-failures`` times, set to ``retries`` on the local cluster); only the finished
run gives a row, so nothing is counted twice.
"""

from __future__ import annotations

from collections.abc import Callable, Generator, Mapping
from contextlib import closing
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..scenario import run_scenario, scenario_id
from .cluster import (
    CONNECT_TIMEOUT,
    import_distributed,
    local_client,
    remote_client,
    wait_for_workers,
)
from .spec import SweepSpec
from .table import FINISHED, SweepFile, as_table, cells, header, typed_columns, write_parquet


@dataclass(frozen=True)
class SweepOutcome:
    """What a sweep did.

    Attributes:
        columns: The table's columns.
        rows: One row per distinct scenario that has one, in scenario order (text cells).
        total: Distinct scenarios in the sweep.
        skipped: Scenarios already finished in ``sweep.csv`` (not run again).
        files: Files written.
    """

    columns: list[str]
    rows: list[dict[str, str]]
    total: int
    skipped: int
    files: tuple[Path, ...] = ()

    def counts(self) -> dict[str, int]:
        """Rows per status."""
        out: dict[str, int] = {}
        for row in self.rows:
            out[row["status"]] = out.get(row["status"], 0) + 1
        return out

    def table(self) -> Any:
        """The rows as a pandas DataFrame, or a NumPy structured array without pandas."""
        return as_table(typed_columns(self.rows, self.columns))


def as_spec(spec: SweepSpec | Mapping[str, Any] | str | Path) -> SweepSpec:
    """A :class:`SweepSpec` from a spec, a mapping (the TOML's structure) or a file path."""
    if isinstance(spec, SweepSpec):
        return spec
    if isinstance(spec, Mapping):
        return SweepSpec.from_mapping(spec)
    return SweepSpec.from_file(spec)


def sweep(
    spec: SweepSpec | Mapping[str, Any] | str | Path,
    client: Any = None,
    *,
    out: str | Path | None = None,
    keep_runs: bool = False,
    retries: int = 3,
    workers: int | None = None,
) -> Any:
    """Run every scenario of a sweep; return one row per scenario.

    Args:
        spec: A sweep file, its content as a mapping, or a :class:`SweepSpec`.
        client: A ``dask.distributed.Client``; ``None`` starts a local cluster of
            ``workers`` processes for the call.
        out: Folder for ``sweep.csv`` (appended as scenarios finish; finished ids are
            skipped when run again), ``sweep.png`` and ``sweep.parquet`` (with pyarrow);
            ``None`` writes nothing.
        keep_runs: Also write ``runs/<id>/results.csv`` and ``summary.json`` (needs ``out``).
        retries: Dask retries of a task, and (local cluster) deaths of a worker a task may
            cause before it counts as ``error``.
        workers: Worker processes of the local cluster (default: the number of cores).

    Returns:
        A pandas DataFrame if pandas is installed, else a NumPy structured array: ``id``,
        ``status``, ``message``, the swept settings, the figures
        (:data:`pinadapt.scenario.FIGURES`) and ``settings`` (JSON).

    Raises:
        ConfigError: A bad sweep.
        ClusterError: No cluster to run on.
        MissingDependencyError: ``dask[distributed]`` is not installed.
    """
    spec = as_spec(spec)
    if client is not None:
        return execute(spec, client, out=out, keep_runs=keep_runs, retries=retries).table()
    with local_client(workers, retries=retries) as own:
        return execute(spec, own, out=out, keep_runs=keep_runs, retries=retries).table()


def execute(
    spec: SweepSpec,
    client: Any,
    *,
    out: str | Path | None = None,
    keep_runs: bool = False,
    retries: int = 3,
    on_start: Callable[[int, int], None] | None = None,
    on_row: Callable[[Mapping[str, str]], None] | None = None,
    worker_timeout: float | None = None,
    plot: bool = True,
) -> SweepOutcome:
    """Run the unfinished scenarios of ``spec`` on ``client`` (see :func:`sweep`).

    ``on_start(to_run, skipped)`` is called once the work is known, ``on_row(row)`` after
    each row is stored. With ``worker_timeout`` [s], a cluster without workers is an error
    after that long instead of a wait. ``plot=False`` skips ``sweep.png``.

    Raises:
        ClusterError: No worker joined within ``worker_timeout``.
        OutputError: ``out`` cannot be written, or holds another sweep's ``sweep.csv``.
    """
    from .._files import prepare_directory

    swept = spec.swept
    columns = header(swept)
    scenarios: dict[str, dict[str, Any]] = {}
    for settings in spec.scenarios():
        scenarios.setdefault(scenario_id(settings), settings)
    folder = None if out is None else prepare_directory(out)
    store = SweepFile(folder, columns) if folder is not None else None
    done = store.finished() & set(scenarios) if store is not None else set()
    rows = {key: store.rows[key] for key in done} if store is not None else {}
    todo = [(key, settings) for key, settings in scenarios.items() if key not in done]
    if on_start is not None:
        on_start(len(todo), len(done))
    keep = None
    if keep_runs and folder is not None:
        keep = str(prepare_directory(folder / "runs").resolve())
    if todo and client is None:
        raise ValueError(f"{len(todo)} scenarios to run and no client to run them on")
    if todo and worker_timeout is not None:
        wait_for_workers(client, worker_timeout)
    with closing(_stream(client, todo, swept, keep, retries)) as finished:  # closed: cancelled
        for row in finished:
            if store is not None:
                store.append(row)
            rows[row["id"]] = row
            if on_row is not None:
                on_row(row)
    ordered = [rows[key] for key in scenarios if key in rows]
    files = _write_tables(folder, store, ordered, spec, plot=plot)
    return SweepOutcome(columns, ordered, len(scenarios), len(done), tuple(files))


def _stream(
    client: Any,
    todo: list[tuple[str, dict[str, Any]]],
    swept: tuple[str, ...],
    keep: str | None,
    retries: int,
) -> Generator[dict[str, str], None, None]:
    """The rows of ``todo`` as they finish, keeping two tasks per worker thread queued.

    On Ctrl-C or a failed write the remaining tasks are cancelled.
    """
    if not todo:
        return
    distributed = import_distributed()
    pending = iter(todo)
    by_key: dict[str, tuple[str, dict[str, Any]]] = {}

    def submit_next() -> Any:
        item = next(pending, None)
        if item is None:
            return None
        key, settings = item
        future = client.submit(
            run_task, settings, key, swept, keep, key=f"pinadapt-{key}", pure=False, retries=retries
        )
        by_key[future.key] = item
        return future

    def window() -> int:  # two tasks per worker thread, so that none waits; workers may join
        return max(4, 2 * sum(client.nthreads().values()))

    first = [submit_next() for _ in range(min(len(todo), window()))]
    futures = distributed.as_completed(first, loop=client.loop)
    try:
        for future in futures:
            key, settings = by_key.pop(future.key)
            row = _collect(future, key, settings, swept, distributed, retries)
            future.release()
            yield row
            for _ in range(max(1, window() - futures.count())):
                following = submit_next()
                if following is None:
                    break
                futures.add(following)
    except BaseException:  # Ctrl-C or a failed write: stop all, keep the rows so far
        client.cancel(list(futures.futures))
        raise


def _write_tables(
    folder: Path | None,
    store: SweepFile | None,
    ordered: list[dict[str, str]],
    spec: SweepSpec,
    *,
    plot: bool,
) -> list[Path]:
    """The sweep's files besides the rows: ``sweep.png`` (unless not ``plot``), parquet."""
    if folder is None or store is None:
        return []
    files = [store.path]
    typed = typed_columns(ordered, store.columns)
    if plot and spec.swept and ordered:
        from .plot import plot_sweep

        files.append(plot_sweep(folder / "sweep.png", typed, spec))
    if write_parquet(folder / "sweep.parquet", typed):
        files.append(folder / "sweep.parquet")
    return files


def unfinished(spec: SweepSpec, out: str | Path | None) -> int:
    """How many distinct scenarios of ``spec`` have no finished row in ``out/sweep.csv``."""
    ids = set(spec.ids())
    path = None if out is None else Path(out) / "sweep.csv"
    if path is None or not path.exists():
        return len(ids)
    return len(ids - SweepFile(path.parent, header(spec.swept)).finished())


def run_task(
    settings: Mapping[str, Any], key: str, swept: tuple[str, ...], keep: str | None
) -> dict[str, str]:
    """One scenario on a worker: its row (and its files in ``keep/<id>/`` if asked)."""
    try:
        outcome = run_scenario(settings)
        if keep is not None and outcome.result is not None and outcome.scenario is not None:
            from .._files import prepare_directory, write_json, write_result_csv

            folder = prepare_directory(Path(keep) / key)
            summary = outcome.scenario.summary(outcome.result)
            if outcome.status != "ok":
                summary["error"] = outcome.message
            write_result_csv(folder / "results.csv", outcome.result)
            write_json(folder / "summary.json", summary)
        return cells(key, settings, outcome.status, outcome.message, outcome.figures, swept)
    except Exception as error:  # a bug or an unwritable folder: a row, not the end
        message = f"internal error: {type(error).__name__}: {error}"
        return cells(key, settings, "error", message, {}, swept)


def _collect(
    future: Any,
    key: str,
    settings: Mapping[str, Any],
    swept: tuple[str, ...],
    distributed: Any,
    retries: int,
) -> dict[str, str]:
    try:
        row = future.result()
    except distributed.KilledWorker as error:
        message = f"its worker died {retries + 1} times running it ({error})"
        return cells(key, settings, "error", message, {}, swept)
    except Exception as error:
        message = f"task failed: {type(error).__name__}: {error}"
        return cells(key, settings, "error", message, {}, swept)
    if not isinstance(row, dict) or row.get("id") != key or row.get("status") not in FINISHED:
        return cells(key, settings, "error", f"task returned {row!r}", {}, swept)
    return row


__all__ = [
    "CONNECT_TIMEOUT",
    "SweepOutcome",
    "as_spec",
    "execute",
    "local_client",
    "remote_client",
    "sweep",
]
