"""Static optimisation on prescribed motion (``kind: static`` files, ``sinew static``)."""
from .solve import StaticProblem, StaticSolution, build_static, solve_static
from .spec import StaticSettings, StaticSpec, load_static_spec

__all__ = ["StaticProblem", "StaticSettings", "StaticSolution", "StaticSpec", "build_static", "load_static_spec",
           "solve_static"]
