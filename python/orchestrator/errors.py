"""The engine's errors. Each message names the thing that does not fit and what would be right."""
import difflib


class CosimError(ValueError):
    """A system, connection, parameter, swap, file or option that does not fit: the message names
    the thing and what would be right."""


class MasterError(RuntimeError):
    """A component failed during the run (the message names it, the time and its log)."""


def alternatives(name, candidates, kind="names", n=3, limit=12):
    """What would be right, for a message about an unknown ``name``: "did you mean a, b?" with
    the nearest of ``candidates``, else all of them when they are few (``limit``), else their
    number (the message's caller says where the list is)."""
    candidates = list(candidates)
    near = difflib.get_close_matches(str(name), [str(c) for c in candidates], n=n, cutoff=0.6)
    if near:
        return f"did you mean {', '.join(near)}?"
    if not candidates:
        return f"there are no {kind}"
    if len(candidates) <= limit:
        return f"the {kind} are: {', '.join(map(str, candidates))}"
    return f"none of the {len(candidates)} {kind} is close"
