"""The demo cohort's demographics: drawn so that the sample matches the paper's cohort statistics."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def _standardised(draws: np.ndarray, mean: float, sd: float) -> np.ndarray:
    z = (draws - draws.mean()) / draws.std(ddof=1)
    return mean + sd * z


def _match_rounded(values: np.ndarray, step: float, mean: float, sd: float, mean_dp: int, sd_dp: int,
                   rng: np.random.Generator) -> np.ndarray:
    """Values on a ``step`` grid whose sample mean and SD (ddof=1) round to the targets."""
    out = np.round(values / step) * step
    for _ in range(10000):
        m, s = out.mean(), out.std(ddof=1)
        if round(m, mean_dp) == round(mean, mean_dp) and round(s, sd_dp) == round(sd, sd_dp):
            return np.round(out, 10)
        # nudge the value that moves mean and SD most towards their targets
        i = int(rng.integers(len(out)))
        sign = np.sign(mean - m) if round(m, mean_dp) != round(mean, mean_dp) else (
            np.sign(out[i] - m) * np.sign(sd - s))
        out[i] += (sign or 1.0) * step
    raise RuntimeError("could not match the demographic targets; change the seed")


def _ages(rng: np.random.Generator, n: int, low: int, high: int, mean: float, sd: float) -> np.ndarray:
    """Integer ages spanning exactly low..high whose mean and SD (ddof=1) match to 1 dp."""

    def loss(a: np.ndarray) -> float:
        return abs(a.sum() - round(mean * n)) + abs(a.std(ddof=1) - sd)

    def matched(a: np.ndarray) -> bool:
        return round(a.mean(), 1) == mean and round(a.std(ddof=1), 1) == sd

    # The local search can stall in a local minimum; restart from a fresh draw (still seeded).
    for _restart in range(50):
        ages = np.clip(np.round(_standardised(rng.gamma(2.0, 1.0, n), mean, sd)), low, high)
        lo_i, hi_i = int(np.argmin(ages)), int(np.argmax(ages))
        ages[lo_i], ages[hi_i] = low, high
        inner = [i for i in range(n) if i not in (lo_i, hi_i)]
        # The current state's loss, whether it matches, and its inner ages on a bound, kept between steps: a
        # step changes at most ages i and j (the same draws and decisions as evaluating them every step).
        current, done = loss(ages), matched(ages)
        on_bound = {k for k in inner if not low < ages[k] < high}
        for _ in range(20000):
            if done:
                return ages.astype(int)
            # single steps fix the sum; paired opposite steps change the spread at a fixed sum
            i, j = rng.choice(inner, 2, replace=False)
            proposal = ages.copy()
            proposal[i] += rng.choice([-1, 1])
            if rng.random() < 0.5:
                proposal[j] -= proposal[i] - ages[i]
            if on_bound - {i, j} or not (low < proposal[i] < high and low < proposal[j] < high):
                continue
            candidate = loss(proposal)
            if candidate < current:
                ages, current, done = proposal, candidate, matched(proposal)
                on_bound -= {i, j}
    raise RuntimeError(f"could not draw {n} ages in {low}-{high} with mean {mean} and SD {sd}; try another seed")


def draw_demographics(rng: np.random.Generator, ids: Sequence[str], match_paper: bool = True) -> list[dict[str, str]]:
    """Participants sheet rows. With ``match_paper`` they match the paper's cohort: aged 23-42,
    27.8 +/- 5.0 years, 179.2 +/- 10.6 cm, 72 +/- 15.3 kg (sample mean and SD, ddof=1, to the printed
    precision). Without (the 5-participant hostile cohort cannot match them), plain plausible draws."""
    n = len(ids)
    male = rng.random(n) < 0.75
    height_draw = np.where(male, rng.normal(180.0, 7.0, n), rng.normal(167.0, 6.0, n))
    bmi = np.clip(rng.lognormal(math.log(22.5), 0.12, n), 18.5, 32.0)
    if match_paper:
        height_cm = _match_rounded(_standardised(height_draw, 179.2, 10.6), 0.1, 179.2, 10.6, 1, 1, rng)
        mass_draw = bmi * (height_cm / 100.0) ** 2  # keeps the height-mass correlation through standardising
        mass = _match_rounded(_standardised(mass_draw, 72.0, 15.3), 0.1, 72.0, 15.3, 0, 1, rng)
        ages = _ages(rng, n, 23, 42, 27.8, 5.0)
    else:
        height_cm = np.round(height_draw, 1)
        mass = np.round(bmi * (height_cm / 100.0) ** 2, 1)
        ages = rng.integers(23, 43, n)
    right = rng.random(n) < 0.9
    return [{"participant": pid, "age_years": str(int(ages[i])), "sex": "M" if male[i] else "F",
             "height_m": f"{height_cm[i] / 100.0:.3f}", "mass_kg": f"{mass[i]:.1f}",
             "dominant_arm": "right" if right[i] else "left"} for i, pid in enumerate(ids)]
