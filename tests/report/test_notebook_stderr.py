"""Warnings raised while the report notebook runs go to the rule's log, not into the report."""

from __future__ import annotations

import nbformat
import pytest

from elbowsim.report.notebook import execute_notebook, pop_stderr, render_html


def test_stderr_outputs_leave_the_notebook_and_are_returned_for_the_log():
    warning = ("/opt/env/lib/python3.11/site-packages/numpy/lib/nanfunctions.py:1215: RuntimeWarning: "
               "Mean of empty slice\n")
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_code_cell("x", outputs=[
            nbformat.v4.new_output("stream", name="stderr", text=warning),
            nbformat.v4.new_output("display_data", data={"text/html": "<p>Fig. 5</p>"}),
            nbformat.v4.new_output("stream", name="stdout", text="kept\n")]),
        nbformat.v4.new_markdown_cell("## Results"),
        nbformat.v4.new_code_cell("y", outputs=[nbformat.v4.new_output("stream", name="stderr", text=["a", "b"])]),
    ]
    removed = pop_stderr(nb)
    assert removed == [(0, warning), (2, "ab")]
    assert [o["output_type"] for o in nb.cells[0]["outputs"]] == ["display_data", "stream"]
    assert nb.cells[0]["outputs"][1]["name"] == "stdout" and nb.cells[2]["outputs"] == []
    assert "RuntimeWarning" not in nbformat.writes(nb)
    assert pop_stderr(nb) == []


WARNING_NOTEBOOK = '''# %% tags=["parameters"]
inputs: dict = {}

# %%
import warnings

import numpy as np
from IPython.display import HTML, display

display(HTML("<p>the figure</p>"))
np.nanmean(np.array([np.nan]))  # RuntimeWarning: Mean of empty slice, naming numpy's file
warnings.warn("a library message")
'''


@pytest.mark.slow
def test_warnings_of_an_executed_notebook_are_returned_for_the_log_and_not_rendered(tmp_path):
    (tmp_path / "report.py").write_text(WARNING_NOTEBOOK)
    executed, page = tmp_path / "out" / "report.ipynb", tmp_path / "out" / "index.html"
    stderr = execute_notebook(tmp_path / "report.py", executed, {"inputs": {}}, kernel="elbowsim", timeout_s=120,
                              cwd=tmp_path)
    render_html(executed, page)
    logged = " ".join(text for _, text in stderr)
    assert "RuntimeWarning: Mean of empty slice" in logged and "a library message" in logged
    html = page.read_text()
    assert "the figure" in html
    assert "RuntimeWarning" not in html and "a library message" not in html and "site-packages" not in html
