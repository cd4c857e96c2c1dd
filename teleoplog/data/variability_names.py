"""The generator's variability settings, by name (no numpy: the CLI's options import it).

:mod:`teleoplog.data.variability` says what each one does.
"""

from __future__ import annotations

HUMAN = "human"
"""The spread of human operators, calibrated on the paper's Table S1 (the default)."""
TIDY = "tidy"
"""The generator's own variation only (the sample logs before issue 20)."""
VARIABILITIES = (HUMAN, TIDY)
