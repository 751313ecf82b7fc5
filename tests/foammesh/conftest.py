"""Shared by the Surface Evolver tests: Evolver run in batch, skipped cleanly where it is not installed."""

from __future__ import annotations

import re
import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest


@pytest.fixture
def run_evolver() -> Callable[[Path, list[str]], dict[str, float]]:
    """``run(fe, commands)``: Evolver on ``fe``; returns the values printed as ``RESULT_NAME value`` lines."""
    if shutil.which("evolver") is None:
        pytest.skip("Surface Evolver (evolver) not installed")

    def run(fe: Path, commands: list[str]) -> dict[str, float]:
        script = "\n".join([*commands, "q", "q", ""])
        out = subprocess.run(
            ["evolver", "-x", str(fe)], input=script, capture_output=True, text=True, timeout=60, check=False
        )
        text = out.stdout + out.stderr
        assert "ERROR" not in text, text[-2000:]
        return {k: float(v) for k, v in re.findall(r"^RESULT_(\w+) (\S+)$", text, flags=re.M)}

    return run
