"""A geometry table (``model.geometry.source: table``) computed from an OpenSim model.

``elbowsim geometry-table`` writes, for every head of ``model.opensim.heads``, the moment arm and the
musculotendon length on an angle grid, from OpenSim's own path computation. The bundled default table
(``resources/geometry/holzbaur2005-mobl41.csv``) was made this way from the MoBL-ARMS 4.1 model, and a
test in ``tests/opensim`` regenerates it and compares.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from elbowsim.model.geometry import TABLE_COLUMNS
from elbowsim.model.opensim_model import evaluate_opensim
from elbowsim.model.settings import OpenSimSettings

# The paper's muscles as the MoBL-ARMS 4.1 model names their heads, and the posture of the paper's task
# (upper arm vertical along the trunk, forearm neutral, wrist straight).
MOBL_HEADS = {"biceps": ("BIClong", "BICshort"), "brachialis": ("BRA",), "brachioradialis": ("BRD",),
              "triceps": ("TRIlong", "TRIlat", "TRImed")}
MOBL_POSTURE_DEG = {"elv_angle": 90.0, "shoulder_elv": 0.0, "shoulder_rot": 0.0, "pro_sup": 0.0,
                    "deviation": 0.0, "flexion": 0.0}
DECIMALS = 7  # 0.1 micrometre: far below any difference between models


def geometry_table(cfg: OpenSimSettings, angles_deg: np.ndarray) -> pd.DataFrame:
    """Per angle and head: ``TABLE_COLUMNS`` (the head's name in ``muscle``), static posture."""
    zero = np.zeros_like(angles_deg, dtype=float)
    table = evaluate_opensim(cfg, zero, np.asarray(angles_deg, dtype=float), zero, zero)
    out = table[["angle_deg", "head", "moment_arm_m", "mt_length_m"]].rename(columns={"head": "muscle"})
    out = out.sort_values(["muscle", "angle_deg"], kind="stable").reset_index(drop=True)
    return out.round({"moment_arm_m": DECIMALS, "mt_length_m": DECIMALS})[list(TABLE_COLUMNS)]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--model", required=True, type=Path, help="the .osim file (e.g. MoBL-ARMS 4.1)")
    parser.add_argument("--out", required=True, type=Path, help="the CSV to write")
    parser.add_argument("--step-deg", type=float, default=1.0, help="angle step (default 1)")
    parser.add_argument("--max-deg", type=float, default=140.0, help="largest angle (default 140)")


def run(args: argparse.Namespace) -> int:
    cfg = OpenSimSettings(file=args.model, coordinate="elbow_flexion", posture_deg=dict(MOBL_POSTURE_DEG),
                          heads={m: tuple(h) for m, h in MOBL_HEADS.items()},
                          remove_force_types=("CoordinateLimitForce",))
    angles = np.arange(0.0, args.max_deg + args.step_deg / 2, args.step_deg)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    geometry_table(cfg, angles).to_csv(args.out, index=False, lineterminator="\n")
    return 0
