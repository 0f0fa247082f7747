"""The one exception type for bad input (standard library only, for launch.py)."""


class InputError(Exception):
    """Bad input (file, field, option): the tools print it and exit with status 2."""
