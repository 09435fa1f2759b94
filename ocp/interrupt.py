"""Stopping ``sinew`` cleanly on SIGINT (Ctrl-C) and SIGTERM.

Inside Ipopt's iterations a signal only asks Ipopt to stop: the solver's iteration callback
(:func:`stop_requested`) ends the solve at the next iteration (status ``User_Requested_Stop``),
and the command writes the last iterate as a *failed* run, marked ``interrupted`` in
summary.json. Anywhere else (building the NLP, compiling, writing results), and at a second
signal, :class:`Interrupted` is raised at once, the partial run folder is removed, and nothing
is written. Either way the exit code is 128 + the signal number (130 for SIGINT, 143 for
SIGTERM). SIGKILL cannot be caught: its partial folder is removed by the next run
(:func:`ocp.io.results.remove_stale_partials`).
"""
from __future__ import annotations

import signal
from contextlib import contextmanager

#: the signals sinew handles
SIGNALS = (signal.SIGINT, signal.SIGTERM)

_state: dict = {"signal": None, "in_solver": False, "swallowed": False}


class Interrupted(KeyboardInterrupt):
    """A signal arrived outside Ipopt's iterations (or a second one arrived)."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _handler(signum, frame) -> None:
    first = _state["signal"] is None
    _state["signal"] = signum
    if not (first and _state["in_solver"]):
        raise Interrupted(signum)


def check() -> None:
    """Raise :class:`Interrupted` again if the one raised by the handler was swallowed: a signal
    that lands while Python runs a finalizer or a weakref callback raises there, and Python
    only reports such an exception (``sys.unraisablehook``) and goes on. Called before each
    solve and before a run is renamed into place."""
    if _state["swallowed"]:
        _state["swallowed"] = False
        raise Interrupted(_state["signal"])


def _unraisable_hook(default):
    def hook(unraisable) -> None:
        if isinstance(unraisable.exc_value, Interrupted):  # swallowed: re-raised by check()
            _state["swallowed"] = True
            return
        default(unraisable)
    return hook


def stop_requested() -> bool:
    """Whether a handled signal has arrived (the solver stops at its next iteration)."""
    return _state["signal"] is not None


def received() -> int | None:
    """The number of the signal that arrived, if any."""
    return _state["signal"]


@contextmanager
def handling():
    """Handle SIGINT and SIGTERM as the module docstring says, for the duration of a command.
    Only the main thread may install signal handlers: called from another thread (the CLI's
    ``main`` run by a thread pool), it leaves the handlers as they are."""
    import sys
    import threading

    _state.update(signal=None, in_solver=False, swallowed=False)
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, _handler) for s in SIGNALS}
    default_hook = sys.unraisablehook
    sys.unraisablehook = _unraisable_hook(default_hook)
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
        sys.unraisablehook = default_hook
        # a signal handled here is this command's: a later solve in the same process (the
        # Python API, a test) must not see it and stop at its first iteration
        _state.update(signal=None, in_solver=False, swallowed=False)


@contextmanager
def in_solver():
    """Mark Ipopt's iterations: a first signal inside only requests the stop."""
    _state["in_solver"] = True
    try:
        yield
    finally:
        _state["in_solver"] = False
