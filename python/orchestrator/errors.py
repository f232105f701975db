"""The engine's errors. Each message names the thing that does not fit and what would be right."""


class WriggleError(ValueError):
    """A system, connection, parameter, swap, file or option that does not fit: the message names
    the thing and what would be right. (Named so as not to shadow Python's builtin SystemError.)"""


class MasterError(RuntimeError):
    """A component failed during the run (the message names it, the time and its log)."""
