"""Shared fixtures: the repository, the fcgrasp command to compare with, and helpers."""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
FIXTURES = REPO / "fixtures" / "objects"

#: Keys whose values are wall-clock times: the only fields that may differ between runs.
TIMING_KEYS = {"elapsed_seconds", "seconds"}


def without_timing(value):
    """The value with every timing field removed, recursively."""
    if isinstance(value, dict):
        return {k: without_timing(v) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list):
        return [without_timing(v) for v in value]
    return value


def _find_cli():
    env = os.environ.get("FCGRASP_CLI")
    if env:
        return env
    for profile in ("release", "debug"):
        p = REPO / "target" / profile / "fcgrasp"
        if p.exists():
            return str(p)
    return shutil.which("fcgrasp")


@pytest.fixture(scope="session")
def cli():
    """Runs the fcgrasp command: cli(*args) -> (exit code, stdout, stderr)."""
    path = _find_cli()
    if path is None:
        if os.environ.get("CI"):
            pytest.fail("no fcgrasp command: build it (cargo build -p fcgrasp-cli) or set FCGRASP_CLI")
        pytest.skip("no fcgrasp command built")

    def run(*args, check=True):
        p = subprocess.run([path, *map(str, args)], capture_output=True, text=True)
        if check and p.returncode not in (0, 3):
            raise AssertionError(f"fcgrasp {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
        return p.returncode, p.stdout, p.stderr

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    """cli(*args) parsed as one JSON document."""

    def run(*args):
        _, out, _ = cli(*args)
        return json.loads(out)

    return run
