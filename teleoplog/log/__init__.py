"""The MCAP log layer: ROS 2 CDR messages, provenance metadata, columnar reading."""

import importlib

_EXPORTS = {
    "columnar": ("Columns",),
    "reader": ("DamagedLogWarning", "LogReader", "TopicInfo", "TruncatedLogWarning"),
    "writer": ("LogWriter",),
}
"""Submodule -> the names this package re-exports from it, imported on first use (so that
:mod:`teleoplog.log.topics` does not pull in the MCAP stack)."""
_MODULE_OF = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = sorted(_MODULE_OF)


def __getattr__(name: str):
    if name not in _MODULE_OF:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{_MODULE_OF[name]}"), name)
    globals()[name] = value
    return value
