"""Execute the report notebook with papermill and render it to HTML without code."""

from __future__ import annotations

import hashlib
import importlib.metadata
import platform
import tempfile
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import jupytext
import nbformat

REPORTED_PACKAGES = ("elbowsim", "numpy", "scipy", "pandas", "cvxpy", "clarabel", "statsmodels", "matplotlib",
                     "snakemake", "papermill")


def execute_notebook(source: Path, output: Path, parameters: Mapping[str, Any], *, kernel: str,
                     timeout_s: int, cwd: Path | None = None) -> None:
    """Run a jupytext (percent .py) or .ipynb notebook with papermill; ``output`` is the executed copy."""
    import papermill

    source, output = Path(source), Path(output)
    notebook = jupytext.read(source) if source.suffix == ".py" else nbformat.read(source, as_version=4)
    notebook.metadata["kernelspec"] = {"name": kernel, "display_name": kernel, "language": "python"}
    output.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        staged = Path(tmp) / (source.stem + ".ipynb")
        nbformat.write(notebook, staged)
        partial = output.with_name(output.name + ".partial")
        papermill.execute_notebook(str(staged), str(partial), parameters=dict(parameters), kernel_name=kernel,
                                   execution_timeout=timeout_s, cwd=str(cwd) if cwd else None,
                                   progress_bar=False, log_output=True)
    partial.replace(output)


def render_html(notebook_path: Path, html_path: Path) -> None:
    """HTML of an executed notebook with every input cell hidden (figures and tables only)."""
    from nbconvert import HTMLExporter

    notebook = nbformat.read(Path(notebook_path), as_version=4)
    exporter = HTMLExporter(exclude_input=True, exclude_input_prompt=True, exclude_output_prompt=True)
    body, _ = exporter.from_notebook_node(notebook)
    html_path = Path(html_path)
    html_path.parent.mkdir(parents=True, exist_ok=True)
    html_path.write_text(body, encoding="utf-8")


def file_checksums(paths: Iterable[str | Path], root: str | Path | None = None) -> list[dict[str, str]]:
    """sha256 of each input file, for the report's provenance table; ``file`` relative to ``root`` if given."""
    rows = []
    for path in sorted(map(str, paths)):
        digest = hashlib.sha256(Path(path).read_bytes()).hexdigest()
        rows.append({"file": str(Path(path).relative_to(root)) if root is not None else path, "sha256": digest})
    return rows


def software_versions(packages: Iterable[str] = REPORTED_PACKAGES) -> dict[str, str]:
    versions = {"python": platform.python_version()}
    for name in packages:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions
