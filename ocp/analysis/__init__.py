"""Metrics and figures from solutions (pure numpy; matplotlib imported lazily)."""
