"""Criterion order, solved statuses and the determined-row selections."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from elbowsim.compare.tables import (
    J1,
    SOLVED_STATUSES,
    capacity_mask,
    criterion_order,
    predicted_activation_table,
    predicted_table,
    solved_frames,
    solved_rows,
)
from tests.compare.helpers import HILL, near_zero_capacity_table, real_status_table


def test_criterion_order_puts_j1_first_and_sorts_by_k():
    names = ["hill_langmuir_k10", "hill_langmuir_k2", "other", J1, "hill_langmuir_k1"]
    assert criterion_order(names) == [J1, "hill_langmuir_k1", "hill_langmuir_k2", "hill_langmuir_k10",
                                          "other"]



def test_solved_statuses_are_defined_once_and_cover_the_solver_outputs():
    assert SOLVED_STATUSES == {"optimal", "optimal_inaccurate", "local_optimum", "zero_capacity"}
    status = pd.Series(["optimal", "optimal_inaccurate", "local_optimum", "zero_capacity", "slsqp_failed",
                        "infeasible", "no_candidate", "cvxpy_infeasible"])
    assert solved_rows(status).tolist() == [True] * 4 + [False] * 4



def test_zero_capacity_rows_are_gaps_but_their_frame_stays_solved():
    acts = real_status_table()
    wide = predicted_activation_table(acts, method="global", criterion=HILL[3])
    assert np.isnan(wide.loc[0.02, "brachioradialis"])      # undetermined
    assert wide.loc[0.02, "biceps"] == pytest.approx(0.4)   # the frame is solved: other muscles kept
    assert wide.loc[[0.03]].isna().all(axis=None)            # infeasible frame
    slsqp = predicted_activation_table(acts, method="slsqp", criterion=HILL[3])
    assert slsqp.loc[0.01, "biceps"] == pytest.approx(0.32)  # local_optimum is solved
    assert slsqp.loc[[0.04]].isna().all(axis=None)           # slsqp_failed is not
    assert solved_frames(acts[acts["method"] == "global"]).tolist() == [True, True, True, False, True]



def test_a_low_capacity_mask_computed_once_gives_every_criterions_table():
    acts, _ = near_zero_capacity_table()
    mask = capacity_mask(acts, method="global", min_capacity_fraction=0.05)
    assert mask.to_numpy().sum() == 2  # the two 1 %-capacity frames of the brachioradialis
    for criterion in [J1, *HILL]:
        for value in ("activation", "normalised_force"):
            alone = predicted_table(acts, method="global", criterion=criterion, value=value)
            given = predicted_table(acts, method="global", criterion=criterion, value=value, low_capacity=mask)
            pd.testing.assert_frame_equal(given, alone)
    # The mask given is the one used: every row masked leaves nothing.
    everything = mask | True
    assert predicted_table(acts, method="global", criterion=J1, low_capacity=everything).isna().all(axis=None)
    assert capacity_mask(acts, method="global", min_capacity_fraction=0.0) is None
