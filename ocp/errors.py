"""Errors raised for bad user input (files, keys, values)."""


class InputError(ValueError):
    """Bad user input. `where` names the file and key, e.g. 'models/leg/model.yaml: bodies.thigh.mass'."""

    def __init__(self, where: str, message: str):
        self.where = where
        self.message = message
        super().__init__(f"{where}: {message}")
