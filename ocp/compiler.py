"""Compiling generated C code into shared libraries (``solver.compile: true``), shared by the
whole-NLP compilation (:func:`ocp.solver.compiled_nlp`) and the per-point one
(:func:`ocp.derivatives.compiled_functions`)."""
from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

from .errors import InputError

#: C compiler flags for ``compile: true``: -O1 compiles about twice as fast as -O2 with the same
#: solve time (squat-to-stand, docs/performance.md)
COMPILE_FLAGS = ("-O1", "-fPIC", "-shared")


def cache_dir() -> Path:
    """Where compiled NLPs are kept: ``$SINEW_CACHE_DIR``, else ``$XDG_CACHE_HOME/sinew`` (default
    ``~/.cache/sinew``). Safe to delete."""
    if os.environ.get("SINEW_CACHE_DIR"):
        return Path(os.environ["SINEW_CACHE_DIR"])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "sinew"


def c_compiler() -> str:
    """The C compiler for ``solver.compile`` (``$CC``, else ``cc``); an input error if missing."""
    compiler = os.environ.get("CC") or "cc"
    if shutil.which(compiler) is None:
        raise InputError("solver.compile", f"compiling the NLP needs a C compiler; '{compiler}' was not found "
                                           "(install gcc or set CC), or set solver.compile: false")
    return compiler


def compile_library(source: Path, lib: Path, what: str) -> None:
    """Compile the C file `source` into the shared library `lib`: built next to the source (in a
    temporary folder) and renamed into place, so concurrent runs and interrupted compilations
    never leave a broken library. `what` names it in the error if the compiler fails."""
    compiler = c_compiler()
    built = source.with_suffix(".so")
    out = subprocess.run([compiler, *COMPILE_FLAGS, source.name, "-o", built.name], cwd=source.parent,
                         capture_output=True, check=False, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"compiling {what} failed ({compiler} {' '.join(COMPILE_FLAGS)}):\n{out.stderr[-2000:]}")
    os.replace(built, lib)
