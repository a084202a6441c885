"""Suite-wide rules.

- In CI (``CI=true``) nothing may skip: a test that would skip (a missing fixtures folder, a SLURM or a
  browser that cannot start, an optional package missing from the lock) fails instead, with its reason, so a
  green CI means every check ran.
- The shared pipeline runs (tests/pipelines.py) start in the background as soon as the collected tests
  need them (the first while the others are being collected), and the tests that read them run after the
  others (in the order the runs are made), so the suite's unit tests, and then the tests of the runs already
  made, run meanwhile.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from devtools.checkout import stop_all
from tests.pipelines import RUNS, by_last_run

IN_CI = os.environ.get("CI") == "true"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if IN_CI and report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        report.outcome = "failed"
        report.longrepr = f"skipped in CI, where every test must run (CI=true): {reason}"


def _base(config: pytest.Config, name: str) -> Path:
    return config._tmp_path_factory.mktemp(name.removesuffix("_run"), numbered=False)


def pytest_itemcollected(item: pytest.Item) -> None:
    # The first run starts with the first test collected that reads it, while the others are collected (about
    # 5 s of imports); the rest once all are collected, in ORDER. A test deselected later (-k, -m) may have
    # started it for nothing: the session's end stops it.
    first = RUNS.ORDER[0]
    if not item.config.option.collectonly and first in getattr(item, "fixturenames", ()) and first not in RUNS.queued:
        RUNS.start({first: _base(item.config, first)})


def pytest_collection_modifyitems(session: pytest.Session, config: pytest.Config, items: list[pytest.Item]) -> None:
    if config.option.collectonly:
        return
    needed = {name for item in items for name in getattr(item, "fixturenames", ()) if name in RUNS.builds}
    RUNS.start({name: _base(config, name) for name in needed - RUNS.queued})
    items[:] = by_last_run(items, RUNS.ORDER)


def pytest_unconfigure(config: pytest.Config) -> None:
    stop_all()  # a session that ends (or is interrupted) before a run finishes leaves no Snakemake behind


def _run(request: pytest.FixtureRequest, name: str):
    base = request.config._tmp_path_factory.getbasetemp() / name.removesuffix("_run")
    base.mkdir(parents=True, exist_ok=True)  # used only when collection did not start the run
    return RUNS.result(name, base)


def _shared(name: str, doc: str):
    """A session fixture that waits for the shared run ``name`` (tests/pipelines.py) and returns it."""

    def fixture(request):
        return _run(request, name)

    fixture.__doc__ = doc
    return pytest.fixture(scope="session", name=name)(fixture)


demo_run = _shared("demo_run", "The demo pipeline as shipped (small uncertainty design), run once: tests only read it.")
restart_run = _shared("restart_run", "A second cold demo run with a one-participant cohort, killed part-way and resumed.")
real_run = _shared("real_run", "The bundled real cohort (data/raw/noraxon-real) through its scenario.")
cohorts_run = _shared("cohorts_run", "Every other cohort the workflow tests need, in one --keep-going run.")
deployed_run = _shared("deployed_run", "The .test/ configuration deployed outside the repository, the workflow a module.")
