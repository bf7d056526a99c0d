"""Exceptions of the diagrams package (every one a ``ValueError``: the CLIs exit 2 on them)."""


class ScenarioError(ValueError):
    """A scenario file, override or in-Python change is malformed or out of range."""
