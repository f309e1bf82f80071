"""The README's Python examples run as written (from the repository root)."""

from __future__ import annotations

import re

from conftest import ROOT


def python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)


def test_readme_has_python_examples() -> None:
    assert len(python_blocks()) >= 1


def test_readme_python_examples_run() -> None:
    import matplotlib

    matplotlib.use("Agg")
    namespace: dict[str, object] = {"__name__": "readme"}
    for block in python_blocks():
        exec(compile(block, "README.md", "exec"), namespace)
