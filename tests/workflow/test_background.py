"""The suite's background runs (tests/pipelines.py): each run's preparation goes ahead of the runs before it,
the runs themselves one after the other, and a failure in either part reaches the tests that need it."""

from __future__ import annotations

import threading
from pathlib import Path

import pytest

from tests.pipelines import Background


def test_a_run_is_prepared_while_the_one_before_it_runs_and_failures_are_reported(tmp_path):
    events: list[str] = []
    second_prepared = threading.Event()

    def first(base: Path):
        events.append("prepare first")
        yield
        assert second_prepared.wait(10), "the second run was not prepared while the first one ran"
        events.append("run first")
        return "first"

    def second(base: Path):
        events.append("prepare second")
        second_prepared.set()
        yield
        events.append("run second")
        return base.name

    def broken_preparation(base: Path):
        raise OSError("no space left")
        yield

    def broken_run(base: Path):
        yield
        raise RuntimeError("snakemake failed")

    runs = Background({"demo_run": first, "cohorts_run": second, "real_run": broken_preparation,
                       "restart_run": broken_run})
    runs.start({name: tmp_path / name for name in ("restart_run", "cohorts_run", "demo_run", "real_run")})
    assert runs.result("demo_run", tmp_path / "demo_run") == "first"
    assert runs.result("cohorts_run", tmp_path / "cohorts_run") == "cohorts_run"
    assert events.index("prepare second") < events.index("run first")
    assert events.index("run first") < events.index("run second")  # one run at a time, in ORDER
    with pytest.raises(AssertionError, match="shared pipeline run real_run .* failed: no space left"):
        runs.result("real_run", tmp_path / "real_run")
    with pytest.raises(AssertionError, match="shared pipeline run restart_run .* failed: snakemake failed"):
        runs.result("restart_run", tmp_path / "restart_run")


def test_the_tests_of_a_run_go_after_the_unit_tests_each_by_the_last_run_it_reads():
    from types import SimpleNamespace

    from tests.pipelines import by_last_run

    order = ("demo_run", "restart_run", "cohorts_run")
    names = {"unit": ["tmp_path"], "demo": ["demo_run"], "both": ["cohorts_run", "demo_run"],
             "restart": ["restart_run", "tmp_path"], "unit2": [], "demo2": ["demo_run"]}
    items = [SimpleNamespace(name=n, fixturenames=f) for n, f in names.items()]
    assert [i.name for i in by_last_run(items, order)] == ["unit", "unit2", "demo", "demo2", "restart", "both"]
