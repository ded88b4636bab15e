"""Sweep throughput: N short 2R scenarios on a local Dask cluster of 1 and 2 workers.

Against a bare loop of the same :func:`pinadapt.scenario.run_scenario` calls in this process
(robot loaded once), it reports scenarios/s and the overhead per scenario of going through
Dask and ``sweep.csv`` two ways: ``(workers x sweep time - bare time) / N`` (the extra
worker time each scenario costs, at the mercy of a drifting load), and ``(workers x sweep
time - sum of the tasks' compute times) / N`` with the compute times from Dask's task stream
(measured during the same sweep, so load drift cancels). Cluster start-up, the first
scenario of each worker (importing Pinocchio, as a warm-up sweep) and drawing ``sweep.png``
are timed apart. The bare loop runs before and after the Dask runs (the load of a shared
machine drifts); the reference is the mean of the two.

    python benchmarks/sweep.py                # 200 scenarios (default)
    python benchmarks/sweep.py --count 40     # quicker
    python benchmarks/sweep.py --save benchmarks/sweep-results.json
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path


def scenarios_spec(count: int, t_final: float) -> dict:
    return {
        "robot": "planar_2r",
        "t_final": t_final,
        "payload_time": 0.5 * t_final,
        "grid": {"seed": list(range(count))},
    }


def bare(spec: dict) -> float:
    from pinadapt.scenario import run_scenario
    from pinadapt.sweeps.spec import SweepSpec

    scenarios = SweepSpec.from_mapping(spec).scenarios()
    run_scenario(scenarios[0])  # load the robot (cached) and warm up
    start = time.perf_counter()
    for settings in scenarios:
        assert run_scenario(settings).status == "ok"
    return time.perf_counter() - start


def on_dask(spec: dict, workers: int) -> dict[str, float]:
    from distributed import get_task_stream

    from pinadapt.sweeps.runner import execute, local_client
    from pinadapt.sweeps.spec import SweepSpec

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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=200, help="scenarios (default 200)")
    parser.add_argument("--t-final", type=float, default=0.2, help="scenario length [s]")
    parser.add_argument("--save", type=Path, help="also write the numbers as JSON")
    args = parser.parse_args()
    spec = scenarios_spec(args.count, args.t_final)
    load_start = os.getloadavg()
    results: dict = {"count": args.count, "t_final": args.t_final, "cores": os.cpu_count()}
    results["bare_before_s"] = bare(spec)
    for workers in (1, 2):
        results[f"workers_{workers}"] = on_dask(spec, workers)
    results["bare_after_s"] = bare(spec)
    results["bare_s"] = 0.5 * (results["bare_before_s"] + results["bare_after_s"])
    results["load_average"] = [load_start[0], os.getloadavg()[0]]
    n, t_bare = args.count, results["bare_s"]
    print(f"{n} scenarios of the planar 2R, {args.t_final:g} s each at dt = 1 ms")
    print(f"load average {load_start[0]:.1f} at start, {os.getloadavg()[0]:.1f} at end\n")
    columns = ["setup", "cluster start [s]", "warm-up [s]", "sweep [s]", "scenarios/s"]
    columns += ["overhead/scenario vs bare [ms]", "overhead/scenario vs task compute [ms]"]
    print("| " + " | ".join(columns) + " |")
    print("|---|---|---|---|---|---|---|")
    before, after = results["bare_before_s"], results["bare_after_s"]
    print(
        f"| bare loop, one process (before / after) | - | - | {before:.2f} / {after:.2f} | "
        f"{n / t_bare:.2f} | - | - |"
    )
    for workers in (1, 2):
        r = results[f"workers_{workers}"]
        overhead = (workers * r["sweep_s"] - t_bare) / n * 1e3
        own = (workers * r["sweep_s"] - r["compute_s"]) / n * 1e3
        r["scenarios_per_s"] = n / r["sweep_s"]
        r["overhead_ms"] = overhead
        r["overhead_vs_compute_ms"] = own
        print(
            f"| Dask, {workers} worker{'s' * (workers > 1)} | {r['cluster_start_s']:.1f} | "
            f"{r['warm_up_s']:.1f} | {r['sweep_s']:.2f} | {n / r['sweep_s']:.2f} | "
            f"{overhead:.1f} | {own:.1f} |"
        )
    plots = ", ".join(f"{results[f'workers_{w}']['plot_s']:.1f}" for w in (1, 2))
    print(f"\nDrawing sweep.png (once per sweep, not per scenario): {plots} s")
    if args.save:
        args.save.write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
