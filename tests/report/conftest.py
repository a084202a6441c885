"""The activations table most figure tests draw, built once per session."""

from __future__ import annotations

import pandas as pd
import pytest

from tests.report.helpers import activations


@pytest.fixture(scope="session")
def acts() -> pd.DataFrame:
    return activations()
