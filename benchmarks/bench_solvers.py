"""Benchmark: global vs per-frame SLSQP vs batched cvxpy, on the default model and on random frames.

Run on demand (not a test):  .venv/bin/python benchmarks/bench_solvers.py [--random-frames 20000]
Prints a markdown table: wall times measured in the same run, their ratios, and the distribution of
objective differences (method - global) per criterion.
"""

from __future__ import annotations

import argparse
import platform
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from elbowsim.criteria import criterion_from_config
from elbowsim.problem import Problem
from elbowsim.solvers import solve

CRITERIA = [{"name": "sum_squared_activation"}, *({"name": "hill_langmuir", "k": k} for k in range(1, 5)),
            {"name": "activation_power", "p": 3}, {"name": "min_max_activation"}]
ROOT = Path(__file__).resolve().parents[1]


def default_problem() -> Problem:
    from elbowsim.model import ModelSettings, compute_frames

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


def timed(fn: Callable[[], pd.DataFrame]) -> tuple[pd.DataFrame, float]:
    start = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - start


def frame_objective(table: pd.DataFrame) -> np.ndarray:
    return table.drop_duplicates("time_s")["objective"].to_numpy()


def run(problem: Problem, name: str, repeats: int) -> list[str]:
    lines = []
    for entry in CRITERIA:
        crit = criterion_from_config(entry)
        ours, t_global = timed(lambda crit=crit: solve(problem, crit))
        for _ in range(repeats - 1):  # best of several runs: small problems are dominated by overhead
            t_global = min(t_global, timed(lambda crit=crit: solve(problem, crit))[1])
        slsqp, t_slsqp = timed(lambda crit=crit: solve(problem, crit, "slsqp", start=0.1))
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
            cv, t_cvx = timed(lambda crit=crit: solve(problem, crit, "cvxpy", solver="CLARABEL"))
            dc = frame_objective(cv)[ok] - g[ok]
            cvx = f"{t_cvx:.3f} s ({t_cvx / t_global:.0f}x); max diff {np.max(np.abs(dc)):.1e}"
        lines.append(
            f"| {name} | {crit.label} | {t_global * 1e3:.1f} ms | {t_global / problem.n_frames * 1e6:.1f} us | "
            f"{t_slsqp:.2f} s | {t_slsqp / t_global:.0f}x | "
            f"{np.sum(diff > 1e-9)} / {ok.sum()} | {np.median(diff):.1e} | {np.percentile(diff, 95):.1e} | "
            f"{diff.max():.1e} | {diff.min():.1e} | {failed} | "
            f"{np.nanmax(ours['certified_gap']):.1e} | {cvx} |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--random-frames", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=5, help="global timing: best of this many runs")
    args = parser.parse_args()
    print(f"python {platform.python_version()} on {platform.machine()}; SLSQP start 0.1, ftol 1e-10, "
          "maxiter 200; cvxpy CLARABEL")
    print("| frames | criterion | global | global / frame | SLSQP | SLSQP / global | SLSQP worse (>1e-9) | "
          "median diff | p95 diff | max diff | min diff | SLSQP failed | max certified gap | cvxpy |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for line in run(default_problem(), "default 201", args.repeats):
        print(line, flush=True)
    for line in run(random_problem(args.random_frames), f"random {args.random_frames}", 1):
        print(line, flush=True)


if __name__ == "__main__":
    main()
