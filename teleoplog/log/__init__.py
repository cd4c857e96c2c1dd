"""The MCAP log layer: ROS 2 CDR messages, provenance metadata, columnar reading."""

from teleoplog.lazy_exports import lazy_exports

_EXPORTS = {
    "columnar": ("Columns",),
    "reader": ("DamagedLogWarning", "LogReader", "TopicInfo", "TruncatedLogWarning"),
    "writer": ("LogWriter",),
}
"""Submodule -> the names this package re-exports from it, imported on first use (so that
:mod:`teleoplog.log.topics` does not pull in the MCAP stack)."""
__all__, __getattr__ = lazy_exports(__name__, _EXPORTS, globals())
