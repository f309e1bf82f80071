"""Shared fixtures: tests run from the repository root (the README's paths are relative to it), and the CLI
binary to compare against is built with cargo (or taken from ``VDAMP_CLI``)."""

from __future__ import annotations

import json
import os
import subprocess
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def _at_repository_root(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    monkeypatch.chdir(ROOT)
    yield


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `vdamp` binary: ``$VDAMP_CLI``, else the one ``cargo test --workspace`` builds for the CLI's tests
    (asked of cargo with ``--no-run``: a no-op after ``cargo test``, where ``cargo build -p vdamp-cli`` would
    build the crates again with other features and without the test profile's optimisation)."""
    given = os.environ.get("VDAMP_CLI")
    if given:
        return Path(given)
    out = subprocess.run(
        ["cargo", "test", "--workspace", "--locked", "--no-run", "--message-format=json-render-diagnostics"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    for line in out.splitlines():
        message = json.loads(line)
        target = message.get("target", {})
        if message.get("reason") == "compiler-artifact" and target.get("kind") == ["bin"]:
            if target.get("name") == "vdamp" and not message["profile"]["test"]:
                return Path(message["executable"])
    raise RuntimeError("cargo built no `vdamp` binary")


def run_cli(cli: Path, *args: str) -> Any:
    """Runs the CLI from the repository root and parses its JSON output (exit codes 0-2 are results)."""
    done = subprocess.run([str(cli), "--quiet", *args], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode in (0, 1, 2), done.stderr
    return json.loads(done.stdout)
