"""Sweep throughput: short 2R scenarios on a local Dask cluster of 1 and 2 workers.

The ``throughput`` case: 200 scenarios of the planar 2R (0.2 s at dt = 1 ms, one trajectory
seed each; ``--quick``: 20) as a bare loop of ``pinadapt.run_scenario`` in this process
(robot loaded once), and as sweeps (``execute``, ``sweep.csv`` written row by row) on a local
Dask cluster of 1 and of 2 worker processes. The overhead per scenario is given two ways:
against the bare loop, ``(workers × sweep time − bare time) / N`` (at the mercy of a drifting
load), and against the compute time of the tasks that Dask's task stream recorded during the
same sweep, ``(workers × sweep time − Σ compute) / N`` (scheduling, transfer, the CSV
appends, idle workers; load drift cancels). Cluster start, a warm-up sweep (each worker
imports Pinocchio) and drawing ``sweep.png`` are timed apart. The bare loop runs before and
after the Dask runs; the reference is the mean of the two. Needs ``pinadapt[sweep]``.

    python benchmarks/sweep.py [--quick] [throughput]
"""

from __future__ import annotations

import sys
import tempfile
import time
from typing import Any

from _harness import NotAvailable, main, table

T_FINAL = 0.2


def scenarios_spec(count: int, t_final: float) -> dict:
    return {
        "robot": "planar_2r",
        "t_final": t_final,
        "payload_time": 0.5 * t_final,
        "grid": {"seed": list(range(count))},
    }


def bare(spec: dict) -> float:
    from pinadapt import SweepSpec, run_scenario

    scenarios = SweepSpec.from_mapping(spec).scenarios()
    run_scenario(scenarios[0])  # load the robot (cached) and warm up
    start = time.perf_counter()
    for settings in scenarios:
        assert run_scenario(settings).status == "ok"
    return time.perf_counter() - start


def on_dask(spec: dict, workers: int) -> dict[str, float]:
    try:
        from distributed import get_task_stream
    except ImportError as error:
        raise NotAvailable("dask is not installed (pip install 'pinadapt[sweep]')") from error

    from pinadapt import SweepSpec
    from pinadapt.sweeps.runner import execute, local_client

    start = time.perf_counter()
    with local_client(workers) as client:
        client.wait_for_workers(workers)
        started = time.perf_counter()
        warm = scenarios_spec(workers, spec["t_final"])
        warm["grid"] = {"seed": [10_000 + i for i in range(workers)]}
        execute(SweepSpec.from_mapping(warm), client)  # each worker imports pinadapt
        warmed = time.perf_counter()
        with tempfile.TemporaryDirectory() as folder:
            with get_task_stream(client) as stream:
                outcome = execute(SweepSpec.from_mapping(spec), client, out=folder, plot=False)
            done = time.perf_counter()
            execute(SweepSpec.from_mapping(spec), None, out=folder)  # all done: only the plot
            plotted = time.perf_counter()
        assert outcome.counts() == {"ok": len(outcome.rows)}
    return {
        "cluster_start_s": started - start,
        "warm_up_s": warmed - started,
        "sweep_s": done - warmed,
        "plot_s": plotted - done,
        "compute_s": sum(
            part["stop"] - part["start"]
            for task in stream.data
            for part in task["startstops"]
            if part["action"] == "compute"
        ),
    }


def throughput(quick: bool) -> dict[str, Any]:
    count = 20 if quick else 200
    spec = scenarios_spec(count, T_FINAL)
    out: dict[str, Any] = {"count": count, "t_final": T_FINAL, "bare_before_s": bare(spec)}
    for workers in (1, 2):
        out[f"workers_{workers}"] = on_dask(spec, workers)
    out["bare_after_s"] = bare(spec)
    out["bare_s"] = 0.5 * (out["bare_before_s"] + out["bare_after_s"])
    for workers in (1, 2):
        r = out[f"workers_{workers}"]
        r["scenarios_per_s"] = count / r["sweep_s"]
        r["overhead_ms"] = (workers * r["sweep_s"] - out["bare_s"]) / count * 1e3
        r["overhead_vs_compute_ms"] = (workers * r["sweep_s"] - r["compute_s"]) / count * 1e3
    return out


CASES = {"throughput": throughput}


def render(cases: dict[str, Any]) -> str:
    c = cases["throughput"]
    before, after = c["bare_before_s"], c["bare_after_s"]
    rows = [
        [
            "bare loop, one process (before / after)",
            "-",
            "-",
            f"{before:.3g} / {after:.3g}",
            c["count"] / c["bare_s"],
            "-",
            "-",
            "-",
        ]
    ]
    for workers in (1, 2):
        r = c[f"workers_{workers}"]
        rows.append(
            [
                f"Dask, {workers} worker{'s' * (workers > 1)}",
                r["cluster_start_s"],
                r["warm_up_s"],
                r["sweep_s"],
                r["scenarios_per_s"],
                r["overhead_ms"],
                r["overhead_vs_compute_ms"],
                r["plot_s"],
            ]
        )
    header = [f"{c['count']} scenarios", "cluster start [s]", "warm-up [s]", "sweep [s]"]
    header += ["scenarios/s", "overhead/scenario vs bare [ms]"]
    return table([*header, "overhead/scenario vs task compute [ms]", "sweep.png [s]"], rows)


if __name__ == "__main__":
    sys.exit(main())
