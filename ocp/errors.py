"""Errors raised for bad user input (files, keys, values)."""


class InputError(ValueError):
    """Bad user input. `where` names the file and key, e.g. 'models/leg/model.yaml: bodies.thigh.mass'."""

    def __init__(self, where: str, message: str):
        self.where = where
        self.message = message
        super().__init__(f"{where}: {message}")


def suggest(value: str, valid, what: str | None = None) -> str:
    """The hint that follows an unknown name in an error message: ``"; did you mean 'x'?"`` for
    the nearest of `valid`, else, when `what` names them, ``"; <what>: a, b"`` (``none`` when
    empty), else ``""``."""
    import difflib

    valid = list(valid)
    near = difflib.get_close_matches(str(value), valid, n=1)
    if near:
        return f"; did you mean '{near[0]}'?"
    return f"; {what}: {', '.join(valid) or 'none'}" if what else ""
