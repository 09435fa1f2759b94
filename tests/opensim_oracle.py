"""Running OpenSim 4.6 as a test oracle, live or from the stored reference.

The opensim and casadi wheels ship different builds of ``libcasadi.so.3.7``, so they cannot
be imported into one process: OpenSim runs in a subprocess (``python -c SCRIPT``) that reads a
JSON request on stdin and prints its results as JSON, either as its last line or after a
``@@JSON@@`` marker. Whether opensim is installed is checked with ``find_spec``, which does not
import it (``pytest.importorskip`` would).

:func:`opensim_json` answers from live OpenSim when it is installed and otherwise from the
answers stored in ``tests/data/opensim_reference/`` (one gzipped JSON file per test module,
written by ``tests/make_opensim_reference.py``). Environment variables:

* ``SINEW_OPENSIM=reference``: use the stored answers even if opensim is installed (tests the
  fallback); ``SINEW_OPENSIM=live``: never use them.
* ``SINEW_RECORD_OPENSIM=1``: also write every live answer into the store.

A stored entry holds the request in canonical form (absolute paths replaced by the file's path
in the repository, or its name, and the SHA-256 of its content), the SHA-256 of the script and
the answer, with every float exact (some tests compare to 1e-14 relative; gzip keeps the store
small). It is found by a hash of the request's structure (everything but the float values
and file hashes) and then must match: the same script, the same file contents and every
float within ``REQUEST_RTOL`` (about 50 ulps, for platform differences in how the tests
compute their inputs). An entry with the same structure that does not match is stale; stale
and missing entries fail the test, also in live mode (where the live answer is known but a
machine without OpenSim would have none): a test never passes or skips silently because the
store lacks its answer. ``SINEW_RECORD_OPENSIM=1`` writes the live answers instead.
"""
from __future__ import annotations

import copy
import datetime
import gzip
import hashlib
import importlib.util
import json
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent
STORE = TESTS / "data" / "opensim_reference"
MARKER = "@@JSON@@"
REGENERATE = "python tests/make_opensim_reference.py"
REQUEST_RTOL = 1e-14
"""Floats of a request may differ from the stored ones by this much (about 50 ulps), relative to
the largest magnitude in their list (or their own): inputs computed with another libm or numpy
may differ in the last bits, while a changed test changes them by far more."""

HAVE_OPENSIM = importlib.util.find_spec("opensim") is not None
"""The opensim package is installed (live OpenSim can be run)."""
MODE = os.environ.get("SINEW_OPENSIM", "").strip().lower()
if MODE not in ("", "live", "reference"):
    raise ValueError(f"SINEW_OPENSIM={MODE!r}: use 'live', 'reference' or leave it unset")
RECORD = os.environ.get("SINEW_RECORD_OPENSIM", "").strip().lower() in ("1", "true", "yes")
if RECORD and (MODE == "reference" or not HAVE_OPENSIM):
    raise RuntimeError("SINEW_RECORD_OPENSIM=1 needs live OpenSim (opensim installed, SINEW_OPENSIM not 'reference')")
LIVE = HAVE_OPENSIM and MODE != "reference"
"""Answers come from live OpenSim (else from the store)."""
STORED = MODE != "live" and any(STORE.rglob("*.json.gz"))

needs_opensim = pytest.mark.skipif(
    not (LIVE or STORED),
    reason="opensim is not installed and there is no stored reference (tests/data/opensim_reference/)"
    if MODE != "live" else "opensim is not installed (SINEW_OPENSIM=live)")
"""Skip a test that needs OpenSim answers when neither live OpenSim nor the store can give them."""


def run_opensim(script: str, request: Any, timeout: float = 300, skip_import_errors: bool = True) -> str:
    """stdout of `script` run with `request` (JSON) on stdin, by live OpenSim (never stored).

    A failing script raises with its stderr; with `skip_import_errors` an ImportError (opensim
    installed but not importable) skips the test instead.
    """
    if not LIVE:
        pytest.skip("needs live OpenSim" + ("" if HAVE_OPENSIM else ": opensim is not installed"))
    proc = subprocess.run([sys.executable, "-c", script], input=json.dumps(request), capture_output=True,
                          text=True, check=False, timeout=timeout)
    if proc.returncode != 0:
        if skip_import_errors and ("ImportError" in proc.stderr or "ModuleNotFoundError" in proc.stderr):
            pytest.skip(f"opensim cannot be imported: {proc.stderr.strip().splitlines()[-1]}")
        raise RuntimeError(f"OpenSim reference script failed (exit {proc.returncode}):\n{proc.stderr[-4000:]}")
    return proc.stdout


def opensim_json(script: str, request: Any, timeout: float = 300, skip_import_errors: bool = True) -> Any:
    """The JSON result of `script` for `request`: after the last ``@@JSON@@`` marker of its
    stdout, else the last line; from live OpenSim or from the stored reference (see above)."""
    store = store_file(_caller())
    canonical = canonical_request(request)  # before running: the script may create files
    if LIVE:
        out = run_opensim(script, request, timeout, skip_import_errors)
        answer = json.loads(out.rsplit(MARKER, 1)[1] if MARKER in out else out.strip().splitlines()[-1])
        if RECORD:
            _record(store, script, canonical, answer)
        else:
            found, problem = _lookup(store, script, canonical)
            if found is None:
                _fail_unstored(store, problem, "live OpenSim answered, but the store must hold the answer too")
        return answer
    if MODE == "live":
        pytest.skip("opensim is not installed (SINEW_OPENSIM=live)")
    found, problem = _lookup(store, script, canonical)
    if found is not None:
        return copy.deepcopy(found["answer"])
    _fail_unstored(store, problem, "opensim is not installed" if not HAVE_OPENSIM else "SINEW_OPENSIM=reference")


def _fail_unstored(store: Path, problem: str | None, context: str) -> None:
    """Fail the test: the store has a stale entry for this request (`problem` says how it
    differs: the test changed) or none at all (a new or changed test)."""
    what = (f"stale OpenSim reference in {_rel(store)}: {problem}" if problem else
            f"no stored OpenSim answer for this request in {_rel(store)} (new or changed test?)")
    pytest.fail(f"{what} [{context}]. Regenerate it where opensim is installed: `{REGENERATE}`", pytrace=False)


# ---------------------------------------------------------------------------------------------
# The store
# ---------------------------------------------------------------------------------------------
def store_file(test_module: Path) -> Path:
    """The store file of a test module: tests/unit/test_x.py -> STORE/unit/test_x.json.gz."""
    return STORE / test_module.resolve().relative_to(TESTS).with_suffix(".json.gz")


def test_module_of(store: Path) -> Path:
    """The test module a store file belongs to (inverse of :func:`store_file`)."""
    rel = store.relative_to(STORE)
    return TESTS / rel.parent / (rel.name.removesuffix(".json.gz") + ".py")


def store_files() -> list[Path]:
    return sorted(STORE.rglob("*.json.gz"))


def load_store(store: Path) -> dict:
    """A store file's content ({"opensim_version", "recorded", ..., "entries": [...]})."""
    if store not in _stores:
        _stores[store] = json.loads(gzip.decompress(store.read_bytes())) if store.is_file() else {"entries": []}
    return _stores[store]


_stores: dict[Path, dict] = {}


def sha256_text(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def file_sha256(path: Path) -> str:
    """SHA-256 of a file's bytes, with CRLF line ends read as LF (a Windows checkout)."""
    return hashlib.sha256(path.read_bytes().replace(b"\r\n", b"\n")).hexdigest()


def canonical_request(request: Any) -> Any:
    """`request` as JSON, with every absolute path replaced by ``{"$file": name, "$sha256": hash}``:
    the path relative to the repository (else the file name) and the content's hash (None if the
    file does not exist yet), so that the request does not depend on where the tests run."""
    def walk(value):
        if isinstance(value, dict):
            return {k: walk(v) for k, v in value.items()}
        if isinstance(value, list):
            return [walk(v) for v in value]
        if isinstance(value, str) and "\n" not in value and len(value) < 4096 and os.path.isabs(value):
            path = Path(value)
            try:
                name = path.resolve().relative_to(ROOT).as_posix()
            except ValueError:
                name = path.name
            return {"$file": name, "$sha256": file_sha256(path) if path.is_file() else None}
        return value
    return walk(json.loads(json.dumps(request)))


def structure_key(canonical: Any) -> str:
    """Hash of a canonical request without its float values and file hashes."""
    def walk(value):
        if isinstance(value, dict):
            return {k: walk(v) for k, v in value.items() if k != "$sha256"}
        if isinstance(value, list):
            return [walk(v) for v in value]
        return "<float>" if isinstance(value, float) else value
    return sha256_text(json.dumps(walk(canonical), sort_keys=True, separators=(",", ":")))[:24]


def request_mismatch(stored: Any, current: Any, where: str = "request") -> str | None:
    """None if two canonical requests match (floats to REQUEST_RTOL), else where they differ."""
    if isinstance(current, dict):
        if not isinstance(stored, dict) or stored.keys() != current.keys():
            return f"{where}: different keys"
        if "$file" in current and stored["$sha256"] != current["$sha256"]:
            return f"{current['$file']} has changed"
        for k in current:
            problem = request_mismatch(stored[k], current[k], f"{where}.{k}")
            if problem:
                return problem
        return None
    if isinstance(current, list):
        if not isinstance(stored, list) or len(stored) != len(current):
            return f"{where}: different length"
        scale = max((abs(x) for x in current if isinstance(x, float) and math.isfinite(x)), default=0.0)
        for i, (s, c) in enumerate(zip(stored, current)):
            if isinstance(c, float):
                if not (isinstance(s, float) and _close(s, c, scale)):
                    return f"{where}[{i}]: {s!r} recorded, {c!r} now"
            else:
                problem = request_mismatch(s, c, f"{where}[{i}]")
                if problem:
                    return problem
        return None
    if isinstance(current, float):
        return None if isinstance(stored, float) and _close(stored, current, 0.0) else \
            f"{where}: {stored!r} recorded, {current!r} now"
    return None if type(stored) is type(current) and stored == current else \
        f"{where}: {stored!r} recorded, {current!r} now"


def _close(a: float, b: float, scale: float) -> bool:
    if a == b or (math.isnan(a) and math.isnan(b)):
        return True
    return math.isfinite(a) and math.isfinite(b) and abs(a - b) <= REQUEST_RTOL * max(abs(a), abs(b), scale)


def _lookup(store: Path, script: str, canonical: Any) -> tuple[dict | None, str | None]:
    """(matching entry, None), or (None, why the entries of this structure do not match)."""
    key, script_hash = structure_key(canonical), sha256_text(script)
    problem = None
    for entry in load_store(store)["entries"]:
        if entry["key"] != key:
            continue
        if entry["script_sha256"] != script_hash:
            problem = problem or "the OpenSim script has changed since the answer was recorded"
            continue
        mismatch = request_mismatch(entry["request"], canonical)
        if mismatch is None:
            return entry, None
        problem = problem or f"the request has changed since the answer was recorded ({mismatch})"
    return None, problem


def _record(store: Path, script: str, canonical: Any, answer: Any) -> None:
    data = load_store(store)
    key, script_hash = structure_key(canonical), sha256_text(script)
    today = datetime.date.today().isoformat()
    entry = {"key": key, "test": os.environ.get("PYTEST_CURRENT_TEST", "").rsplit(" ", 1)[0],
             "opensim_version": opensim_version(), "recorded": today, "script_sha256": script_hash,
             "request": canonical, "answer": copy.deepcopy(answer)}  # the test may change its copy
    data["entries"] = [e for e in data["entries"] if not (
        e["key"] == key and e["script_sha256"] == script_hash and request_mismatch(e["request"], canonical) is None)]
    data["entries"].append(entry)
    versions = sorted({e["opensim_version"] for e in data["entries"]})
    header = {"about": f"OpenSim answers to the requests of tests/{test_module_of(store).relative_to(TESTS).as_posix()}"
                       f", written by {REGENERATE} (see tests/opensim_oracle.py)",
              "opensim_version": versions[0] if len(versions) == 1 else versions,
              "recorded": max(e["recorded"] for e in data["entries"]),
              "python": sys.version.split()[0], "platform": sys.platform}
    data.update(header)
    store.parent.mkdir(parents=True, exist_ok=True)
    lines = ["{"] + [f"  {json.dumps(k)}: {json.dumps(v)}," for k, v in header.items()] + ['  "entries": [']
    compact = [json.dumps(e, separators=(",", ":")) for e in data["entries"]]
    lines += [f"    {text}," for text in compact[:-1]] + [f"    {compact[-1]}", "  ]", "}", ""]
    # mtime=0: the same answers give the same bytes (no change for git)
    store.write_bytes(gzip.compress("\n".join(lines).encode(), compresslevel=9, mtime=0))


_version: list[str] = []


def opensim_version() -> str:
    """OpenSim's GetVersion() (from a subprocess, once)."""
    if not _version:
        out = subprocess.run([sys.executable, "-c", "import opensim; print(opensim.GetVersion())"],
                             capture_output=True, text=True, check=True, timeout=120).stdout
        _version.append(out.strip().splitlines()[-1])
    return _version[0]


def _caller() -> Path:
    """The test module that called into this one."""
    frame = sys._getframe(1)
    while frame is not None and Path(frame.f_code.co_filename).resolve() == Path(__file__).resolve():
        frame = frame.f_back
    if frame is None:
        raise RuntimeError("opensim_json must be called from a test module under tests/")
    return Path(frame.f_code.co_filename)


def _rel(path: Path) -> str:
    try:
        return path.relative_to(ROOT).as_posix()
    except ValueError:
        return str(path)
