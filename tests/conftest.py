"""Shared fixtures: the shipped models and their Skeletons, built once per session."""
from __future__ import annotations

import os
import tempfile
import warnings
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
YAML_MODELS = sorted((ROOT / "models").glob("*/model.yaml"))
OSIM_MODELS = sorted((ROOT / "models").glob("opensim/*.osim"))
TEST_MODELS = sorted((ROOT / "tests" / "data" / "models").glob("*/model.yaml"))
ALL_MODELS = YAML_MODELS + TEST_MODELS + OSIM_MODELS


@pytest.fixture(autouse=True, scope="session")
def _compiled_nlp_cache():
    """Compiled NLPs (solver.compile) of the test session go to a temporary cache, not the
    user's ~/.cache/sinew; subprocesses (CLI tests) inherit it."""
    before = os.environ.get("SINEW_CACHE_DIR")
    with tempfile.TemporaryDirectory(prefix="sinew-cache-") as cache:
        os.environ["SINEW_CACHE_DIR"] = cache
        yield
    if before is None:
        os.environ.pop("SINEW_CACHE_DIR", None)
    else:
        os.environ["SINEW_CACHE_DIR"] = before


def model_id(path: Path) -> str:
    return path.parent.name if path.name == "model.yaml" else path.stem


_skeletons: dict[Path, object] = {}


def skeleton_of(path: Path):
    """The Skeleton of a shipped model (cached; .osim warnings about unsupported parts silenced)."""
    if path not in _skeletons:
        from ocp.model import load_model
        from ocp.model.skeleton import Skeleton

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            _skeletons[path] = Skeleton(load_model(path))
    return _skeletons[path]


@pytest.fixture(params=ALL_MODELS, ids=model_id)
def shipped_skeleton(request):
    return skeleton_of(request.param)
