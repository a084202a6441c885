"""Cluster benchmark: a simulated cohort through profiles/slurm, with and without grouping, against a local run.

Run from the repository root inside the environment (on demand; not part of the tests), as root on a
Debian host without a SLURM of its own (tests/cluster/slurm.sh starts a single-node one), or on a host
where `sinfo` already answers (that cluster is used as it is):

    .venv/bin/python benchmarks/bench_cluster.py [--participants 300] [--skip-ungrouped]

It simulates the cohort once (elbowsim.synthetic, in a temporary copy of the repository; nothing is
written to the checkout), then runs the whole pipeline on it three times: locally with --cores 2, through
the SLURM profile with its grouping (group-components participant: 20), and with one participant per
SLURM job (group-components participant=1). It prints wall time, SLURM jobs submitted, the extra wall
time per submitted job against the local run, and the per-participant cost against the local run
(target with grouping: <= 1.2x).
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).parent / "snakemake")
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))
from bench_workflow import large_cohort  # noqa: E402  (one simulated-cohort recipe for both benchmarks)

from tests.cluster.helpers import CLUSTER_ARGS, SLURM_SH, SUBMITTED  # noqa: E402
from tests.workflow_helpers import copy_repo  # noqa: E402


def run(work: Path, *args: str) -> tuple[float, str]:
    start = time.perf_counter()
    proc = subprocess.run([SNAKEMAKE, *args], cwd=work, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if proc.returncode != 0:
        sys.exit(f"snakemake {' '.join(args)} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return seconds, proc.stdout + proc.stderr


def slurm_running() -> bool:
    return shutil.which("sinfo") is not None and subprocess.run(
        ["sinfo", "--noheader"], capture_output=True).returncode == 0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--participants", type=int, default=300)
    parser.add_argument("--skip-ungrouped", action="store_true", help="leave out the one-participant-per-job run")
    args = parser.parse_args()
    n = args.participants
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        state = None
        if not slurm_running():
            state = tmp / "slurm"
            subprocess.run([str(SLURM_SH), "start", str(state)], check=True)
        try:
            base = copy_repo(tmp / "local")
            start = time.perf_counter()
            configfile = large_cohort(base, n)
            print(f"simulating {n} participants: {time.perf_counter() - start:.0f} s (not part of the runs)")
            copies = {"grouped": tmp / "grouped", "ungrouped": tmp / "ungrouped"}
            for work in copies.values():
                copy_repo(work)
                shutil.copytree(base / "data/raw/large", work / "data/raw/large")
                shutil.copy(base / configfile, work / configfile)
            local_s, _ = run(base, "--cores", "2", "--configfile", configfile)
            rows = [("local, --cores 2", local_s, 0)]
            cases = [("SLURM, group-components participant=20 (profile)", copies["grouped"], ())]
            if not args.skip_ungrouped:
                cases.append(("SLURM, group-components participant=1", copies["ungrouped"],
                              ("--group-components", "participant=1")))
            for label, work, extra in cases:
                seconds, output = run(work, *CLUSTER_ARGS, "--configfile", configfile, *extra)
                rows.append((label, seconds, len(SUBMITTED.findall(output))))
                same = subprocess.run(["diff", "-r", "-q", "-x", "benchmarks", str(base / "results/large"),
                                       str(work / "results/large")], capture_output=True, text=True)
                if same.returncode != 0:
                    sys.exit(f"{label}: results differ from the local run:\n{same.stdout[-2000:]}")
        finally:
            if state is not None:
                subprocess.run([str(SLURM_SH), "stop", str(state)], check=False)
    print(f"\n{n} simulated participants, whole pipeline (results identical to the local run's):\n")
    print("| run | wall s | SLURM jobs | s per participant | x local | extra s per SLURM job |")
    print("|---|---|---|---|---|---|")
    for label, seconds, jobs in rows:
        extra = f"{(seconds - local_s) / jobs:.1f}" if jobs else "-"
        print(f"| {label} | {seconds:.0f} | {jobs or '-'} | {seconds / n:.2f} | {seconds / local_s:.2f} | {extra} |")
    print("\ntarget: per-participant cost with grouping <= 1.2 x local")


if __name__ == "__main__":
    main()
