"""A Snakemake script job's log receives the traceback of an uncaught exception, and the job still fails."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _run(tmp_path: Path, body: str) -> tuple[subprocess.CompletedProcess[str], str]:
    log = tmp_path / "logs" / "job.log"
    script = tmp_path / "job.py"
    script.write_text(textwrap.dedent(f"""\
        from elbowsim.runlog import log_to

        log = log_to({str(log)!r})
        log.info("started")
        """) + textwrap.dedent(body))
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=ROOT, timeout=60)
    return done, log.read_text()


def test_an_uncaught_exception_goes_to_the_log_with_its_traceback_and_fails_the_job(tmp_path: Path) -> None:
    done, log = _run(tmp_path, """\
        def compute(table):
            return table["missing column"]

        compute({})
        """)
    assert done.returncode == 1
    assert log.startswith("INFO started\n")
    assert "Traceback (most recent call last):" in log
    assert "in compute" in log and "KeyError: 'missing column'" in log
    assert "uncaught KeyError" in log
    # stderr gets it once, not twice (the logger's stream handler replaces Python's own print-out)
    assert done.stderr.count("Traceback (most recent call last):") == 1


def test_a_successful_job_logs_no_traceback_and_exits_0(tmp_path: Path) -> None:
    done, log = _run(tmp_path, 'log.info("finished")\n')
    assert done.returncode == 0, done.stderr
    assert log == "INFO started\nINFO finished\n"


def test_system_exit_keeps_its_message_and_status(tmp_path: Path) -> None:
    done, log = _run(tmp_path, 'raise SystemExit("participant P03 is unusable")\n')
    assert done.returncode == 1
    assert "participant P03 is unusable" in done.stderr
    assert "Traceback" not in log


def test_a_failing_snakemake_script_job_leaves_its_traceback_in_the_rules_log(tmp_path: Path) -> None:
    # The real case: Snakemake's `script:` runs the adapter in its own Python process, whose stderr the rule's
    # log does not capture.
    (tmp_path / "job.py").write_text(textwrap.dedent("""\
        from elbowsim.runlog import log_to

        log = log_to(snakemake.log[0])
        log.info("reading %s", snakemake.input[0])
        rows = {}
        rows["criterion"]
        """))
    (tmp_path / "in.txt").write_text("x\n")
    (tmp_path / "Snakefile").write_text(textwrap.dedent("""\
        rule job:
            input: "in.txt"
            output: "out.txt"
            log: "logs/job.log"
            script: "job.py"
        """))
    snakemake = Path(sys.executable).with_name("snakemake")
    done = subprocess.run([str(snakemake), "--cores", "1", "--quiet", "all"], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode != 0
    log = (tmp_path / "logs" / "job.log").read_text()
    assert log.startswith("INFO reading in.txt\n")
    assert "Traceback (most recent call last):" in log and "KeyError: 'criterion'" in log
    assert not (tmp_path / "out.txt").exists()
