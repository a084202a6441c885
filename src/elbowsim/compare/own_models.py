"""The cohort's prediction as the mean over the participants' own predictions.

When participants have their own model (their own hand load, a condition's load, per-participant
scaling), the cohort-mean EMG is compared with the mean of the predictions each participant's own model
makes, never with a model made for the cohort's mean that nobody performed. A participant without an
own model is predicted by the cohort model (it is theirs).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from elbowsim.compare.tables import (
    ACTIVATION_COLUMNS,
    MIN_CAPACITY_FRACTION,
    ZERO_CAPACITY_STATUS,
    capacity_mask,
    criterion_order,
    determined_rows,
    method_criterion_rows,
    require_columns,
    solved_frames,
)

# The columns averaged over the participants (each where that participant's row is determined).
MEAN_VALUES = ("activation", "normalised_force", "force_N", "moment_Nm")
# The solved status a mean row carries, per method (what solve writes for that method).
SOLVED_STATUS = {"global": "optimal", "slsqp": "local_optimum"}


def _participant_tables(activations: pd.DataFrame, own: Mapping[str, pd.DataFrame],
                        participants: Sequence[str]) -> list[tuple[pd.DataFrame, bool]]:
    """(activations, is the cohort model) per participant, in ``participants`` order."""
    return [(own[p], False) if p in own else (activations, True) for p in participants]


def cohort_prediction(activations: pd.DataFrame, participant_activations: Mapping[str, pd.DataFrame],
                      participants: Sequence[str], *,
                      min_capacity_fraction: float = MIN_CAPACITY_FRACTION,
                      frames: pd.DataFrame | None = None) -> pd.DataFrame:
    """The activations table of the cohort's prediction: per method, criterion, frame and muscle, the
    mean over ``participants`` of each one's own prediction (``participant_activations[p]``, else the
    cohort model ``activations``).

    Each participant contributes only where their row is determined (solved frame, active capacity >=
    ``min_capacity_fraction`` * F0: from ``frames`` for the cohort model, recovered from the table for an
    own model; see :func:`~elbowsim.compare.tables.predicted_table`). Columns: those of the activations
    table (``objective``: mean over the participants whose frame is solved) plus ``sd`` (SD of the
    activation over the participants, ddof = 1, NaN with one), ``n_participants`` (participants averaged)
    and ``n_own_models`` (how many of ``participants`` have their own model). A row nobody determined is
    NaN with status ``zero_capacity`` in a frame someone solved, else the first participant's status.
    """
    require_columns(activations, ACTIVATION_COLUMNS, "activations")
    if not participants:
        raise ValueError("cohort_prediction needs at least one participant (the participants with EMG)")
    unknown = sorted(set(participant_activations) - set(participants))
    if unknown:
        raise ValueError(f"own-model activations given for participants {unknown} who are not among the "
                         f"participants averaged {list(participants)}")
    for pid, table in participant_activations.items():
        require_columns(table, ACTIVATION_COLUMNS, f"activations of participant {pid}")
    tables = _participant_tables(activations, participant_activations, participants)
    n_own = sum(not cohort for _, cohort in tables)
    out = []
    for method in sorted(activations["method"].unique()):
        names = criterion_order(activations.loc[activations["method"] == method, "criterion"].unique())
        # Each table's low-capacity rows once for every criterion (the cohort model's from its frames).
        lows: dict[int, pd.DataFrame | None] = {}
        for table, is_cohort in tables:
            if id(table) not in lows:
                lows[id(table)] = capacity_mask(table, method=method, min_capacity_fraction=min_capacity_fraction,
                                                frames=frames if is_cohort else None)
        for criterion in names:
            out.append(_mean_rows(tables, method, criterion, lows, n_own))
    return pd.concat(out, ignore_index=True)


def _determined_values(table: pd.DataFrame, method: str, criterion: str, low: pd.DataFrame | None,
                       ) -> tuple[dict[str, pd.DataFrame], pd.Series, pd.DataFrame]:
    """Wide (time_s x muscle) tables of the :data:`MEAN_VALUES` of one table's determined rows, its solved
    frames' objective (NaN elsewhere) and its statuses."""
    sel = method_criterion_rows(table, method, criterion)
    ok = determined_rows(sel, low_capacity=low)
    wides = {v: sel.assign(**{v: sel[v].astype(float).where(ok)}).pivot(index="time_s", columns="muscle", values=v)
             .sort_index() for v in MEAN_VALUES if v in sel.columns}
    objective = sel.groupby("time_s")["objective"].first().astype(float).where(solved_frames(sel)).sort_index()
    return wides, objective, sel.pivot(index="time_s", columns="muscle", values="status").sort_index()


def _mean_rows(tables: Sequence[tuple[pd.DataFrame, bool]], method: str, criterion: str,
               lows: Mapping[int, pd.DataFrame | None], n_own: int) -> pd.DataFrame:
    """The cohort prediction's rows of one method and criterion; ``lows``: each table's low-capacity rows (by
    ``id``, :func:`~elbowsim.compare.tables.capacity_mask`)."""
    values: dict[str, list[pd.DataFrame]] = {v: [] for v in MEAN_VALUES}
    objectives, statuses = [], []
    done: dict[int, tuple[dict[str, pd.DataFrame], pd.Series, pd.DataFrame]] = {}
    for table, _ in tables:
        if id(table) not in done:  # the cohort model, shared by every participant without an own model
            done[id(table)] = _determined_values(table, method, criterion, lows[id(table)])
        wides, objective, status = done[id(table)]
        for v, wide in wides.items():
            values[v].append(wide)
        objectives.append(objective)
        statuses.append(status)
    values = {v: ws for v, ws in values.items() if len(ws) == len(tables)}
    index, columns = values["activation"][0].index, values["activation"][0].columns
    for pid_values in values.values():
        for i, wide in enumerate(pid_values):
            if not (np.allclose(wide.index.to_numpy(dtype=float), index.to_numpy(dtype=float), atol=1e-9)
                    and list(wide.columns) == list(columns)):
                raise ValueError(f"the participants' predictions for {method}/{criterion} are not on the same "
                                 f"frames and muscles (participant #{i + 1}: {len(wide.index)} frames, muscles "
                                 f"{list(wide.columns)}; first: {len(index)} frames, muscles {list(columns)}); "
                                 "every model must use the same model.n_frames, motion and active_muscles")
            pid_values[i] = wide.set_axis(index, axis=0)
    stack = np.stack([w.to_numpy(dtype=float) for w in values["activation"]])
    n = np.isfinite(stack).sum(axis=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # empty slices: NaN is the answer
        mean = {v: np.nanmean(np.stack([w.to_numpy(dtype=float) for w in ws]), axis=0)
                for v, ws in values.items() if ws}
        sd = np.nanstd(stack, axis=0, ddof=1) if len(stack) > 1 else np.full(stack.shape[1:], np.nan)
        objective = np.nanmean(np.stack([o.reindex(index).to_numpy(dtype=float) for o in objectives]), axis=0)
    sd = np.where(n > 1, sd, np.nan)
    any_solved = np.isfinite(np.stack([o.reindex(index).to_numpy(dtype=float) for o in objectives])).any(axis=0)
    first_status = statuses[0].reindex(index=index, columns=columns).to_numpy(dtype=object)
    status = np.where(n > 0, SOLVED_STATUS.get(method, "optimal"),
                      np.where(any_solved[:, None], ZERO_CAPACITY_STATUS, first_status))
    rows = []
    for j, muscle in enumerate(columns):
        part = {"criterion": criterion, "method": method, "time_s": index.to_numpy(dtype=float), "muscle": muscle}
        for v, m in mean.items():
            part[v] = m[:, j]
        part.update(status=status[:, j], objective=objective, sd=sd[:, j], n_participants=n[:, j],
                    n_own_models=n_own)
        rows.append(pd.DataFrame(part))
    table = pd.concat(rows, ignore_index=True)
    ordered = [c for c in ACTIVATION_COLUMNS if c in table.columns]
    return table[ordered + [c for c in table.columns if c not in ordered]]

