"""Timing helper shared by the benchmarks."""
from __future__ import annotations

import time

import numpy as np


def mapped_eval_us(f, args, batch: int = 2000, repeats: int = 5) -> float:
    """µs per evaluation of CasADi Function `f`, timed over ``f.map(batch)`` (best of `repeats`)
    so that Python call overhead is excluded. Vector arguments are repeated, matrices tiled."""
    import casadi as ca

    fm = f.map(batch)
    data = [ca.DM(np.repeat(np.asarray(a, float).reshape(-1, 1), batch, axis=1) if np.ndim(a) <= 1
                  else np.tile(np.asarray(a, float), (1, batch))) for a in args]
    fm(*data)
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        fm(*data)
        best = min(best, time.perf_counter() - t)
    return best / batch * 1e6
