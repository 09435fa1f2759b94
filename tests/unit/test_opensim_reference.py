"""The stored OpenSim answers (tests/data/opensim_reference/, see tests/opensim_oracle.py).

They are complete and current: every module that asks OpenSim has a store file recording the
OpenSim version pinned in pyproject.toml; every entry belongs to an existing test, comes from the
module's current script and the current content of the repository files it names, and is found
again by its own request. The fallback itself: a stored answer is returned for its request (and
for one that differs at rounding level), a changed request fails as stale and a new one fails
as missing (with or without SINEW_OPENSIM=reference; never a silent skip).
"""
from __future__ import annotations

import copy
import importlib.util
import json
import re
import sys
from pathlib import Path

import opensim_oracle as oracle
import pytest

STORES = oracle.store_files()
PINNED = re.search(r'"opensim==([^"]+)"', (oracle.ROOT / "pyproject.toml").read_text()).group(1)
REGENERATE = f"regenerate with `{oracle.REGENERATE}`"


def _module(path: Path):
    """The test module at `path` (the one pytest imported, else a fresh import)."""
    loaded = sys.modules.get(path.stem)
    if loaded is not None and Path(loaded.__file__).resolve() == path.resolve():
        return loaded
    spec = importlib.util.spec_from_file_location(f"_reference_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _scripts(module) -> dict[str, str]:
    """{sha256: text} of the module's string constants (its OpenSim scripts among them)."""
    return {oracle.sha256_text(v): v for v in vars(module).values() if isinstance(v, str)}


def _files(value):
    """The {"$file", "$sha256"} references in a canonical request."""
    if isinstance(value, dict):
        if "$file" in value:
            yield value
        else:
            for v in value.values():
                yield from _files(v)
    elif isinstance(value, list):
        for v in value:
            yield from _files(v)


def test_store_records_the_pinned_opensim_version():
    assert STORES, f"no stored OpenSim answers: {REGENERATE}"
    for store in STORES:
        data = oracle.load_store(store)
        assert data["entries"], store
        versions = data["opensim_version"] if isinstance(data["opensim_version"], list) else [data["opensim_version"]]
        assert all(v.startswith(PINNED) for v in versions), (store.name, versions, PINNED)
        assert re.fullmatch(r"\d{4}-\d\d-\d\d", data["recorded"]), data["recorded"]
        for entry in data["entries"]:
            assert entry["opensim_version"].startswith(PINNED) and entry["recorded"] <= data["recorded"]


def test_every_module_asking_opensim_has_a_store_file():
    asking = {p.resolve() for p in oracle.TESTS.rglob("test_*.py")
              if "opensim_json" in p.read_text() and p.name != Path(__file__).name}
    stored = {oracle.test_module_of(s).resolve() for s in STORES}
    assert asking - stored == set(), f"no stored answers for {sorted(asking - stored)}: {REGENERATE}"
    assert stored - asking == set(), f"stored answers for modules that do not ask OpenSim: {sorted(stored - asking)}"


@pytest.mark.parametrize("store", STORES, ids=lambda p: p.relative_to(oracle.STORE).as_posix())
def test_stored_entries_are_current(store):
    module_path = oracle.test_module_of(store)
    module = _module(module_path)
    scripts = _scripts(module)
    entries = oracle.load_store(store)["entries"]
    for k, entry in enumerate(entries):
        where = f"{store.relative_to(oracle.ROOT)} entry {k} ({entry['test']})"
        path, _, name = entry["test"].partition("::")
        assert (oracle.ROOT / path).resolve() == module_path.resolve(), where
        assert callable(getattr(module, name.split("[")[0], None)), f"{where}: no such test: {REGENERATE}"
        assert entry["script_sha256"] in scripts, f"{where}: the module's OpenSim script has changed: {REGENERATE}"
        for ref in _files(entry["request"]):
            repo_file = oracle.ROOT / ref["$file"]
            if ref["$sha256"] is not None and repo_file.is_file():
                assert oracle.file_sha256(repo_file) == ref["$sha256"], f"{where}: {ref['$file']} changed: {REGENERATE}"
        assert oracle.structure_key(entry["request"]) == entry["key"], where
        found, problem = oracle._lookup(store, scripts[entry["script_sha256"]], entry["request"])
        assert found is entry, (where, problem, "found an earlier duplicate" if found else "not found")


def _first_float(value, path=()):
    """Path to the first float in a JSON value (None if it has none)."""
    items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, list) else ()
    for key, v in items:
        if isinstance(v, float) and v != 0.0:
            return (*path, key)
        found = _first_float(v, (*path, key))
        if found:
            return found
    return None


def _set(value, path, new):
    for key in path[:-1]:
        value = value[key]
    value[path[-1]] = new


def test_stored_answers_are_served_and_changed_requests_are_not(monkeypatch):
    """Without live OpenSim: the smallest stored request (without files) gets its answer, also
    with a float changed by 1e-15 relative; changed by 1e-9 it is stale (fails); with another
    shape it is missing, which fails too (also when the reference is forced)."""
    candidates = [(len(json.dumps(e["request"])), store, e) for store in STORES for e in oracle.load_store(store)["entries"]
                  if not list(_files(e["request"])) and _first_float(e["request"])]
    assert candidates
    _, store, entry = min(candidates, key=lambda c: c[0])
    script = _scripts(_module(oracle.test_module_of(store)))[entry["script_sha256"]]
    monkeypatch.setattr(oracle, "LIVE", False)
    monkeypatch.setattr(oracle, "MODE", "")
    monkeypatch.setattr(oracle, "_caller", lambda: oracle.test_module_of(store))
    request = copy.deepcopy(entry["request"])
    answer = oracle.opensim_json(script, request)
    assert answer == entry["answer"] and answer is not entry["answer"]

    path = _first_float(request)
    x = entry["request"]
    for key in path:
        x = x[key]
    _set(request, path, x * (1 + 1e-15))
    assert oracle.opensim_json(script, request) == entry["answer"]
    _set(request, path, x + 1e-9 * max(abs(x), 1.0))
    with pytest.raises(pytest.fail.Exception, match="stale OpenSim reference"):
        oracle.opensim_json(script, request)
    with pytest.raises(pytest.fail.Exception, match="script has changed"):
        oracle.opensim_json(script + "\n", entry["request"])

    other_shape = {"not": entry["request"]}  # missing: fails (never skips), also when the reference is forced
    with pytest.raises(pytest.fail.Exception, match="no stored OpenSim answer"):
        oracle.opensim_json(script, other_shape)
    monkeypatch.setattr(oracle, "MODE", "reference")
    with pytest.raises(pytest.fail.Exception, match="no stored OpenSim answer"):
        oracle.opensim_json(script, other_shape)


def test_canonical_requests_name_files_by_content(tmp_path):
    model = oracle.ROOT / "models" / "opensim" / "arm26.osim"
    made = tmp_path / "made.osim"
    made.write_text("<OpenSimDocument/>\n")
    request = {"path": str(model), "made": str(made), "later": str(tmp_path / "later.osim"), "x": [1.0, 2]}
    canonical = oracle.canonical_request(request)
    assert canonical["path"] == {"$file": "models/opensim/arm26.osim", "$sha256": oracle.file_sha256(model)}
    assert canonical["made"]["$file"] == "made.osim" and canonical["later"] == {"$file": "later.osim", "$sha256": None}
    changed = copy.deepcopy(canonical)
    changed["made"]["$sha256"] = "0" * 64
    assert oracle.structure_key(changed) == oracle.structure_key(canonical)
    assert oracle.request_mismatch(changed, canonical) == "made.osim has changed"
    assert oracle.structure_key(dict(canonical, x=[1.5, 2])) == oracle.structure_key(canonical)
    assert oracle.structure_key(dict(canonical, x=[1.0, 3])) != oracle.structure_key(canonical)
