"""The claims on arrays (compare.claim_checks): tables in any column order give the same arrays, and a
claim with nothing determined says so instead of naming a muscle."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from elbowsim.compare.claim_checks import KS, CohortEmg, Curves, claim_c1, claim_c4, j1_j2_arrays
from elbowsim.compare.tables import J1, hill_criterion

T = np.linspace(0.0, 2.0, 5)
MUSCLES = ["biceps", "brachioradialis", "triceps"]


def _tables(rng: np.random.Generator, shuffle: bool) -> dict[str, pd.DataFrame]:
    out = {}
    for name in (J1, *(hill_criterion(k) for k in KS)):
        table = pd.DataFrame(rng.uniform(0, 1, (len(T), 3)), index=pd.Index(T, name="time_s"), columns=MUSCLES)
        out[name] = table[MUSCLES[::-1]] if shuffle and name != J1 else table
    return out


def test_tables_in_another_column_order_are_aligned_with_j1():
    """Each J2,k table with its columns reversed gives, muscle by muscle, the differences computed by hand
    against J1's same muscle (not against the column in the same position)."""
    tables = _tables(np.random.default_rng(3), shuffle=True)
    c1 = j1_j2_arrays(Curves.of_tables(tables), None, KS)
    row = 0
    for k in KS:
        for m in MUSCLES:
            da = tables[hill_criterion(k)][m].to_numpy() - tables[J1][m].to_numpy()
            assert (c1["k"][row], c1["muscle"][row]) == (k, m)
            assert c1["rms_activation"][row] == pytest.approx(np.sqrt(np.mean(da**2)), abs=1e-15)
            assert c1["max_activation"][row] == pytest.approx(np.max(np.abs(da)), abs=1e-15)
            assert c1["max_activation_time_s"][row] == T[np.argmax(np.abs(da))]
            row += 1


def test_c1_with_no_determined_frame_names_the_problem():
    tables = {name: t * np.nan for name, t in _tables(np.random.default_rng(4), shuffle=False).items()}
    curves = Curves.of_tables(tables)
    with pytest.raises(ValueError, match="claim C1: .* undefined everywhere .*min_capacity_fraction"):
        claim_c1(j1_j2_arrays(curves, curves, KS), "normalised_force", 0.05, 0.01)


def test_c4_takes_the_first_largest_k4_rmse_and_refuses_without_triceps():
    """k = 4 fits the (zero) EMG exactly, so C4 turns on which muscle's k = 4 RMSE is largest: with a tie,
    the first in the metrics' order, as a table's idxmax."""
    tables = _tables(np.random.default_rng(5), shuffle=False)
    tables[hill_criterion(4)] = tables[hill_criterion(4)] * 0.0
    curves = Curves.of_tables(tables)
    emg = CohortEmg(time_s=T, curves={m: np.zeros(len(T)) for m in MUSCLES}, counts_text="")
    assert claim_c4(curves, emg, {"triceps": 0.3, "biceps": 0.3, "brachioradialis": 0.1}, 0.5, 1.5)["holds"]
    assert not claim_c4(curves, emg, {"biceps": 0.3, "triceps": 0.3, "brachioradialis": 0.1}, 0.5, 1.5)["holds"]
    with pytest.raises(ValueError, match="muscle 'triceps'"):
        claim_c4(curves, emg, {"biceps": 0.3}, 0.5, 1.5)
