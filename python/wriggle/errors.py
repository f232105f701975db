"""The robot side's error: a shipped system, catalogue entry, experiment or option of this
package that does not fit. It is the engine's CosimError, so whatever catches the engine's
errors (the command line) catches these too; the message names the thing and what would be
right."""
from wriggle.orchestrator.errors import CosimError


class WriggleError(CosimError):
    """A wriggle system, catalogue entry, experiment or option that does not fit."""
