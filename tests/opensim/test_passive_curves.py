"""The Millard passive curve against OpenSim's own FiberForceLengthCurve (a peer implementation)."""

import numpy as np

from elbowsim.model.passive import millard_passive


def test_millard_matches_opensim(osim):
    curve = osim.FiberForceLengthCurve()  # the defaults Millard2012EquilibriumMuscle uses
    lengths = np.linspace(0.8, 2.0, 241)
    expected = np.array([curve.calcValue(float(x)) for x in lengths])
    np.testing.assert_allclose(millard_passive(lengths), expected, atol=1e-9)
