"""OpenSim Storage (.sto / .mot) tables: a header ending in ``endheader``, then a
tab-separated table whose first column is time (s). ``inDegrees=yes`` files are converted
to radians for rotational columns only when the caller asks (:func:`read_sto`)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError


def write_sto(path: str | Path, time: np.ndarray, columns: dict[str, np.ndarray], name: str = "sinew") -> None:
    """Write an OpenSim-readable storage file (SI units, inDegrees=no)."""
    labels = list(columns)
    data = np.column_stack([np.asarray(time, float)] + [np.asarray(columns[k], float) for k in labels])
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(f"{name}\nversion=1\nnRows={data.shape[0]}\nnColumns={data.shape[1]}\ninDegrees=no\nendheader\n")
        fh.write("\t".join(["time", *labels]) + "\n")
        for row in data:
            fh.write("\t".join(f"{x:.12g}" for x in row) + "\n")


def read_sto(path: str | Path) -> tuple[np.ndarray, dict[str, np.ndarray], dict[str, str]]:
    """Read a .sto/.mot file → (time, {column: values}, header fields). No unit conversion."""
    path = Path(path)
    if not path.is_file():
        raise InputError(str(path), "file not found")
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    header: dict[str, str] = {}
    try:
        end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    except StopIteration:
        raise InputError(str(path), "not an OpenSim table: no 'endheader' line") from None
    for line in lines[:end]:
        if "=" in line:
            k, _, v = line.partition("=")
            header[k.strip()] = v.strip()
    labels = lines[end + 1].split("\t") if end + 1 < len(lines) else []
    if not labels or labels[0].strip().lower() != "time":
        raise InputError(f"{path}:{end + 2}", "expected a column header line starting with 'time'")
    rows = []
    for number, line in enumerate(lines[end + 2:], start=end + 3):
        words = line.split()
        if not words:
            continue
        if len(words) != len(labels):
            raise InputError(f"{path}:{number}", f"table rows do not have {len(labels)} columns (this one has "
                                                 f"{len(words)})")
        try:
            rows.append([float(x) for x in words])
        except ValueError as exc:
            raise InputError(f"{path}:{number}", f"non-numeric table entry: {exc}") from None
        if not np.isfinite(rows[-1][0]):
            raise InputError(f"{path}:{number}", f"time {words[0]!r} is not a finite number")
    if not rows:
        raise InputError(str(path), "the table has no rows")
    data = np.array(rows)
    return data[:, 0], {k.strip(): data[:, i] for i, k in enumerate(labels) if i}, header


def variable_columns(names, columns: dict[str, np.ndarray], header: dict[str, str], model_spec) -> dict[str, np.ndarray]:
    """Table columns for sinew variables, matched by sinew name (``/q/knee``), OpenSim state path
    (``/jointset/knee/knee_angle/value`` and ``.../speed``) or plain coordinate name (values
    only; converted from degrees for rotational coordinates when ``inDegrees=yes``)."""
    coords = {c.name: c for c in model_spec.coordinates}
    joint_of = {c.name: j.name for j in model_spec.joints for c in j.coordinates}
    degrees = header.get("inDegrees", "no").strip().lower() == "yes"
    out = {}
    for name in names:
        kind, _, rest = name[1:].partition("/")
        if name in columns:
            out[name] = columns[name]
            continue
        if kind not in ("q", "qdot") or rest not in coords:
            continue
        path = f"/jointset/{joint_of[rest]}/{rest}/{'value' if kind == 'q' else 'speed'}"
        if path in columns:
            out[name] = columns[path]
        elif kind == "q" and rest in columns:
            v = columns[rest]
            out[name] = np.deg2rad(v) if degrees and coords[rest].motion == "rotational" else v
    return out
