"""Direct collocation: a Problem → a frozen NLP (docs/theory.md)."""
from .base import Transcription, mesh_boundaries
from .schemes import SCHEMES, HermiteSimpson, Radau, Scheme, Trapezoidal, make_scheme


def transcribe(problem):
    """The :class:`~ocp.nlp.NLP` of a single-phase :class:`~ocp.problem.problem.Problem` on its
    spec's mesh (scheme, degree, intervals, density) with its ``solver.threads``."""
    mesh = problem.spec.mesh
    scheme = make_scheme(mesh.scheme, mesh.degree)
    boundaries = mesh_boundaries(mesh.intervals, mesh.density) if mesh.density else None
    return Transcription(problem, scheme, mesh.intervals, max(1, problem.spec.solver.threads), boundaries).build()


__all__ = ["Transcription", "Scheme", "Trapezoidal", "HermiteSimpson", "Radau", "SCHEMES", "make_scheme",
           "mesh_boundaries", "transcribe"]
