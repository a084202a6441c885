"""`snakemake --lint`, filtered against the documented allow-list in workflow/lint-allowlist.yaml.

Usage: python -m elbowsim.workflow_lint  (from the repository root). Exits non-zero on any finding that is
not allowed, or when Snakemake could not lint the workflow at all.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import yaml

FINDING = re.compile(r"^\s+\* (?P<title>.+?):\s*$")
RULE = re.compile(r"^Lints for (?P<where>.+):\s*$")


def findings(lint_output: str) -> list[tuple[str, str]]:
    """(where, finding title) pairs from Snakemake's text lint output."""
    where, found = "", []
    for line in lint_output.splitlines():
        if m := RULE.match(line):
            where = m["where"]
        elif m := FINDING.match(line):
            found.append((where, m["title"]))
    return found


def main(argv: list[str] | None = None) -> int:
    allow_path = Path("workflow/lint-allowlist.yaml")
    allowed = {entry["finding"] for entry in yaml.safe_load(allow_path.read_text())}
    snakemake = str(Path(sys.executable).parent / "snakemake")
    proc = subprocess.run([snakemake, "--lint", *(argv or [])], capture_output=True, text=True)
    output = proc.stdout + proc.stderr
    found = findings(output)
    if proc.returncode != 0 and not found:
        print(output)
        print("snakemake --lint failed without findings (the workflow did not parse?)")
        return 1
    bad = [(w, t) for w, t in found if t not in allowed]
    for where, title in bad:
        print(f"lint: {where}: {title}")
    print(f"snakemake --lint: {len(found)} findings, {len(found) - len(bad)} allowed by {allow_path}, "
          f"{len(bad)} not allowed")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
