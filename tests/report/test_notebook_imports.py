"""The report notebook's kernel imports only what it draws with: the modules whose names it needs bring in
neither SciPy nor statsmodels, nor papermill and jupytext (that run it), each about a second or a fifth of
one in every report job."""

from __future__ import annotations

import ast
import subprocess
import sys

from devtools.checkout import ROOT

HEAVY = ("scipy", "statsmodels", "papermill", "jupytext")


def test_the_notebooks_imports_bring_in_no_scipy_statsmodels_papermill_or_jupytext():
    tree = ast.parse((ROOT / "notebooks" / "report.py").read_text(encoding="utf-8"))
    imports = [ast.unparse(node) for node in tree.body if isinstance(node, ast.Import | ast.ImportFrom)]
    assert any("elbowsim.report import inference" in line for line in imports)  # every cell's imports
    code = "\n".join([*imports, "import sys", f"print(sorted(set({HEAVY!r}) & set(sys.modules)))"])
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"
