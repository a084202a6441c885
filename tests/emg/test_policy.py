"""The data-quality policy on hand-built masks: which cycle is left out, and why."""

from __future__ import annotations

import numpy as np
import pytest

from elbowsim.emg.policy import (
    QualityPolicy,
    clipped_samples,
    cycle_exclusions,
    exclusion_counts,
    runs_of_equal,
)

FS = 100.0
BOUNDS = np.array([0.0, 2.0, 4.0, 6.0])  # three 2-s cycles of 200 samples (the boundary sample is shared)


DEFAULT = QualityPolicy()


def _reasons(filled=(), spoiled=(), flat=False, policy=DEFAULT, delay_s=0.0):
    n = 601
    f, s = np.zeros(n, bool), np.zeros(n, bool)
    f[list(filled)] = True
    s[list(spoiled)] = True
    return cycle_exclusions(BOUNDS, FS, filled=f, spoiled=s, flat=flat, policy=policy, delay_s=delay_s)


def test_filled_share_above_the_limit_leaves_the_cycle_out():
    policy = QualityPolicy(max_filled_fraction=0.02)
    # 201 samples span cycle 2 (200 to 400 inclusive): 4 filled is 2.0 % (kept), 5 is 2.5 % (left out).
    assert _reasons(filled=range(250, 254), policy=policy) == ["", "", ""]
    assert _reasons(filled=range(250, 255), policy=policy) == ["", "filled", ""]


def test_a_clipped_sample_spoils_its_cycle_and_flat_spoils_all():
    assert _reasons(spoiled=[450]) == ["", "", "clipped"]
    assert _reasons(spoiled=[450], filled=range(0, 100), flat=True) == ["flat"] * 3
    assert _reasons(spoiled=[450], filled=range(400, 500)) == ["", "", "clipped"]  # clipped counts first
    assert _reasons(flat=True, policy=QualityPolicy(exclude_flat=False)) == ["", "", ""]


def test_the_delay_moves_the_cycle_window_earlier():
    assert _reasons(spoiled=[195], delay_s=0.0) == ["clipped", "", ""]
    # With the EMG shifted 0.1 s later, cycle 1 reads 0-1.9 s and cycle 2 reads 1.9-3.9 s.
    assert _reasons(spoiled=[195], delay_s=0.1) == ["", "clipped", ""]


def test_counts():
    assert exclusion_counts(["", "flat", "clipped", "", "filled"]) == {
        "cycles_used": 2, "cycles_excluded_flat": 1, "cycles_excluded_clipped": 1, "cycles_excluded_filled": 1}


def test_clipped_samples_below_full_scale_and_at_the_rail():
    rng = np.random.default_rng(0)
    x = rng.standard_normal(1000)
    top = np.quantile(x, 0.8)
    flat_topped = np.minimum(x, top)
    clipped = clipped_samples(flat_topped, rail_mV=200.0, min_run=3)
    np.testing.assert_array_equal(clipped, x >= top)  # the full scale (200) is never reached
    assert not clipped_samples(x, rail_mV=200.0, min_run=3).any()  # a continuous signal meets its extreme once
    assert clipped_samples(np.r_[x, 250.0], rail_mV=200.0, min_run=3)[-1]  # at full scale: always clipped
    assert not clipped_samples(np.full(10, 3.0), rail_mV=None, min_run=3).any()  # constant: flat, not clipped


@pytest.mark.parametrize("min_run", [2, 3, 5])
def test_runs_of_equal_against_brute_force(min_run):
    x = np.array([1, 1, 2, 3, 3, 3, 4, 5, 5, 5, 5, 6, 6], dtype=float)
    brute = []
    i = 0
    while i < len(x):
        j = i
        while j + 1 < len(x) and x[j + 1] == x[i]:
            j += 1
        if j - i + 1 >= min_run:
            brute.append((i, j + 1))
        i = j + 1
    assert runs_of_equal(x, min_run) == brute
