"""OpenSim's own Static Optimization on the model as elbowsim poses it (the parity reference)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from elbowsim.model.opensim_model import prepared_model
from elbowsim.model.settings import OpenSimSettings


def _write_motion(path: Path, names: list[str], time_s: np.ndarray, values_deg: np.ndarray) -> None:
    header = (f"coordinates\nversion=1\nnRows={len(time_s)}\nnColumns={len(names) + 1}\ninDegrees=yes\n"
              "endheader\n" + "\t".join(["time", *names]) + "\n")
    body = "\n".join("\t".join(f"{x:.12g}" for x in row) for row in np.column_stack([time_s, values_deg]))
    path.write_text(header + body + "\n")


def static_optimization(osim: Any, cfg: OpenSimSettings, time_s: np.ndarray, angle_deg: np.ndarray,
                        workdir: Path, exponent: float = 2.0) -> pd.DataFrame:
    """Activations (frames x heads, indexed by time) of OpenSim Static Optimization with every coordinate
    of ``cfg.posture_deg`` locked at its value, muscle physiology on, activations in [0, 1] (the model's
    own minimum control of 0.01 is lowered to 0, as in elbowsim) and no reserve actuators."""
    model, state, joint = prepared_model(osim, cfg)
    for i in range(model.getMuscles().getSize()):
        model.getMuscles().get(i).setMinControl(0.0)  # elbowsim's activations are bounded by [0, 1]
    coordinates = model.getCoordinateSet()
    names = [coordinates.get(i).getName() for i in range(coordinates.getSize())]
    posture = np.array([np.degrees(coordinates.get(i).getValue(state)) for i in range(len(names))])
    for name in cfg.posture_deg:
        c = coordinates.get(name)
        c.set_default_value(c.getValue(state))
        c.set_locked(True)
    values = np.tile(posture, (len(time_s), 1))
    values[:, names.index(joint.getName())] = angle_deg
    motion = workdir / "motion.mot"
    _write_motion(motion, names, np.asarray(time_s, dtype=float), values)
    so = osim.StaticOptimization()
    so.setStartTime(float(time_s[0]))
    so.setEndTime(float(time_s[-1]))
    so.setActivationExponent(exponent)
    so.setUseMusclePhysiology(True)
    so.setStepInterval(1)
    tool = osim.AnalyzeTool()
    tool.setName("so")
    tool.setModel(model)
    tool.setCoordinatesFileName(str(motion))
    tool.setLowpassCutoffFrequency(-1)
    tool.setInitialTime(float(time_s[0]))
    tool.setFinalTime(float(time_s[-1]))
    tool.setResultsDir(str(workdir))
    model.addAnalysis(so)
    tool.setStatesFromMotion(model.initSystem(), osim.Storage(str(motion)), True)
    tool.run()
    return _read_storage(workdir / "so_StaticOptimization_activation.sto")


def _read_storage(path: Path) -> pd.DataFrame:
    lines = path.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip() == "endheader") + 1
    columns = lines[start].split("\t")
    data = np.array([[float(x) for x in line.split("\t")] for line in lines[start + 1:] if line.strip()])
    return pd.DataFrame(data[:, 1:], index=data[:, 0], columns=columns[1:])
