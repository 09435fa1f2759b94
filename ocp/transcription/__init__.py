"""Direct collocation: a Problem → a frozen NLP (docs/theory.md)."""
from .base import Transcription
from .schemes import SCHEMES, HermiteSimpson, Radau, Scheme, Trapezoidal, make_scheme

__all__ = ["Transcription", "Scheme", "Trapezoidal", "HermiteSimpson", "Radau", "SCHEMES", "make_scheme"]
