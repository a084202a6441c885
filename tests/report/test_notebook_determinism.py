"""The rendered report is the same bytes on every run and in every checkout: cell ids by position, no wall
times, no absolute paths (papermill and nbconvert on a small notebook, run in two directories)."""

from __future__ import annotations

import difflib
import re
from pathlib import Path

import pytest

from elbowsim.report.notebook import execute_notebook, render_html

NOTEBOOK = '''# %% tags=["parameters"]
inputs: dict = {}
root_dir: str = "."

# %%
import warnings
from pathlib import Path
from IPython.display import HTML, display

import io
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from IPython.display import Image

display(HTML(f"<p>read {inputs['table']}: {Path(inputs['table']).read_text().strip()}</p>"))
fig, ax = plt.subplots(figsize=(2, 2))
ax.plot([0, 1], [0, 1])
png = io.BytesIO()
fig.savefig(png, format="png", metadata={"Software": None})
display(Image(data=png.getvalue()))
warnings.warn(f"a warning naming {inputs['table']}")
print(root_dir)
'''


def _run(base: Path) -> tuple[bytes, bytes]:
    base.mkdir(parents=True)
    (base / "table.csv").write_text("a,b\n1,2\n")
    (base / "report.py").write_text(NOTEBOOK)
    executed, html = base / "out" / "report.ipynb", base / "out" / "index.html"
    execute_notebook(base / "report.py", executed, {"inputs": {"table": str(base / "table.csv")},
                                                    "root_dir": str(base)},
                     kernel="elbowsim", timeout_s=120, cwd=base)
    render_html(executed, html)
    return executed.read_bytes(), html.read_bytes()


@pytest.mark.slow
def test_the_rendered_report_is_identical_across_runs_and_directories(tmp_path):
    first = _run(tmp_path / "one")
    second = _run(tmp_path / "elsewhere" / "two")
    for a, b in zip(first, second, strict=True):
        diff = list(difflib.unified_diff(a.decode().splitlines(), b.decode().splitlines(), lineterm="", n=0))
        assert not diff, "\n".join(line[:200] for line in diff[:20])
    notebook, html = (b.decode() for b in first)
    assert str(tmp_path) not in notebook and str(tmp_path) not in html
    assert "read table.csv: a,b" in html  # the path was written relative, the output is still there
    assert "image/png" in notebook  # a figure (megabytes of base64 in a real report) passes through unchanged
    assert "start_time" not in notebook and "iopub" not in notebook
    assert re.findall(r'"id": "([^"]+)"', notebook) == [f"cell-{i}" for i in range(3)]
