"""Optimal-control problems: YAML spec (plain data) → Problem (model + goals + constraints)."""
