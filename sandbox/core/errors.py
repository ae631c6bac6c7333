"""Errors a user can cause, each printed as one line by the CLI (exit code 2)."""


class ConfigError(ValueError):
    """A scenario value is wrong. `field` is its dotted path, e.g. ``cables.length_m[2]``."""

    def __init__(self, field: str, message: str):
        self.field = field
        self.message = message
        super().__init__(f"{field}: {message}" if field else message)
