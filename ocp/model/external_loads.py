"""External loads from an OpenSim ExternalLoads ``.xml`` with its data table (``.mot``).

Each ``ExternalForce`` applies a force (N), at a point (m), and a torque (N m) to
``applied_to_body``; the force and torque are expressed in ``force_expressed_in_body``, the
point in ``point_expressed_in_body`` (``ground`` or a body). Their columns are the
identifiers followed by ``x``, ``y``, ``z`` (``ground_force_vx`` …); a missing point means the
body origin, a missing torque none. Values between table rows are interpolated linearly (the
analysis frames of a lab's data are normally table rows).

:meth:`ExternalLoads.wrenches` turns them into the body wrenches sinew's inverse dynamics takes
(``[force; moment about the ground origin]``, ground axes, 6 × n_bodies per frame).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError, suggest
from ..io.sto import read_sto


@dataclass(frozen=True)
class ExternalForceSpec:
    """One OpenSim ``ExternalForce`` (identifiers are column-name prefixes; "" for none)."""

    name: str
    body: str
    force_expressed_in: str = "ground"
    point_expressed_in: str = "ground"
    force_identifier: str = ""
    point_identifier: str = ""
    torque_identifier: str = ""


def _text(element, tag: str, default: str = "") -> str:
    child = element.find(tag)
    return child.text.strip() if child is not None and child.text else default


@dataclass
class ExternalLoads:
    """The enabled external forces and their data (time (s), {column: values})."""

    forces: tuple[ExternalForceSpec, ...]
    time: np.ndarray
    columns: dict[str, np.ndarray]
    file: str = ""

    def _vectors(self, prefix: str, times: np.ndarray) -> np.ndarray | None:
        """(N, 3) values of columns ``prefix + x|y|z`` at `times`, or None if the prefix is empty."""
        if not prefix:
            return None
        return np.column_stack([np.interp(times, self.time, self.columns[prefix + a]) for a in "xyz"])

    def check_times(self, times: np.ndarray, where: str) -> None:
        """An input error unless `times` (s) lie inside the data's time range."""
        eps = 1e-9 * max(1.0, abs(self.time[-1]))
        if times[0] < self.time[0] - eps or times[-1] > self.time[-1] + eps:
            raise InputError(where, f"the external loads cover [{self.time[0]:g}, {self.time[-1]:g}] s, not the "
                                    f"motion's [{times[0]:g}, {times[-1]:g}] s")

    def wrenches(self, skeleton, times: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(N, 6, n_bodies) wrenches ``[force; moment about the ground origin]`` (N, N m; ground
        axes) of all forces at `times` (s, N) and coordinates `q` (N × n_q)."""
        N, bodies = len(times), skeleton.body_names
        out = np.zeros((N, 6, len(bodies)))
        for f in self.forces:
            F, P, T = (self._vectors(x, times) for x in (f.force_identifier, f.point_identifier, f.torque_identifier))
            F = np.zeros((N, 3)) if F is None else F
            for k in range(N):
                Fk = _to_ground(skeleton, f.force_expressed_in, q[k], F[k])
                if P is None:
                    Pk = _point_in_ground(skeleton, f.body, q[k], np.zeros(3))
                elif f.point_expressed_in == "ground":
                    Pk = P[k]
                else:
                    Pk = _point_in_ground(skeleton, f.point_expressed_in, q[k], P[k])
                Tk = np.zeros(3) if T is None else _to_ground(skeleton, f.force_expressed_in, q[k], T[k])
                out[k, :3, bodies.index(f.body)] += Fk
                out[k, 3:, bodies.index(f.body)] += np.cross(Pk, Fk) + Tk
        return out


def _to_ground(skeleton, frame: str, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    if frame == "ground":
        return v
    return np.asarray(skeleton.frame_rotation(frame)(q)) @ v


def _point_in_ground(skeleton, body: str, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    return np.asarray(skeleton.body_point_position(body)(q, r)).ravel()


def read_external_loads(path: str | Path, skeleton, where: str | None = None) -> ExternalLoads:
    """The ExternalLoads of an OpenSim ``.xml`` (its ``datafile`` relative to the ``.xml``),
    checked against `skeleton` (bodies) and the data table (columns); errors name `where`
    (default: the file) and the force."""
    from .osim import _parse

    path = Path(path)
    where = where or str(path)
    root = _parse(path)
    loads = root if root.tag == "ExternalLoads" else root.find("ExternalLoads")
    if loads is None:
        raise InputError(where, f"no <ExternalLoads> element (root is <{root.tag}>)")
    datafile = _text(loads, "datafile")
    if not datafile:
        raise InputError(f"{where}: datafile", "the ExternalLoads names no data file")
    data_path = Path(datafile) if Path(datafile).is_absolute() else path.parent / datafile
    if not data_path.is_file():
        raise InputError(f"{where}: datafile", f"file not found: {data_path}")
    time, columns, _ = read_sto(data_path)
    if len(time) < 2 or np.any(np.diff(time) <= 0):
        raise InputError(str(data_path), "the time column must increase, with at least 2 rows")
    bodies = ("ground", *skeleton.body_names)
    forces = []
    objects = loads.find("objects")
    for el in (objects if objects is not None else []):
        if el.tag != "ExternalForce":
            continue
        name = el.get("name", "")
        key = f"{where}: ExternalForce '{name}'"
        if _text(el, "isDisabled", "false").lower() == "true" or _text(el, "appliesForce", "true").lower() == "false":
            continue
        spec = ExternalForceSpec(name, _text(el, "applied_to_body"), _text(el, "force_expressed_in_body", "ground"),
                                 _text(el, "point_expressed_in_body", "ground"), _text(el, "force_identifier"),
                                 _text(el, "point_identifier"), _text(el, "torque_identifier"))
        for tag, body in (("applied_to_body", spec.body), ("force_expressed_in_body", spec.force_expressed_in),
                          ("point_expressed_in_body", spec.point_expressed_in)):
            if body not in bodies:
                raise InputError(f"{key}.{tag}", f"no body '{body}' in the model" + suggest(body, bodies, "bodies"))
        if spec.body == "ground":
            raise InputError(f"{key}.applied_to_body", "a force applied to ground does nothing")
        for tag, prefix in (("force_identifier", spec.force_identifier), ("point_identifier", spec.point_identifier),
                            ("torque_identifier", spec.torque_identifier)):
            missing = [prefix + a for a in "xyz" if prefix and prefix + a not in columns]
            if missing:
                raise InputError(f"{key}.{tag}", f"the data file {data_path.name} has no columns {', '.join(missing)}"
                                 + suggest(missing[0], columns))
            for a in "xyz":
                if prefix and not np.all(np.isfinite(columns[prefix + a])):
                    raise InputError(f"{data_path}: {prefix + a}", "non-finite numbers in the column")
        forces.append(spec)
    if not forces:
        raise InputError(where, "no enabled ExternalForce")
    return ExternalLoads(tuple(forces), time, columns, str(path))


__all__ = ["ExternalForceSpec", "ExternalLoads", "read_external_loads"]
