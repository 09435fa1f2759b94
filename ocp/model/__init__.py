"""Models: files → :class:`ModelSpec` (plain data) → :class:`Skeleton` (CasADi Functions)."""
from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from .spec import ModelSpec

__all__ = ["ModelSpec", "load_model", "resolve_model_path", "model_search_dirs"]


def model_search_dirs() -> list[Path]:
    """Folders searched for short model names: ./models, then the shipped models (installed with
    the package, or the source checkout's models/; :mod:`ocp.shipped`)."""
    from ..shipped import shipped_dir

    dirs = [Path.cwd() / "models", shipped_dir("models")]
    return list(dict.fromkeys(d.resolve() for d in dirs if d is not None and d.is_dir()))


def resolve_model_path(name: str | Path) -> Path:
    """A model file from a path (``model.yaml``, ``.osim`` or a folder holding one) or a short
    name (``leg3`` → ``models/leg3/model.yaml``, ``2D_gait`` → ``models/opensim/2D_gait.osim``)."""
    path = Path(name)
    if path.is_dir():
        candidates = [path / "model.yaml", *sorted(path.glob("*.osim"))]
        found = [c for c in candidates if c.is_file()]
        if not found:
            raise InputError(str(path), "folder holds no model.yaml or .osim file")
        return found[0]
    if path.exists():
        return path
    if path.suffix or len(path.parts) > 1:
        raise InputError(str(path), "file not found")
    for d in model_search_dirs():
        if (d / str(name)).is_dir() and str(name) != "opensim":
            return resolve_model_path(d / str(name))
        osim = sorted(d.glob(f"*/{name}.osim"))  # e.g. 2D_gait → models/opensim/2D_gait.osim
        if osim:
            return osim[0]
    known = sorted({p.name for d in model_search_dirs() for p in d.iterdir() if p.is_dir() and p.name != "opensim"}
                   | {p.stem for d in model_search_dirs() for p in d.glob("*/*.osim")})
    import difflib
    near = difflib.get_close_matches(str(name), known, n=1)
    hint = f"did you mean '{near[0]}'? " if near else ""
    raise InputError(str(name), f"no such model file or shipped model; {hint}shipped models: {', '.join(known)}")


def load_model(name: str | Path) -> ModelSpec:
    """Read a model by path or short name (see :func:`resolve_model_path`)."""
    path = resolve_model_path(name)
    if path.suffix.lower() == ".osim":
        from .osim import load_osim
        return load_osim(path)
    if path.suffix.lower() in (".yaml", ".yml"):
        from .load import load_model_yaml
        return load_model_yaml(path)
    raise InputError(str(path), "expected a model.yaml or .osim file")
