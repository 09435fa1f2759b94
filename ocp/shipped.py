"""Where the shipped models and example problems are, installed or in a source checkout.

A wheel (``pip install .``) carries copies of the repository's ``models/`` and ``problems/``
folders as package data, ``ocp/_shipped/models`` and ``ocp/_shipped/problems`` (setup.py's
``build_py``), side by side as in the repository, so the problems' relative model paths
(``../../models/opensim/2D_gait.osim``) hold in both. An editable install or a plain checkout
uses the repository's own folders.
"""
from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def shipped_dir(kind: str) -> Path | None:
    """The folder of shipped ``models`` or ``problems``: the installed copy, else the source
    checkout's; None when neither exists."""
    for d in (_PACKAGE / "_shipped" / kind, _PACKAGE.parent / kind):
        if d.is_dir():
            return d
    return None


def shipped_problems() -> list[str]:
    """The shipped problem files, relative to the problems folder (``jump/squat_jump_2d.yaml``)."""
    d = shipped_dir("problems")
    return sorted(p.relative_to(d).as_posix() for p in d.rglob("*.yaml")) if d else []


def shipped_problem(name: str | Path) -> Path | None:
    """The shipped problem file that a relative path names when no such file exists here:
    ``problems/jump/squat_jump_2d.yaml``, ``jump/squat_jump_2d.yaml`` or ``jump/squat_jump_2d``."""
    d, path = shipped_dir("problems"), Path(name)
    if d is None or path.is_absolute():
        return None
    parts = path.parts[1:] if path.parts[:1] == ("problems",) else path.parts
    if not parts:
        return None
    found = d.joinpath(*parts)
    for candidate in (found, found.with_name(found.name + ".yaml")):
        if candidate.is_file():
            return candidate
    return None
