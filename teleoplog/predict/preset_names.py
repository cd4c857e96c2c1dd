"""The names of the configuration presets (``--preset``), apart from their contents so that
the command line can list them without importing the numerical stack.

``default`` is the project's configuration; ``paper`` switches every documented deviation
back to the paper's S1 and S17-S29 as printed (:mod:`teleoplog.predict.presets`,
docs/architecture.md).
"""

PRESETS = ("default", "paper")
