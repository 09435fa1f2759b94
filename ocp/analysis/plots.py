"""Figures of a solution: one PNG per variable group (matplotlib, Agg backend, lazy import)."""
from __future__ import annotations

from pathlib import Path


def write_figures(sol, folder: str | Path) -> list[Path]:
    """Coordinates, speeds, controls (and algebraics) against time; returns the PNG paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    groups = {
        "coordinates": [n for n in sol.state_names if n.startswith("/q/")],
        "speeds": [n for n in sol.state_names if n.startswith("/qdot/")],
        "controls": list(sol.control_names),
        "states_other": [n for n in sol.state_names if not n.startswith(("/q/", "/qdot/"))],
    }
    out = []
    for title, names in groups.items():
        if not names:
            continue
        fig, ax = plt.subplots(figsize=(7, 4))
        for n in names:
            ax.plot(sol.time, sol.get(n), label=n)
        ax.set_xlabel("time (s)")
        ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
        fig.tight_layout()
        path = folder / f"{title}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        out.append(path)
    return out
