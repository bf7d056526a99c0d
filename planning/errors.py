"""Exceptions raised by the planning package.

Every error is a ``ValueError`` subclass whose message names the offending field
or input, so callers (and the CLIs, which exit 2) can show it as one line.
"""


class PlanningError(ValueError):
    """Base class of every error raised on bad input or an impossible plan."""


class MapError(PlanningError):
    """The map file or map data is malformed or geometrically invalid."""


class NoPathError(PlanningError):
    """No collision-free path joins the start and the goal."""


class ParameterError(PlanningError):
    """A planner parameter is out of its valid range."""
