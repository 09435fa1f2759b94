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


def opensim_names(model_spec, names) -> dict[str, str]:
    """sinew variable name → the name OpenSim and Moco give it, for the variables that have one:
    ``/q/<c>`` → ``/jointset/<joint>/<c>/value`` (``/qdot``: ``speed``, ``/qddot``: ``accel``),
    ``/muscle/<m>/activation`` → ``/forceset/<m>/activation``, ``/muscle/<m>/tendon_force`` →
    ``/forceset/<m>/normalized_tendon_force``, ``/control/<m>/excitation`` → ``/forceset/<m>``,
    ``/control/<m>/tendon_force_derivative`` →
    ``/forceset/<m>/implicitderiv_normalized_tendon_force``, and a coordinate actuator's
    ``/control/<c>`` → ``/forceset/<name>``, the model's CoordinateActuator on `c` or else
    ``tau_<c>`` (the name Moco's examples give). Others are left out."""
    joint_of = {c.name: j.name for j in model_spec.joints for c in j.coordinates}
    actuator_of = {a.coordinate: a.name for a in getattr(model_spec, "actuators", ())}
    muscles = {m.name for m in getattr(model_spec, "muscles", ())}
    coordinate_end = {"q": "value", "qdot": "speed", "qddot": "accel"}
    muscle_end = {"activation": "activation", "tendon_force": "normalized_tendon_force"}
    control_end = {"excitation": "", "tendon_force_derivative": "/implicitderiv_normalized_tendon_force"}
    out = {}
    for name in names:
        kind, _, rest = name[1:].partition("/")
        head, _, var = rest.partition("/")
        if kind in coordinate_end and rest in joint_of:
            out[name] = f"/jointset/{joint_of[rest]}/{rest}/{coordinate_end[kind]}"
        elif kind == "muscle" and head in muscles and var in muscle_end:
            out[name] = f"/forceset/{head}/{muscle_end[var]}"
        elif kind == "control" and head in muscles and var in control_end:
            out[name] = f"/forceset/{head}{control_end[var]}"
        elif kind == "control" and rest in joint_of:
            out[name] = f"/forceset/{actuator_of.get(rest, f'tau_{rest}')}"
    return out


def write_moco_trajectory(path: str | Path, traj, model_spec, name: str = "sinew",
                          parameters: dict[str, float] | None = None, meta: dict[str, str] | None = None) -> None:
    """A trajectory as an OpenSim Moco ``MocoTrajectory`` file, which ``opensim.MocoTrajectory``
    loads and a Moco problem on the same model accepts as a guess: the header's ``num_states``,
    ``num_controls``, ``num_multipliers``, ``num_derivatives``, ``num_slacks`` and
    ``num_parameters``, then the columns in Moco's order (states, controls, derivatives,
    parameters) under OpenSim's names (:func:`opensim_names`; variables without one keep sinew's
    name). Derivatives are the implicit-mode accelerations (``/qddot``, rad/s² or m/s²) and the
    implicit tendon's normalized tendon force derivatives (1/s); other algebraic variables are
    not written (solution.npz keeps every variable). `parameters` {name: value} are design
    variables (constant columns); `meta` adds header lines (objective, status, ...)."""
    control_names = [n for n in traj.control_names if not n.endswith("/tendon_force_derivative")]
    derivative_names = ([n for n in traj.control_names if n.endswith("/tendon_force_derivative")]
                        + [n for n in traj.algebraic_names if n.startswith("/qddot/")])
    groups = {"states": list(traj.state_names), "controls": control_names, "derivatives": derivative_names}
    rename = opensim_names(model_spec, [n for g in groups.values() for n in g])
    n = len(traj.time)
    columns = {rename.get(v, v): traj.get(v) for g in groups.values() for v in g}
    columns.update({k: np.full(n, float(v)) for k, v in (parameters or {}).items()})
    labels = list(columns)
    data = np.column_stack([np.asarray(traj.time, float)] + [np.asarray(columns[k], float).ravel() for k in labels])
    counts = {"num_states": len(groups["states"]), "num_controls": len(control_names), "num_input_controls": 0,
              "num_multipliers": 0, "num_derivatives": len(derivative_names), "num_slacks": 0,
              "num_parameters": len(parameters or {})}
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(f"{name}\nversion=3\nDataType=double\ninDegrees=no\nnRows={data.shape[0]}\nnColumns={data.shape[1]}\n")
        for k, v in {**counts, **(meta or {})}.items():
            fh.write(f"{k}={v}\n")
        fh.write("endheader\n" + "\t".join(["time", *labels]) + "\n")
        for row in data:
            fh.write("\t".join(f"{x:.12g}" for x in row) + "\n")


def variable_columns(names, columns: dict[str, np.ndarray], header: dict[str, str], model_spec) -> dict[str, np.ndarray]:
    """Table columns for sinew variables, matched by sinew name (``/q/knee``), OpenSim/Moco name
    (``/jointset/knee/knee_angle/value``, ``/forceset/vasti_r/activation``, ...;
    :func:`opensim_names`, so a Moco solution is a guess) or plain coordinate name (values
    only; converted from degrees for rotational coordinates when ``inDegrees=yes``)."""
    coords = {c.name: c for c in model_spec.coordinates}
    degrees = header.get("inDegrees", "no").strip().lower() == "yes"
    opensim = opensim_names(model_spec, names)
    out = {}
    for name in names:
        kind, _, rest = name[1:].partition("/")
        if name in columns:
            out[name] = columns[name]
        elif opensim.get(name) in columns:
            out[name] = columns[opensim[name]]
        elif kind == "q" and rest in columns and rest in coords:
            v = columns[rest]
            out[name] = np.deg2rad(v) if degrees and coords[rest].motion == "rotational" else v
    return out
