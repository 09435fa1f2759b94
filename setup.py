"""Build the ocp._pincas extension: Pinocchio's algorithms over casadi::SX.

Include paths come from the installed libpinocchio and casadi wheels (build requirements pinned
to the runtime versions in pyproject.toml). Only libcasadi is linked; Pinocchio is header-only here.
Compile cost on 2 cores: ~2-3 min and ~4.8 GB RAM (one translation unit).
"""
import shutil
from importlib.metadata import distribution
from pathlib import Path

from pybind11.setup_helpers import Pybind11Extension
from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
#: the repository folders a wheel carries as ocp/_shipped/<name> (ocp/shipped.py), and what not
SHIPPED = ("models", "problems")
NOT_SHIPPED = shutil.ignore_patterns("__pycache__", "*.pyc", "opensim.log", ".*")


class BuildWithShippedData(build_py):
    """build_py that also copies models/ and problems/ into the built package, so an installed
    sinew finds its shipped models and example problems from any working directory."""

    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):  # an editable install reads the checkout's folders
            return
        for name in SHIPPED:
            dest = Path(self.build_lib, "ocp", "_shipped", name)
            shutil.rmtree(dest, ignore_errors=True)
            shutil.copytree(ROOT / name, dest, ignore=NOT_SHIPPED)


def _site(dist: str, *parts: str) -> str:
    return str(Path(distribution(dist).locate_file("")).joinpath(*parts))


casadi_dir = _site("casadi", "casadi")
ext = Pybind11Extension(
    "ocp._pincas",
    ["ocp/_ext/pincas.cpp"],
    include_dirs=[
        _site("libpinocchio", "cmeel.prefix", "include"),
        str(Path(casadi_dir, "include")),
        str(Path(casadi_dir, "include", "eigen3")),
    ],
    define_macros=[
        # Pinocchio 4's joint variant has 25 alternatives; boost::mpl's defaults allow 20.
        ("BOOST_MPL_LIMIT_LIST_SIZE", "30"),
        ("BOOST_MPL_LIMIT_VECTOR_SIZE", "30"),
        ("BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", None),
        ("BOOST_FUSION_INVOKE_MAX_ARITY", "12"),
        ("NDEBUG", None),
    ],
    extra_compile_args=["-O1"],
    # libcasadi's SONAME is libcasadi.so.3.7 (also in casadi 3.8); resolve it next to the casadi package.
    extra_link_args=[f"-L{casadi_dir}", "-l:libcasadi.so.3.7", "-Wl,-rpath,$ORIGIN/../casadi"],
    cxx_std=17,
)
setup(ext_modules=[ext], cmdclass={"build_py": BuildWithShippedData})
