"""sinew: optimal control of musculoskeletal models with exact derivatives (CasADi + Pinocchio)."""
from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("sinew")
except PackageNotFoundError:  # running from a source tree without install
    __version__ = "0.0.0+source"

__all__ = ["__version__", "load_problem", "load_run", "ProblemFile", "Result"]


def __getattr__(name: str):
    """The Python API (:mod:`ocp.api`), imported on first use so that ``import ocp`` and
    ``sinew --help`` stay light."""
    if name in ("load_problem", "load_run", "ProblemFile", "Result"):
        from . import api

        return getattr(api, name)
    raise AttributeError(f"module 'ocp' has no attribute {name!r}")
