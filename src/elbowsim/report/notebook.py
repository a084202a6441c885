"""Execute the report notebook with papermill and render it to HTML without code."""

from __future__ import annotations

import hashlib
import importlib.metadata
import platform
import re
import tempfile
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import nbformat

REPORTED_PACKAGES = ("elbowsim", "numpy", "scipy", "pandas", "cvxpy", "clarabel", "statsmodels", "matplotlib",
                     "snakemake", "papermill")


def execute_notebook(source: Path, output: Path, parameters: Mapping[str, Any], *, kernel: str,
                     timeout_s: int, cwd: Path | None = None) -> list[tuple[int, str]]:
    """Run a jupytext (percent .py) or .ipynb notebook with papermill; ``output`` is the executed copy,
    without the cells' stderr output (:func:`pop_stderr`, returned for the rule's log) and normalised by
    :func:`normalise_notebook` (paths relative to ``cwd``)."""
    import jupytext  # here, as papermill: the report notebook's kernel imports this module for its checksums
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
    executed = nbformat.read(partial, as_version=4)
    stderr = pop_stderr(executed)
    normalise_notebook(executed, cwd)
    nbformat.write(executed, partial)
    partial.replace(output)
    return stderr


def pop_stderr(notebook: nbformat.NotebookNode) -> list[tuple[int, str]]:
    """Remove every stderr stream output (warnings such as a RuntimeWarning with the environment's paths,
    library chatter) from the cells, in place; return (cell index, text) for the log. The report shows
    figures, tables and text only."""
    removed = []
    for i, cell in enumerate(notebook.cells):
        outputs = cell.get("outputs")
        if not outputs:
            continue
        kept = []
        for out in outputs:
            if out.get("output_type") == "stream" and out.get("name") == "stderr":
                text = out.get("text", "")
                removed.append((i, "".join(text) if isinstance(text, list) else str(text)))
            else:
                kept.append(out)
        cell["outputs"] = kept
    return removed


# Per-run values papermill and the kernel write into a notebook (wall times, temporary paths).
_RUN_KEYS = ("start_time", "end_time", "duration", "input_path", "output_path", "exception")


# Warnings raised in a cell name the kernel's temporary file of that cell (process id and code hash).
_KERNEL_FILE = re.compile(r"[^\s'\"]*/ipykernel_\d+/\d+\.py")


def _relative(node: Any, root: str) -> Any:
    """``node`` with the absolute directory ``root`` written relative to itself in every string, and the
    kernel's temporary cell files as ``<cell>``, at any depth."""
    if isinstance(node, str):
        node = node.replace(root + "/", "").replace(root, ".")
        # The cheap test first: images are megabytes of base64 without spaces, where the pattern would crawl.
        return _KERNEL_FILE.sub("<cell>", node) if "ipykernel_" in node else node
    if isinstance(node, list):
        return [_relative(x, root) for x in node]
    if isinstance(node, dict):
        return type(node)({k: _relative(v, root) for k, v in node.items()})
    return node


def normalise_notebook(notebook: nbformat.NotebookNode, root: Path | None = None) -> None:
    """Make an executed notebook (and so its HTML) the same bytes on every run, in place: cell ids by
    position instead of random ones, no wall times, and paths under ``root`` written relative to it."""
    for meta in [notebook.metadata.get("papermill", {}), *(c.metadata.get("papermill", {}) for c in notebook.cells)]:
        for key in _RUN_KEYS:
            meta.pop(key, None)
    if root is not None and "papermill" in notebook.metadata:
        notebook.metadata["papermill"] = nbformat.from_dict(_relative(notebook.metadata["papermill"],
                                                                      str(Path(root).resolve())))
    parameters = notebook.metadata.get("papermill", {}).get("parameters")
    for i, cell in enumerate(notebook.cells):
        cell["id"] = f"cell-{i}"
        cell.metadata.pop("execution", None)
        if parameters is not None and "injected-parameters" in cell.metadata.get("tags", []):
            # Written again from the relative values: papermill wraps long lines, so the absolute paths'
            # lengths would still show in the layout.
            from papermill.translators import translate_parameters

            spec = notebook.metadata.get("kernelspec", {})
            cell["source"] = translate_parameters(spec.get("name", "python3"), spec.get("language", "python"),
                                                  parameters, "Parameters")
        elif root is not None:
            cell["source"] = _relative(cell["source"], str(Path(root).resolve()))
            if "outputs" in cell:
                cell["outputs"] = nbformat.from_dict(_relative(cell["outputs"], str(Path(root).resolve())))


def render_html(notebook_path: Path, html_path: Path) -> None:
    """The report page of an executed notebook: its outputs without any input cell, in one self-contained
    HTML file (:func:`elbowsim.report.page.page_html`: inline style, the contents list, nothing fetched)."""
    from nbconvert import HTMLExporter

    from elbowsim.report.page import page_html

    notebook = nbformat.read(Path(notebook_path), as_version=4)
    # The basic template: the cells only, without JupyterLab's style sheets and scripts (require.js and
    # MathJax from a CDN), so the page is small and opens offline.
    exporter = HTMLExporter(template_name="basic", exclude_input=True, exclude_input_prompt=True,
                            exclude_output_prompt=True)
    body, _ = exporter.from_notebook_node(notebook)
    heading = re.search(r"<h1[^>]*>(.*?)</h1>", body, re.S)
    title = re.sub(r"<[^>]+>", "", heading.group(1)).strip() if heading else Path(notebook_path).stem
    html_path = Path(html_path)
    html_path.parent.mkdir(parents=True, exist_ok=True)
    html_path.write_text(page_html(body, title), encoding="utf-8")


def file_checksums(paths: Iterable[str | Path], root: str | Path | None = None) -> list[dict[str, str]]:
    """sha256 of each input file, for the report's provenance table, sorted by path.

    ``file`` is the path exactly as given (as configured: relative to the working directory, absolute, or
    through a symlink; raw data may live anywhere). A relative path is read from ``root`` (default: the
    current directory); symlinks are followed, so the checksum is that of the data read.
    """
    rows = []
    for path in sorted(map(str, paths)):
        source = Path(root) / path if root is not None else Path(path)
        try:
            digest = hashlib.sha256(source.read_bytes()).hexdigest()
        except OSError as error:
            raise OSError(f"provenance: cannot read input file {path} ({error.strerror or error}); the report "
                          "lists a checksum of every raw file the cohort's trials sheet names") from error
        rows.append({"file": path, "sha256": digest})
    return rows


def software_versions(packages: Iterable[str] = REPORTED_PACKAGES) -> dict[str, str]:
    versions = {"python": platform.python_version()}
    for name in packages:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions
