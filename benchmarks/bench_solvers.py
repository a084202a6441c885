"""Benchmark: global vs per-frame SLSQP vs batched cvxpy, on the default model and on random frames.

Run on demand (not a test):  .venv/bin/python benchmarks/bench_solvers.py [--random-frames 20000]
Prints, first, what a fresh process sees (cold: nothing imported or cached): the time to import the
solvers and run a first Hill-Langmuir solve, and the optimise job's work on the default model (every
criterion with global and SLSQP, as ``solve_all`` runs it) with the global / SLSQP ratio of their
wall times. Then a markdown table per frame set (warm): solver wall times measured in the same run (the
solver alone, as ``solve`` records it in ``attrs["wall_time_s"]``, the same measure for every method),
their ratios, the same ratio end to end (the whole ``solve`` call, with the table assembly every method
shares), and the distribution of objective differences (method - global) per criterion.
"""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from elbowsim.optimise.criteria import criterion_from_config
from elbowsim.optimise.problem import Problem
from elbowsim.optimise.solve import solve

CRITERIA = [{"name": "sum_squared_activation"}, *({"name": "hill_langmuir", "k": k} for k in range(1, 5)),
            {"name": "activation_power", "p": 3}, {"name": "min_max_activation"}]
ROOT = Path(__file__).resolve().parents[1]


def default_problem() -> Problem:
    from elbowsim.model.frames import compute_frames
    from elbowsim.model.settings import ModelSettings

    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    frames = compute_frames(ModelSettings.from_config(config["model"]), 72.0, 1.792)
    return Problem.from_frames(frames)


def random_problem(n: int, seed: int = 1) -> Problem:
    """Random 3-muscle frames with both moment signs, zero-capacity muscles and passive force; each
    frame's demand is a random fraction (squared uniform) of what the muscles can reach."""
    rng = np.random.default_rng(seed)
    f0 = np.array([1059.9, 261.33, 2047.1])
    r = rng.uniform(0.005, 0.05, (n, 3)) * rng.choice([-1.0, 1.0], (n, 3))
    active = rng.uniform(50.0, 1500.0, (n, 3))
    active[rng.random((n, 3)) < 0.08] = 0.0
    passive = rng.uniform(0.0, 400.0, (n, 3)) * (rng.random((n, 3)) < 0.5)
    c = r * active
    frac = rng.uniform(0.0, 1.0, n) ** 2
    rhs = np.where(rng.random(n) < 0.5, frac * np.maximum(c, 0).sum(1), frac * np.minimum(c, 0).sum(1))
    return Problem(np.arange(n) * 0.01, ("m0", "m1", "m2"), r, active, passive, f0,
                   rhs + (r * passive).sum(axis=1))


def timed(fn: Callable[[], pd.DataFrame]) -> tuple[pd.DataFrame, float, float]:
    """(table, solver wall time, whole call wall time), in seconds."""
    start = time.perf_counter()
    out = fn()
    total = time.perf_counter() - start
    return out, sum(out.attrs["wall_time_s"].values()), total


def best_of(fn: Callable[[], pd.DataFrame], repeats: int) -> tuple[pd.DataFrame, float, float]:
    """Best of several runs (small problems are dominated by overhead and timer noise)."""
    out, core, total = timed(fn)
    for _ in range(repeats - 1):
        _, c, t = timed(fn)
        core, total = min(core, c), min(total, t)
    return out, core, total


def frame_objective(table: pd.DataFrame) -> np.ndarray:
    return table.drop_duplicates("time_s")["objective"].to_numpy()


def run(problem: Problem, name: str, repeats: int) -> list[str]:
    lines = []
    for entry in CRITERIA:
        crit = criterion_from_config(entry)
        solve(problem, crit)  # warm-up: the first call builds and caches the inverse-slope table
        ours, g_core, g_total = best_of(lambda crit=crit: solve(problem, crit), repeats)
        slsqp, s_core, s_total = timed(lambda crit=crit: solve(problem, crit, "slsqp", start=0.1))
        g = frame_objective(ours)
        s = frame_objective(slsqp)
        # Objective differences over frames where SLSQP succeeded (failed points may miss the moment).
        # (zero_capacity rows carry no frame status, so look at every row of the frame.)
        failed_frames = (slsqp["status"] == "slsqp_failed").to_numpy().reshape(problem.n_frames, -1).any(axis=1)
        ok = np.isfinite(g) & np.isfinite(s) & ~failed_frames
        diff = s[ok] - g[ok]
        failed = int(failed_frames.sum())
        cvx = "n/a (not convex)"
        if crit.convex:
            cv, c_core, _ = timed(lambda crit=crit: solve(problem, crit, "cvxpy", solver="CLARABEL"))
            dc = frame_objective(cv)[ok] - g[ok]
            cvx = f"{c_core:.3f} s ({c_core / g_core:.0f}x); max diff {np.max(np.abs(dc)):.1e}"
        lines.append(
            f"| {name} | {crit.label} | {g_core * 1e3:.2f} ms | {g_core / problem.n_frames * 1e6:.2f} us | "
            f"{s_core:.2f} s | **{s_core / g_core:.0f}x** | {s_total / g_total:.0f}x | "
            f"{np.sum(diff > 1e-9)} / {ok.sum()} | {np.sum(diff < -1e-9)} | {np.median(diff):.1e} | "
            f"{np.percentile(diff, 95):.1e} | {diff.max():.1e} | {diff.min():.1e} | {failed} | "
            f"{np.nanmax(ours['certified_gap']):.1e} | {cvx} |")
    return lines


# Run in a new process: nothing of elbowsim imported, no table cached.
_FIRST_SOLVE = """
import time
t = time.perf_counter()
import numpy as np
from elbowsim.optimise.criteria import criterion_from_config
from elbowsim.optimise.problem import Problem
from elbowsim.optimise.solve import solve
imported = time.perf_counter() - t
p = Problem(np.zeros(1), ('a', 'b'), np.array([[0.03, 0.02]]), np.array([[900.0, 300.0]]), np.zeros((1, 2)),
            np.array([1000.0, 300.0]), np.array([10.0]))
solve(p, criterion_from_config({'name': 'hill_langmuir', 'k': 3}))
print(imported, time.perf_counter() - t)
"""
_COLD_JOB = """
import json, sys
sys.path.insert(0, sys.argv[1])
from bench_solvers import CRITERIA, default_problem
from elbowsim.optimise.criteria import criterion_from_config
from elbowsim.optimise.solve import solve_all
table = solve_all(default_problem(), [criterion_from_config(e) for e in CRITERIA], ["global", "slsqp"],
                  slsqp={"start": 0.1})
print(json.dumps(table.attrs["wall_time_s"]))
"""


def cold_start() -> tuple[float, float]:
    """Seconds for a new process to import the solvers, and to import them and solve one Hill-Langmuir
    problem."""
    out = subprocess.run([sys.executable, "-c", _FIRST_SOLVE], capture_output=True, text=True, check=True)
    imported, first = (float(x) for x in out.stdout.split())
    return imported, first


def cold_job() -> dict[str, float]:
    """The optimise job's solver wall times (label/method -> seconds) in a new process."""
    out = subprocess.run([sys.executable, "-c", _COLD_JOB, str(Path(__file__).resolve().parent)],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--random-frames", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=20, help="global timing: best of this many runs")
    args = parser.parse_args()
    imported, first = cold_start()
    job = cold_job()
    print(f"python {platform.python_version()} on {platform.machine()}; SLSQP start 0.1, ftol 1e-10, "
          "maxiter 200; cvxpy CLARABEL")
    print(f"new process: import of the solvers {imported:.2f} s; import + first Hill-Langmuir solve {first:.2f} s")
    print("cold optimise job on the default 201 frames (new process, every criterion, global and SLSQP):")
    print("| criterion | global | SLSQP | global / SLSQP |")
    print("|---|---|---|---|")
    for entry in CRITERIA:
        label = criterion_from_config(entry).label
        g, s = job[f"{label}/global"], job[f"{label}/slsqp"]
        print(f"| {label} | {g * 1e3:.2f} ms | {s:.3f} s | {g / s:.4f} |")
    g_all = sum(v for k, v in job.items() if k.endswith("/global"))
    s_all = sum(v for k, v in job.items() if k.endswith("/slsqp"))
    print(f"| all | {g_all * 1e3:.2f} ms | {s_all:.3f} s | **{g_all / s_all:.4f}** |")
    print()
    print("| frames | criterion | global | global / frame | SLSQP | SLSQP / global | end to end | "
          "SLSQP worse (>1e-9) | global worse (>1e-9) | median diff | p95 diff | max diff | min diff | "
          "SLSQP failed | max certified gap | cvxpy |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for line in run(default_problem(), "default 201", args.repeats):
        print(line, flush=True)
    for line in run(random_problem(args.random_frames), f"random {args.random_frames}", max(args.repeats // 5, 1)):
        print(line, flush=True)


if __name__ == "__main__":
    main()
