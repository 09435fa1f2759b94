"""Running OpenSim 4.6 as a test oracle.

The opensim and casadi wheels ship different builds of ``libcasadi.so.3.7``, so they cannot
be imported into one process: OpenSim runs in a subprocess (``python -c SCRIPT``) that reads a
JSON request on stdin and prints its results as JSON, either as its last line or after a
``@@JSON@@`` marker. Tests check for opensim with :data:`HAVE_OPENSIM` (``find_spec``, which
does not import it; ``pytest.importorskip`` would).
"""
from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from typing import Any

import pytest

HAVE_OPENSIM = importlib.util.find_spec("opensim") is not None
MARKER = "@@JSON@@"


def run_opensim(script: str, request: Any, timeout: float = 300, skip_import_errors: bool = True) -> str:
    """stdout of `script` run with `request` (JSON) on stdin.

    A failing script raises with its stderr; with `skip_import_errors` an ImportError (opensim
    installed but not importable) skips the test instead.
    """
    proc = subprocess.run([sys.executable, "-c", script], input=json.dumps(request), capture_output=True,
                          text=True, check=False, timeout=timeout)
    if proc.returncode != 0:
        if skip_import_errors and ("ImportError" in proc.stderr or "ModuleNotFoundError" in proc.stderr):
            pytest.skip(f"opensim cannot be imported: {proc.stderr.strip().splitlines()[-1]}")
        raise RuntimeError(f"OpenSim reference script failed (exit {proc.returncode}):\n{proc.stderr[-4000:]}")
    return proc.stdout


def opensim_json(script: str, request: Any, timeout: float = 300, skip_import_errors: bool = True) -> Any:
    """The JSON result of :func:`run_opensim`: after the last ``@@JSON@@`` marker, else the last line."""
    out = run_opensim(script, request, timeout, skip_import_errors)
    if MARKER in out:
        return json.loads(out.rsplit(MARKER, 1)[1])
    return json.loads(out.strip().splitlines()[-1])
