"""Figures of a solution: one PNG per variable group (matplotlib, Agg backend, lazy import)."""
from __future__ import annotations

from pathlib import Path


def pyplot():
    """matplotlib.pyplot on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def line_figure(folder: Path, name: str, time, rows: dict, title: str, ylabel: str | None = None) -> Path:
    """One PNG, ``folder/name.png``, with a line per ``rows`` entry {label: values over time}."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    for label, y in rows.items():
        ax.plot(time, y, label=label)
    ax.set_xlabel("time (s)")
    if ylabel:
        ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    path = Path(folder) / f"{name}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_figures(sol, folder: str | Path) -> list[Path]:
    """Coordinates, speeds, controls (and algebraics) against time; returns the PNG paths."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    groups = {
        "coordinates": [n for n in sol.state_names if n.startswith("/q/")],
        "speeds": [n for n in sol.state_names if n.startswith("/qdot/")],
        "controls": list(sol.control_names),
        "states_other": [n for n in sol.state_names if not n.startswith(("/q/", "/qdot/"))],
    }
    return [line_figure(folder, title, sol.time, {n: sol.get(n) for n in names}, title)
            for title, names in groups.items() if names]
