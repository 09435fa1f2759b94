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
    digest = built.with_suffix(".sha256")
    digest.write_text(_sha256(built))
    os.replace(digest, _digest_file(lib))
    os.replace(built, lib)


def _digest_file(lib: Path) -> Path:
    return lib.with_name(lib.name + ".sha256")


def _sha256(path: Path) -> str:
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(2**20), b""):
            h.update(block)
    return h.hexdigest()


def intact(lib: Path) -> bool:
    """Whether a cached library exists and is the one compiled (its SHA-256 equals the digest
    written beside it). A truncated or corrupted library must never reach ``dlopen``: mapping a
    truncated shared object kills the process with SIGBUS, which no handler can turn into an
    error. Libraries cached before the digests existed are compiled again, once."""
    digest = _digest_file(lib)
    try:
        return lib.is_file() and digest.read_text().strip() == _sha256(lib)
    except OSError:
        return False


def load_cached(lib: Path, load, rebuild):
    """``load(lib)`` of a cached, :func:`intact` library; one that still does not load (e.g. a
    cache copied from another machine) is deleted, ``rebuild()`` compiles it anew, and it is
    loaded again."""
    try:
        return load(lib)
    except RuntimeError as exc:  # casadi: dlopen or symbol lookup failed
        import warnings

        warnings.warn(f"the cached library {lib} did not load ({str(exc).splitlines()[0][:200]}); rebuilding it",
                      stacklevel=2)
        lib.unlink(missing_ok=True)
        rebuild()
        return load(lib)
