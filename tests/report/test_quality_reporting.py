"""The report's data-quality pieces: cycle counts per muscle and whom the model is scaled to."""

from __future__ import annotations

import pandas as pd

from elbowsim.report.content import model_scaling_html
from elbowsim.report.summaries import cycle_counts

ANTHRO = {"body_mass_kg": 75.0, "height_m": 1.8, "n_participants": 3}


def test_cycle_counts_sum_the_task_rows_per_muscle():
    qc = pd.DataFrame({
        "participant": ["P1", "P1", "P2", "P2", "P3"],
        "kind": ["task", "mvc", "task", "task", None],  # P3: an excluded participant's row
        "muscle": ["biceps", "biceps", "biceps", "triceps", None],
        "cycles_used": [10, 0, 4, 10, None], "cycles_excluded_flat": [0, 0, 0, 0, None],
        "cycles_excluded_clipped": [0, 0, 5, 0, None], "cycles_excluded_filled": [0, 0, 1, 0, None]})
    out = cycle_counts(qc).set_index("muscle")
    assert out.loc["biceps"].to_dict() == {"cycles_used": 14, "cycles_excluded_flat": 0, "cycles_excluded_clipped": 5,
                                           "cycles_excluded_filled": 1}
    assert out.loc["triceps", "cycles_used"] == 10 and list(out.index) == ["biceps", "triceps"]


def test_the_report_says_when_the_model_is_scaled_to_more_participants_than_the_emg():
    exclusions = pd.DataFrame({"participant": ["P3"], "reason": ["no MVC"]})
    text = model_scaling_html(ANTHRO, ["P1", "P2"], exclusions)
    assert "scaled to all 3 participants" in text and "the 2 participants with usable EMG" in text
    assert "left out of the EMG: P3" in text
    same = model_scaling_html(ANTHRO, ["P1", "P2", "P3"], exclusions.iloc[0:0])
    assert "scaled to all" not in same and "These are the participants whose EMG is averaged" in same
