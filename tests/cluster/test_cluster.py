"""The demo pipeline through profiles/slurm on a real single-node SLURM, against a local run.

One cluster run and one local run of the demo are shared by the tests of this module.
"""

from __future__ import annotations

import re
import subprocess
import time
from collections import Counter

import pytest

from tests.cluster.helpers import (
    CLUSTER_ARGS,
    cluster_snakemake,
    differing_tables,
    result_files,
    run_id,
    slurm_jobs,
    submissions,
)
from tests.workflow_helpers import SNAKEMAKE, copy_repo, planned_jobs, snakemake

pytestmark = pytest.mark.cluster

EXECUTED_RULE = re.compile(r"^\s*(local)?rule (\w+):$", re.M)


@pytest.fixture(scope="module")
def demo_runs(slurm, tmp_path_factory):
    base = tmp_path_factory.mktemp("cluster-demo")
    local, cluster = copy_repo(base / "local"), copy_repo(base / "cluster")
    planned = planned_jobs(cluster)
    # One after the other: two report notebooks starting at once on one host can race for kernel ports.
    snakemake(local, "--cores", "2")
    proc = cluster_snakemake(cluster)
    return local, cluster, proc.stdout + proc.stderr, planned


def test_every_non_local_job_went_through_sbatch(demo_runs):
    _, _, output, planned = demo_runs
    jobs = submissions(output)
    seen = slurm_jobs(run_id(output))
    # What Snakemake says it submitted is what SLURM ran, and every one of them completed.
    assert {j.slurm_id for j in jobs} == set(seen)
    assert all(state == "COMPLETED" for state, _ in seen.values()), seen
    # The jobs inside the SLURM jobs (their kept logs) and the local ones add up to the whole plan.
    remote = Counter()
    for job in jobs:
        remote.update(rule for local, rule in EXECUTED_RULE.findall(job.log.read_text()) if not local)
    local = Counter(rule for is_local, rule in EXECUTED_RULE.findall(output) if is_local)
    assert set(local) == {"emg_participant_usable", "emg_cohort", "report_notebook", "report_html", "all"}
    assert remote + local == Counter(planned)
    # 15 participants fit in one bundle of group-components: 1 group job + model, optimise, compare.
    assert len(jobs) == 4
    assert sum(comment.startswith("rule_participant") for _, comment in seen.values()) == 1, seen


def test_cluster_results_are_byte_identical_to_a_local_run(demo_runs):
    local, cluster, _, _ = demo_runs
    assert result_files(cluster) == result_files(local)
    assert not differing_tables(local, cluster)
    assert (cluster / "report/demo/index.html").exists()


def test_cancelled_job_is_detected_and_rerun(demo_runs):
    local, cluster, _, _ = demo_runs
    for stage in ("results/demo/optimisation", "results/demo/comparison", "results/demo/report", "report"):
        subprocess.run(["rm", "-rf", str(cluster / stage)], check=True)
    proc = subprocess.Popen([SNAKEMAKE, *CLUSTER_ARGS], cwd=cluster, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    cancelled = wait_and_cancel("rule_optimise_wildcards_demo", timeout_s=300)
    out, _ = proc.communicate(timeout=600)
    assert proc.returncode != 0, out[-3000:]
    # Reported as a failure on the node: SLURM's state, and the path of the job's SLURM log.
    error = out.split("Error in rule optimise:", 1)[1]
    assert f"SLURM-job '{cancelled}' failed, SLURM status is: 'CANCELLED'" in error, out[-3000:]
    assert str(cluster / f".snakemake/slurm_logs/rule_optimise/demo/{cancelled}.log") in error
    assert not (cluster / "results/demo/optimisation/activations.csv").exists()
    # The next invocation plans the cancelled job again and completes the pipeline.
    assert planned_jobs(cluster).get("optimise") == 1
    again = cluster_snakemake(cluster)
    assert any(j.log.parts[-3] == "rule_optimise" for j in submissions(again.stdout + again.stderr))
    assert "Nothing to be done" in (lambda p: p.stdout + p.stderr)(snakemake(cluster, "-n"))
    assert not differing_tables(local, cluster)


def wait_and_cancel(comment_prefix: str, timeout_s: float) -> str:
    """scancel the first queued or running job whose comment starts with the prefix; its SLURM id."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        out = subprocess.run(["squeue", "--noheader", "--format=%i|%T|%k"], capture_output=True, text=True,
                             check=True).stdout
        for line in out.splitlines():
            job_id, state, comment = line.split("|", 2)
            if comment.startswith(comment_prefix) and state in {"PENDING", "RUNNING", "CONFIGURING"}:
                subprocess.run(["scancel", job_id], check=True)
                return job_id
        time.sleep(0.2)
    raise AssertionError(f"no {comment_prefix} job appeared in squeue within {timeout_s} s")
