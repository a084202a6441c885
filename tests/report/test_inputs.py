"""Every raw input of the cohort as configured, for the report's provenance table."""

from __future__ import annotations

import pandas as pd

from elbowsim.report.inputs import provenance_paths


def test_provenance_paths_are_as_configured_outside_the_repository_and_with_own_events_files():
    cohort = {"raw_dir": "/lab/store/elbow", "participants": "/lab/store/elbow/participants.csv",
              "trials": "sheets/trials.csv", "events_file": "../events/cohort_events.csv"}
    people = pd.DataFrame({"participant": ["R01", "R02", "R03"], "events_file": ["R01/events.csv", None, "NA"]})
    trials = pd.DataFrame({"file": ["R01/task.csv.gz", "R02/task.csv.gz", "R01/task.csv.gz"]})
    assert provenance_paths(cohort, people, trials) == sorted([
        "/lab/store/elbow/participants.csv", "sheets/trials.csv", "/lab/store/elbow/R01/task.csv.gz",
        "/lab/store/elbow/R02/task.csv.gz", "../events/cohort_events.csv", "/lab/store/elbow/R01/events.csv"])
    relative = {**cohort, "raw_dir": "../data/elbow", "events_file": None}
    paths = provenance_paths(relative, people.drop(columns="events_file"), trials)
    assert "../data/elbow/R02/task.csv.gz" in paths and len(paths) == 4
