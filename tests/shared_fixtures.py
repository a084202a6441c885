"""Where the real Shimmer exports live: ../shared beside the repository (read-only, not ours to copy)."""

from pathlib import Path

import pytest

SHARED = Path(__file__).resolve().parents[1].parent / "shared"
REAL = SHARED / "fixtures" / "shimmer-real"
needs_real = pytest.mark.skipif(
    not REAL.is_dir(), reason=f"real Shimmer exports not found at {REAL} (the ../shared checkout is absent)"
)
