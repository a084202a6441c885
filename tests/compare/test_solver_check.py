"""The SLSQP-vs-global comparison counted by hand, with the solver's real status values."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from elbowsim.compare.solver_check import solver_comparison
from elbowsim.compare.tables import J1
from tests.compare.helpers import HILL, MUSCLES, activation_table, claims_curves, real_status_table


def test_solver_comparison_counts_differing_frames_and_gaps_by_hand():
    t = np.linspace(0, 0.2, 21)
    a = {m: np.full(t.size, 0.1) for m in MUSCLES}
    obj = np.full(t.size, 0.03)
    global_rows = activation_table({HILL[1]: a}, t=t, objective={HILL[1]: obj})
    a_s = {m: v.copy() for m, v in a.items()}
    a_s["biceps"][[2, 5]] += 0.01          # activation differs in frames 2 and 5
    a_s["triceps"][7] += 5e-5              # below the 1e-4 tolerance: same
    obj_s = obj.copy()
    obj_s[[2, 5]] += [0.002, 0.004]
    obj_s[9] += 1e-6                       # objective worse by more than 1e-9: differs
    obj_s[11] += 1e-12                     # within tolerance: same
    status = np.full(t.size, "optimal", dtype=object)
    status[15] = "iteration_limit"         # SLSQP failed: differs
    slsqp_rows = activation_table({HILL[1]: a_s}, t=t, method="slsqp", status={HILL[1]: status},
                                  objective={HILL[1]: obj_s})
    out = solver_comparison(pd.concat([global_rows, slsqp_rows]))
    row = out.iloc[0]
    assert row["criterion"] == HILL[1]
    assert row["n_frames_compared"] == 21
    assert row["n_frames_differ"] == 4
    assert row["share_differ"] == pytest.approx(4 / 21)
    assert row["n_slsqp_failed"] == 1
    assert row["n_both_solved"] == 20
    gaps = np.delete(obj_s - obj, 15)
    assert row["median_objective_gap"] == pytest.approx(np.median(gaps), abs=1e-15)
    assert row["max_objective_gap"] == pytest.approx(0.004)
    assert row["max_activation_difference"] == pytest.approx(0.01)



def test_solver_comparison_needs_both_methods():
    acts = activation_table({J1: claims_curves()[J1]})
    with pytest.raises(ValueError, match="both methods 'global' and 'slsqp'"):
        solver_comparison(acts)



def test_solver_comparison_on_real_status_values():
    out = solver_comparison(real_status_table()).iloc[0]
    assert out["n_frames"] == 5
    assert out["n_infeasible"] == 1
    assert out["n_global_not_solved"] == 1        # the infeasible frame only, not the zero-capacity one
    assert out["n_frames_compared"] == 4
    assert out["n_both_solved"] == 3              # local_optimum counts as solved
    assert out["n_slsqp_failed"] == 1             # frame 0.04
    assert out["n_slsqp_worse"] == 1              # 1e-3 at 0.01; 1e-12 at 0.00 is within 1e-9
    assert out["share_slsqp_worse"] == pytest.approx(1 / 3)
    assert out["n_slsqp_better"] == 0
    assert out["median_objective_gap"] == pytest.approx(1e-12, abs=1e-15)
    assert out["max_objective_gap"] == pytest.approx(1e-3)
    assert out["median_objective_gap_worse"] == pytest.approx(1e-3)
    assert out["max_activation_difference"] == pytest.approx(0.02)
    assert out["n_frames_activation_differ"] == 1
    assert out["n_frames_differ"] == 2            # 0.01 (worse) and 0.04 (failed)
    assert out["share_differ"] == pytest.approx(2 / 4)



def test_objective_tolerance_is_relative_for_large_objectives():
    acts = real_status_table()
    acts["objective"] = acts["objective"] * 1e7     # objectives ~1e6: tolerance 1e-9 * |J| ~ 1e-3
    is_global, at = acts["method"] == "global", acts["time_s"] == 0.01
    acts.loc[~is_global & at, "objective"] = acts.loc[is_global & at, "objective"].iloc[0] + 1e-4
    out = solver_comparison(acts).iloc[0]
    # Gaps of 1e-5 (t = 0) and 1e-4 (t = 0.01) exceed 1e-9 absolute but not 1e-9 relative: not worse.
    assert out["n_slsqp_worse"] == 0
    assert out["max_objective_gap"] == pytest.approx(1e-4, rel=1e-3)

