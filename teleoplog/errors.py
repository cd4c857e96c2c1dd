"""One exception hierarchy for the whole toolkit.

The CLI turns every :class:`TeleoplogError` into one line on stderr and exit code 2.
"""

from collections.abc import Sequence


class TeleoplogError(Exception):
    """Base class of every error that is the user's input, not a bug."""


class LogFormatError(TeleoplogError):
    """A file is not an MCAP log, is corrupted, or lacks what the operation needs."""


class TopicNotFoundError(LogFormatError):
    """A requested topic is not in the log."""


class SchemaError(LogFormatError):
    """A message schema is unknown or does not match the expected type."""


class ImportFormatError(TeleoplogError):
    """A file given to an importer does not have the expected layout."""


class ConfigError(TeleoplogError):
    """An option or configuration value is impossible (negative delay, zero rate...)."""


class ModelError(TeleoplogError):
    """A model file is missing, malformed, from a newer version, or does not fit the log."""


class InfeasibleError(TeleoplogError):
    """A problem has no solution even after relaxation."""


def name_list(names: Sequence[str], shown: int = 6) -> str:
    """Names for a one-line message: the first ``shown``, then how many more."""
    more = len(names) - shown
    return ", ".join(names[:shown]) + (f" and {more} more" if more > 0 else "")
