"""sinew: optimal control of musculoskeletal models with exact derivatives (CasADi + Pinocchio)."""
from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("sinew")
except PackageNotFoundError:  # running from a source tree without install
    __version__ = "0.0.0+source"

__all__ = ["__version__"]
