"""The .sto export read back by OpenSim's own Storage class."""

import numpy as np
import pandas as pd

from elbowsim.optimise.criteria import criterion_from_config
from elbowsim.optimise.problem import Problem
from elbowsim.optimise.solve import solve_all
from elbowsim.optimise.storage import write_storages


def small_problem():
    t = np.linspace(0.0, 1.0, 6)
    r = np.tile([0.03, 0.02, -0.02], (6, 1))
    active = np.tile([800.0, 300.0, 900.0], (6, 1))
    passive = np.tile([20.0, 0.0, 5.0], (6, 1))
    moment = np.array([1.0, 2.0, 3.0, -1.0, 0.0, 500.0])  # the last frame is beyond reach
    return Problem(t, ("BIClong", "BRD", "TRIlat"), r, active, passive, np.array([600.0, 276.0, 717.5]), moment)


def test_storage_files_load_in_opensim(osim, tmp_path):
    criteria = [criterion_from_config({"name": "sum_squared_activation"}),
                criterion_from_config({"name": "hill_langmuir", "k": 2})]
    table = solve_all(small_problem(), criteria, ["global"])
    paths = write_storages(table, tmp_path)
    assert sorted(p.name for p in paths) == sorted(
        f"{c}__global_{q}.sto" for c in ("sum_squared_activation", "hill_langmuir_k2") for q in ("activation", "force"))
    for path in paths:
        criterion, rest = path.stem.split("__")
        column = "activation" if rest.endswith("activation") else "force_N"
        expected = table[table["criterion"] == criterion].pivot(index="time_s", columns="muscle", values=column)
        storage = osim.Storage(str(path))
        labels = [storage.getColumnLabels().get(i) for i in range(storage.getColumnLabels().getSize())]
        assert labels == ["time", "BIClong", "BRD", "TRIlat"]
        assert storage.getSize() == 5  # the unreachable frame is left out (OpenSim would read NaN as 0)
        assert pd.isna(expected.iloc[5]).all()
        times = osim.ArrayDouble()
        storage.getTimeColumn(times)
        np.testing.assert_allclose([times.get(i) for i in range(5)], expected.index.to_numpy()[:5], atol=1e-12)
        for muscle in ("BIClong", "BRD", "TRIlat"):
            values = osim.ArrayDouble()
            storage.getDataColumn(muscle, values)
            got = np.array([values.get(i) for i in range(values.getSize())])
            np.testing.assert_allclose(got, expected[muscle].to_numpy()[:5], rtol=1e-9, atol=1e-12)
            assert got.std() > 0  # the frames differ, so a shifted or repeated row would show
